#include "synth/Body.h"

#include <algorithm>

namespace weft::synth {

Vec3 closestOnSegment(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const float len2 = ab.dot(ab);
  if (len2 <= 0) return a;
  const float s = std::clamp((p - a).dot(ab) / len2, 0.0f, 1.0f);
  return a + ab * s;
}

bool pushOutOfBody(const Body& body, float margin, Vec3& p) {
  bool moved = false;
  for (const Capsule& c : body) {
    const Vec3 q = closestOnSegment(p, c.a, c.b);
    const Vec3 d = p - q;
    const float dist = d.length();
    const float limit = c.radius + margin;
    if (dist < limit) {
      p = q + (dist > 1e-6f ? d * (1.0f / dist) : Vec3{0, 0, 1}) * limit;
      moved = true;
    }
  }
  return moved;
}

}  // namespace weft::synth
