#include "synth/Occluder.h"

#include <algorithm>
#include <cmath>

#include "common/Error.h"

namespace weft::synth {

namespace {
// DensePose parts (legacy 1-24) of the right lower arm and the right hand, front and back.
constexpr int kLowerArmFront = 20, kLowerArmBack = 22, kHand = 3;
constexpr float kForearmRadius = 4.0f, kHandRadius = 4.5f, kHandLength = 9.0f;
constexpr float kSweepPerFrame = 3.0f;  // cm: 0.7 m/s at 24 frames per second
constexpr float kPi = 3.14159265358979f;

Capsule capsule(const Vec3& a, const Vec3& b, float radius, int front, int back) {
  Capsule c;
  c.a = a, c.b = b, c.radius = radius, c.frontPart = front, c.backPart = back;
  c.chartA = a, c.chartB = b;
  return c;
}
}  // namespace

Occluder::Occluder(const std::string& kind, double share, int frames, const Bounds& garment)
    : kind_(kind), garment_(garment) {
  if (kind != "none" && kind != "arm" && kind != "hand")
    throw Error("synth: occluder '" + kind + "' is unknown (use none, arm or hand)");
  if (!(share >= 0 && share <= 1)) throw Error("synth: --occluder-share must be 0 to 1");
  if (kind == "none") return;
  count_ = std::clamp(static_cast<int>(std::lround(share * frames)), 1, frames);
  first_ = (frames - count_) / 2;
}

Body Occluder::at(int frame) const {
  if (count_ == 0 || frame < first_ || frame >= first_ + count_) return {};
  const float s = count_ > 1 ? static_cast<float>(frame - first_) / (count_ - 1) : 0.5f;
  const float width = garment_.x1 - garment_.x0, height = garment_.y1 - garment_.y0;
  // The hand sweeps left to right through the garment's middle at a hand's pace (or across 60%
  // of the garment when that is shorter), rising a little half-way; the whole part sits in a
  // plane in front of the cloth.
  const float sweep = std::min(kSweepPerFrame * std::max(1, count_ - 1), 0.6f * width);
  const float z = garment_.zFront + kHandRadius + 1.0f;
  const Vec3 hand{0.5f * (garment_.x0 + garment_.x1) + sweep * (s - 0.5f),
                  garment_.y0 + height * (0.55f + 0.08f * std::sin(kPi * s)), z};
  // The forearm comes up from below the frame, leaning a little towards the sweep.
  const Vec3 down = Vec3{-0.25f, -1.0f, 0.0f}.normalized();
  const Vec3 wrist = hand + down * (0.5f * kHandLength);
  const Vec3 fingers = hand - down * (0.5f * kHandLength);
  Body body{capsule(wrist, fingers, kHandRadius, kHand, kHand)};
  const float forearm = kind_ == "arm" ? height : 0.15f * height;
  body.push_back(
      capsule(wrist + down * forearm, wrist, kForearmRadius, kLowerArmFront, kLowerArmBack));
  return body;
}

}  // namespace weft::synth
