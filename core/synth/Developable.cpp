#include "synth/Developable.h"

#include <algorithm>
#include <cmath>

#include "clip/Clip.h"
#include "clip/ClipSettings.h"
#include "common/Error.h"
#include "io/FlowIO.h"
#include "io/ImageIO.h"

namespace fs = std::filesystem;

namespace weft {

namespace {

constexpr double kPi = 3.14159265358979323846;

// One preset at one moment tau in [0, 1] of the clip, in pixels of a frame of side `size`.
struct Surface {
  double angle = 0;   // direction of s from the image's x axis
  double limit = 0;   // |s| beyond which the surface is not seen (the tube's sides)
  double shiftS = 0;  // the sheet's drift across and along the folds
  double shiftR = 0;
  double extentU = 0, extentV = 0;  // the garment: an ellipse of the material (U, V)
  std::vector<double> arc;          // U at s = -limit + k * kStep
  double (*slope)(const Surface&, double) = nullptr;
  double a1 = 0, k1 = 0, phase1 = 0, a2 = 0, k2 = 0, phase2 = 0, radius = 0;

  static constexpr double kStep = 0.02;

  double slopeAt(double s) const { return slope(*this, s); }
  // U at s, or NaN outside the seen part.
  double arcAt(double s) const {
    const double k = (s + limit) / kStep;
    if (!(k >= 0) || k > arc.size() - 1.0) return NAN;
    const size_t i = std::min(static_cast<size_t>(k), arc.size() - 2);
    return arc[i] + (k - i) * (arc[i + 1] - arc[i]);
  }
  // s at U (arc is increasing), or NaN where U is not on the seen part.
  double sAt(double u) const {
    if (!(u >= arc.front() && u <= arc.back())) return NAN;
    const size_t i =
        std::min<size_t>(std::upper_bound(arc.begin(), arc.end(), u) - arc.begin(), arc.size() - 1);
    const size_t lo = i == 0 ? 0 : i - 1;
    const double span = arc[lo + 1] - arc[lo];
    return -limit + (lo + (span > 0 ? (u - arc[lo]) / span : 0)) * kStep;
  }
  bool inGarment(double u, double v) const {
    const double a = u / extentU, b = v / extentV;
    const double angle = std::atan2(b, a);
    return std::hypot(a, b) < 1 + 0.04 * std::sin(3 * angle) + 0.03 * std::cos(5 * angle);
  }
};

double sines(const Surface& f, double s) {
  return f.a1 * f.k1 * std::cos(f.k1 * s + f.phase1) + f.a2 * f.k2 * std::cos(f.k2 * s + f.phase2);
}
double tube(const Surface& f, double s) {
  return -s / std::sqrt(f.radius * f.radius - s * s) + sines(f, s);
}

Surface surfaceAt(const std::string& preset, int size, double tau) {
  const double unit = size / 256.0;
  Surface f;
  f.slope = sines;
  f.limit = 0.75 * size;
  f.extentU = f.extentV = 0.4 * size;
  if (preset == "folds") {
    f.a1 = (7 + 2 * std::sin(4 * kPi * tau)) * unit, f.k1 = 2 * kPi / (48 * unit);
    f.phase1 = 3 * kPi * tau;
    f.shiftS = 6 * unit * std::sin(2 * kPi * tau), f.shiftR = 4 * unit * tau;
  } else if (preset == "diagonal-folds") {
    f.angle = 35 * kPi / 180;
    f.a1 = (4 + 1.5 * std::sin(2 * kPi * tau)) * unit, f.k1 = 2 * kPi / (40 * unit);
    f.phase1 = 2 * kPi * tau;
    f.a2 = 9 * unit, f.k2 = 2 * kPi / (96 * unit), f.phase2 = 0.5;
    f.shiftS = -5 * unit * tau, f.shiftR = 3 * unit * std::sin(2 * kPi * tau);
  } else if (preset == "tube") {
    f.slope = tube;
    f.radius = 0.47 * size;
    f.limit = 0.82 * f.radius;
    f.extentU = 0.6 * size;
    f.a1 = 1.2 * unit, f.k1 = 2 * kPi / (20 * unit), f.phase1 = 2 * kPi * tau;
    f.shiftR = 5 * unit * tau;
  } else {
    throw Error("synth: preset '" + preset + "' is not a developable surface");
  }
  // Arc length from s = 0 (U = 0 there), by the trapezoid rule on a fine step.
  const int steps = static_cast<int>(std::ceil(2 * f.limit / Surface::kStep));
  f.arc.assign(steps + 1, 0.0);
  const int zero = static_cast<int>(std::lround(f.limit / Surface::kStep));
  auto speed = [&](int k) { return std::hypot(1.0, f.slopeAt(-f.limit + k * Surface::kStep)); };
  for (int k = zero + 1; k <= steps; ++k)
    f.arc[k] = f.arc[k - 1] + 0.5 * Surface::kStep * (speed(k - 1) + speed(k));
  for (int k = zero - 1; k >= 0; --k)
    f.arc[k] = f.arc[k + 1] - 0.5 * Surface::kStep * (speed(k + 1) + speed(k));
  return f;
}

struct Sample {
  bool garment = false;
  double u = 0, v = 0, slope = 0;
};

Sample sampleAt(const Surface& f, int size, double px, double py) {
  const double c = std::cos(f.angle), s = std::sin(f.angle);
  const double x = px - 0.5 * size, y = py - 0.5 * size;
  const double across = c * x + s * y - f.shiftS, along = -s * x + c * y - f.shiftR;
  Sample out;
  out.u = f.arcAt(across);
  out.v = along;
  out.garment = std::isfinite(out.u) && f.inGarment(out.u, out.v);
  if (out.garment) out.slope = f.slopeAt(across);
  return out;
}

// Where the material point (u, v) is seen in the frame of `f`, in pixel coordinates.
bool positionOf(const Surface& f, int size, double u, double v, double& px, double& py) {
  const double across = f.sAt(u);
  if (!std::isfinite(across)) return false;
  const double c = std::cos(f.angle), s = std::sin(f.angle);
  const double a = across + f.shiftS, b = v + f.shiftR;
  px = c * a - s * b + 0.5 * size;
  py = s * a + c * b + 0.5 * size;
  return true;
}

void writeFlowBetween(const Surface& from, const Surface& to, int size, const fs::path& out,
                      const std::string& direction, const std::string& name) {
  Image flow = Image::make(size, size, 2), occluded = Image::make(size, size, 1);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const Sample p = sampleAt(from, size, x + 0.5, y + 0.5);
      if (!p.garment) continue;
      double qx, qy;
      if (!positionOf(to, size, p.u, p.v, qx, qy)) {
        occluded.at(x, y) = 1;
        continue;
      }
      flow.at(x, y, 0) = static_cast<float>(qx - (x + 0.5));
      flow.at(x, y, 1) = static_cast<float>(qy - (y + 0.5));
    }
  writeFlow(out / "flow" / direction / (name + ".flo"), flow);
  writeFlow(out / "gt/flow" / direction / (name + ".flo"), flow);
  writeImage(out / "gt/occlusion" / direction / (name + ".png"), occluded, PixelType::UInt8);
}

}  // namespace

const std::vector<std::string>& developablePresets() {
  static const std::vector<std::string> names{"folds", "diagonal-folds", "tube"};
  return names;
}

bool isDevelopablePreset(const std::string& preset) {
  const auto& names = developablePresets();
  return std::find(names.begin(), names.end(), preset) != names.end();
}

void writeDevelopableClip(const std::string& preset, int frames, int size, const fs::path& out) {
  if (!isDevelopablePreset(preset))
    throw Error("synth: preset '" + preset + "' is not a developable surface");
  if (size < 32 || size > 4096) throw Error("synth: --size must be 32 to 4096 pixels");
  if (frames < 1 || frames > 10000) throw Error("synth: --frames must be 1 to 10000");
  ClipSettings settings;
  settings.normals.yUp = false;  // stored in the image frame
  settings.cmPerPixel = 1;
  fs::create_directories(out);
  writeClipSettings(out / "clip.json", settings);
  auto tauOf = [&](int t) { return frames > 1 ? double(t) / (frames - 1) : 0.0; };
  const double light[3] = {-0.3, -0.5, 0.81};  // from the upper left, in front (y down)
  const double check = 12.0 * size / 256;
  for (int t = 0; t < frames; ++t) {
    const Surface f = surfaceAt(preset, size, tauOf(t));
    const std::string name = frameFileName(t, "");
    Image frame = Image::make(size, size, 3), mask = Image::make(size, size, 1),
          normals = Image::make(size, size, 3), uv = Image::make(size, size, 4);
    for (int y = 0; y < size; ++y)
      for (int x = 0; x < size; ++x) {
        const Sample p = sampleAt(f, size, x + 0.5, y + 0.5);
        const float background = 0.25f + 0.1f * y / size;
        for (int c = 0; c < 3; ++c) frame.at(x, y, c) = background;
        if (!p.garment) continue;
        const double len = std::hypot(1.0, p.slope);
        const double n[3] = {-p.slope * std::cos(f.angle) / len, -p.slope * std::sin(f.angle) / len,
                             1 / len};
        const double shade =
            0.3 + 0.7 * std::max(0.0, n[0] * light[0] + n[1] * light[1] + n[2] * light[2]);
        const bool dark = (static_cast<int>(std::floor(p.u / check)) +
                           static_cast<int>(std::floor(p.v / check))) %
                          2;
        const float albedo[3] = {dark ? 0.2f : 0.85f, dark ? 0.3f : 0.7f, dark ? 0.55f : 0.4f};
        for (int c = 0; c < 3; ++c) {
          frame.at(x, y, c) = static_cast<float>(albedo[c] * shade);
          normals.at(x, y, c) = static_cast<float>(n[c]);
        }
        mask.at(x, y) = 1;
        // Offset by the frame size so that every UV is positive, as a pattern's would be.
        uv.at(x, y, 0) = static_cast<float>(p.u + size);
        uv.at(x, y, 1) = static_cast<float>(p.v + size);
        uv.at(x, y, 3) = 1;
      }
    writeImage(out / "frames" / (name + ".png"), frame, PixelType::UInt8);
    writeImage(out / "masks" / (name + ".png"), mask, PixelType::UInt8);
    writeImage(out / "normals" / (name + ".exr"), normals, PixelType::Float, ColorLabel::data());
    writeImage(out / "gt/uv" / (name + ".exr"), uv, PixelType::Float, ColorLabel::data());
    if (t + 1 < frames)
      writeFlowBetween(f, surfaceAt(preset, size, tauOf(t + 1)), size, out, "fwd", name);
    if (t > 0) writeFlowBetween(f, surfaceAt(preset, size, tauOf(t - 1)), size, out, "bwd", name);
  }
}

}  // namespace weft
