#include "synth/Scene.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <random>

#include "common/Error.h"

namespace weft::synth {

namespace {

constexpr float kPi = 3.14159265358979f;
constexpr float kSpacing = 2.0f;  // cm between neighbouring particles of a pattern

float degrees(float d) {
  return d * kPi / 180.0f;
}

// What a seed changes in a scene: where in its cycle the motion starts, and how large it is.
struct Variation {
  float phase = 0;
  float amplitude = 1;
};

// 0 before `start`, rising smoothly to 1 at `full`: motion fades in instead of jerking the cloth.
float envelope(float t, float start, float full) {
  const float s = std::clamp((t - start) / (full - start), 0.0f, 1.0f);
  return s * s * (3 - 2 * s);
}

Vec3 rotateY(const Vec3& p, float angle) {
  const float c = std::cos(angle), s = std::sin(angle);
  return {c * p.x + s * p.z, p.y, -s * p.x + c * p.z};
}

// The pose of the whole body: a sideways sway and a twist about the vertical axis.
struct Sway {
  Vec3 shift;
  float yaw = 0;
  Vec3 apply(const Vec3& local) const { return shift + rotateY(local, yaw); }
};

Capsule capsule(const Vec3& a, const Vec3& b, float r, int front, int back, bool split = false) {
  return {a, b, r, front, back, split, a, b};
}

void addLimb(Body& body, const Sway& sway, const Vec3& a, const Vec3& b, float r, int front,
             int back) {
  body.push_back(capsule(sway.apply(a), sway.apply(b), r, front, back));
}

// A standing person, hips at the origin, feet near y = -95; legs swing by `legSwing` (radians,
// right leg forwards when positive), arms swing against them and are raised by `armRaise`
// (0: hanging; pi/2: straight out to the side).
Body person(const Sway& sway, float legSwing, float armRaise, float armSwing, bool walkingArms) {
  if (walkingArms) armRaise = degrees(20);  // held a little away from the garment
  Body body;
  addLimb(body, sway, {0, 5, 0}, {0, 22, 0}, 13, 2, 1);  // torso
  addLimb(body, sway, {-4, 0, 0}, {4, 0, 0}, 14, 2, 1);  // hips, charted with the torso
  body.back().chartA = sway.apply({0, 5, 0}), body.back().chartB = sway.apply({0, 22, 0});
  addLimb(body, sway, {-14, 28, 0}, {14, 28, 0}, 6, 2, 1);  // shoulders
  addLimb(body, sway, {0, 30, 0}, {0, 46, 0}, 5.5f, 2, 1);  // neck
  body.push_back(
      capsule(sway.apply({0, 56, 0}), sway.apply({0, 56, 0}), 10, 23, 24, true));  // head
  for (int side : {-1, +1}) {  // -1: the person's right, on the image's left
    const bool right = side < 0;
    const float swing = right ? legSwing : -legSwing;
    const Vec3 hip{9.0f * side, -4, 0};
    const Vec3 knee = hip + Vec3{0, -std::cos(swing), std::sin(swing)} * 42;
    const float bend = degrees(20) * std::max(0.0f, std::sin(swing + kPi / 2));
    const Vec3 ankle = knee + Vec3{0, -std::cos(swing - bend), std::sin(swing - bend)} * 42;
    addLimb(body, sway, hip, knee, 7.5f, right ? 9 : 10, right ? 7 : 8);       // upper leg
    addLimb(body, sway, knee, ankle, 5.5f, right ? 13 : 14, right ? 11 : 12);  // lower leg
    addLimb(body, sway, ankle, ankle + Vec3{0, -3, 6}, 4.5f, right ? 6 : 5, right ? 6 : 5);  // foot

    const Vec3 shoulder{(walkingArms ? 23.0f : 16.0f) * side, 28.0f, 0};
    const float forward = walkingArms ? -swing * 0.8f : armSwing * (right ? 1.0f : -1.0f);
    const Vec3 out{std::sin(armRaise) * side, -std::cos(armRaise), 0};
    const Vec3 dir = (out * std::cos(forward) + Vec3{0, 0, std::sin(forward)}).normalized();
    const Vec3 elbow = shoulder + dir * 28;
    const Vec3 wrist = elbow + (dir + Vec3{0, 0, 0.25f}).normalized() * 25;
    addLimb(body, sway, shoulder, elbow, 5, right ? 16 : 15, right ? 18 : 17);        // upper arm
    addLimb(body, sway, elbow, wrist, 4, right ? 20 : 19, right ? 22 : 21);           // lower arm
    addLimb(body, sway, wrist, wrist + dir * 4, 4.5f, right ? 3 : 4, right ? 3 : 4);  // hand
  }
  return body;
}

// A flared tube cut as an annular sector (so it is exactly developable), sewn along its straight
// edges at the back and pinned at its top ring, which follows the body.
void addConeGarment(Scene& scene, float yTop, float topCircumference, float hemCircumference,
                    float length, std::function<Sway(float)> sway) {
  const float sector = (hemCircumference - topCircumference) / length;  // radians of the pattern
  const float r0 = topCircumference / sector;
  const float slope = std::sqrt(1 - std::pow(sector / (2 * kPi), 2));
  const int rows = static_cast<int>(std::round(length / kSpacing));
  const int cols = static_cast<int>(std::ceil(hemCircumference / kSpacing));
  Cloth& cloth = scene.cloth;
  std::vector<std::vector<int>> id(rows + 1, std::vector<int>(cols + 1));
  std::vector<std::pair<int, Vec3>> pins;
  for (int k = 0; k <= rows; ++k) {
    const float r = r0 + length * k / rows;
    for (int c = 0; c <= cols; ++c) {
      const float theta = sector * c / cols;
      const float phi = kPi + 2 * kPi * c / cols;  // the seam runs down the back
      const float rho = r * sector / (2 * kPi);
      const Vec3 start{rho * std::sin(phi), yTop - (r - r0) * slope, rho * std::cos(phi)};
      id[k][c] = cloth.addParticle(start, r * std::cos(theta), r * std::sin(theta), 0);
      if (k == 0) pins.push_back({id[k][c], start});
    }
  }
  for (int k = 0; k < rows; ++k)
    for (int c = 0; c < cols; ++c) {
      cloth.addTriangle(id[k][c], id[k + 1][c], id[k + 1][c + 1]);
      cloth.addTriangle(id[k][c], id[k + 1][c + 1], id[k][c + 1]);
    }
  for (int k = 0; k <= rows; ++k) cloth.addSeam(id[k][0], id[k][cols]);
  for (const auto& [p, start] : pins) cloth.pin(p);
  cloth.finish();
  cloth.orientOutwards({0, yTop, 0}, true);
  scene.animate = [pins, sway](Cloth& c, Cloth::Settings&, float t) {
    const Sway s = sway(t);
    for (const auto& [p, start] : pins) c.setPinTarget(p, s.apply(start));
  };
}

Scene sheetScene(const Variation& var) {
  Scene scene;
  scene.texture = "checks";
  const int n = static_cast<int>(60 / kSpacing);
  std::vector<std::vector<int>> id(n + 1, std::vector<int>(n + 1));
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j) {
      const float u = i * kSpacing, v = j * kSpacing;
      id[i][j] = scene.cloth.addParticle({u - 30, 18, v - 30}, u, v, 0);
    }
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      // Alternating diagonals, so the mesh has no preferred fold direction.
      if ((i + j) % 2 == 0) {
        scene.cloth.addTriangle(id[i][j], id[i + 1][j], id[i + 1][j + 1]);
        scene.cloth.addTriangle(id[i][j], id[i + 1][j + 1], id[i][j + 1]);
      } else {
        scene.cloth.addTriangle(id[i][j], id[i + 1][j], id[i][j + 1]);
        scene.cloth.addTriangle(id[i + 1][j], id[i + 1][j + 1], id[i][j + 1]);
      }
    }
  scene.cloth.finish();
  scene.cloth.orientOutwards({0, 0, 0}, false);
  scene.motionStart = 1.2f;
  scene.recordStart = 1.7f;
  const float start = scene.motionStart, full = scene.recordStart;
  scene.body = [start, full, var](float t) {
    const float e = var.amplitude * envelope(t, start, full),
                w = 2 * kPi * 0.6f * (t - start) + var.phase;
    const Vec3 c{12 * std::sin(w) * e, 3 * std::sin(2 * w) * e, 4 * std::sin(0.5f * w) * e};
    return Body{capsule(c, c, 16, 2, 1)};
  };
  scene.animate = [](Cloth&, Cloth::Settings&, float) {};
  return scene;
}

std::function<Sway(float)> walkingSway(float start, float full, const Variation& var) {
  return [start, full, var](float t) {
    const float e = var.amplitude * envelope(t, start, full),
                w = 2 * kPi * 0.45f * (t - start) + var.phase;
    return Sway{{11 * std::sin(w) * e, 1.5f * std::sin(2 * w) * e, 0},
                degrees(12) * std::sin(w) * e};
  };
}

Scene walkingScene(bool dress, const Variation& var) {
  Scene scene;
  scene.texture = dress ? "prints" : "stripes";
  scene.motionStart = 1.2f;
  scene.recordStart = 1.8f;
  const auto sway = walkingSway(scene.motionStart, scene.recordStart, var);
  if (dress)
    addConeGarment(scene, 20, 2 * kPi * 15.5f, 210, 95, sway);  // strapless, under the arms
  else
    addConeGarment(scene, 6, 2 * kPi * 19.0f, 190, 55, sway);
  const float start = scene.motionStart, full = scene.recordStart;
  scene.body = [sway, start, full, var](float t) {
    const float e = var.amplitude * envelope(t, start, full),
                w = 2 * kPi * 0.9f * (t - start) + 2 * var.phase;
    return person(sway(t), degrees(24) * std::sin(w) * e, 0.0f, 0.0f, true);
  };
  return scene;
}

Scene tshirtScene(const Variation& var) {
  Scene scene;
  scene.texture = "stripes";
  scene.motionStart = 1.2f;
  scene.recordStart = 2.0f;
  Cloth& cloth = scene.cloth;
  const int xs = 46, body = 28, yBottom = -24, yTop = 40, sleeveBottom = 18;
  auto inside = [&](int x, int y) {
    return y >= yBottom && y <= yTop && x >= -xs && x <= xs &&
           (std::abs(x) <= body || y >= sleeveBottom);
  };
  std::map<std::pair<int, int>, int> front, back;
  for (int y = yBottom; y <= yTop; y += 2)
    for (int x = -xs; x <= xs; x += 2) {
      if (!inside(x, y)) continue;
      front[{x, y}] = cloth.addParticle({float(x), float(y), 18}, float(x), float(y), 0);
      back[{x, y}] = cloth.addParticle({float(x), float(y), -18}, float(-x), float(y), 1);
    }
  for (auto* panel : {&front, &back})
    for (const auto& [xy, p] : *panel) {
      const auto [x, y] = xy;
      if (!panel->count({x + 2, y}) || !panel->count({x, y + 2}) || !panel->count({x + 2, y + 2}))
        continue;
      cloth.addTriangle(p, panel->at({x + 2, y}), panel->at({x + 2, y + 2}));
      cloth.addTriangle(p, panel->at({x + 2, y + 2}), panel->at({x, y + 2}));
    }
  for (const auto& [xy, p] : front) {
    const auto [x, y] = xy;
    const bool boundary =
        !inside(x - 2, y) || !inside(x + 2, y) || !inside(x, y - 2) || !inside(x, y + 2);
    const bool open = (y == yTop && std::abs(x) < 8) || y == yBottom || std::abs(x) == xs;
    if (boundary && !open) cloth.addSeam(p, back.at(xy));
  }
  cloth.finish();
  cloth.orientOutwards({0, 0, 0}, false);
  const float start = scene.motionStart, full = scene.recordStart;
  scene.animate = [](Cloth&, Cloth::Settings& settings, float t) {
    // Sew the panels round the body first, weightless; then let gravity settle the shirt.
    settings.seamOpen = std::max(0.0f, 1.0f - t / 0.6f);
    settings.gravity = 981.0f * envelope(t, 0.6f, 0.9f);
  };
  scene.body = [start, full, var](float t) {
    const float e = var.amplitude * envelope(t, start, full),
                w = 2 * kPi * 0.55f * (t - start) + var.phase;
    const Sway sway{{10 * std::sin(w) * e, 0, 0}, degrees(15) * std::sin(0.5f * w) * e};
    const float raise = degrees(90) - e * degrees(50 + 22 * std::sin(w));
    return person(sway, 0.0f, raise, degrees(15) * std::sin(w) * e, false);
  };
  return scene;
}

}  // namespace

const std::vector<std::string>& scenePresets() {
  static const std::vector<std::string> names{"sheet", "skirt", "dress", "tshirt"};
  return names;
}

Scene makeScene(const std::string& preset, unsigned seed) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  Variation var;
  var.phase = 2 * kPi * unit(random);
  var.amplitude = 0.85f + 0.3f * unit(random);
  if (preset == "sheet") return sheetScene(var);
  if (preset == "skirt") return walkingScene(false, var);
  if (preset == "dress") return walkingScene(true, var);
  if (preset == "tshirt") return tshirtScene(var);
  throw Error("unknown synthetic preset '" + preset + "' (use sheet, skirt, dress or tshirt)");
}

}  // namespace weft::synth
