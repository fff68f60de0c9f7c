#include "synth/SynthJob.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <set>

#include "clip/Clip.h"
#include "clip/ClipSettings.h"
#include "color/ColorConfig.h"
#include "common/AtomicFile.h"
#include "common/Error.h"
#include "io/DensePose.h"
#include "io/FlowIO.h"
#include "io/ImageIO.h"
#include "synth/Occluder.h"
#include "synth/Rasterizer.h"
#include "synth/RenderMesh.h"
#include "synth/Scene.h"

namespace fs = std::filesystem;

namespace weft {

namespace {

using synth::Vec3;

constexpr float kPi = 3.14159265358979f;
constexpr float kAmbient = 0.3f;
constexpr int kRenderSubdivisions = 1;
const Vec3 kLight = Vec3{-0.4f, 0.6f, 0.7f}.normalized();  // from the upper left, in front

// The scene's light (SynthSettings::light), linear RGB as a function of the normal: an ambient
// term and a key from the upper left, white or pink; "mixed" has a warm key, a cool fill from the
// right and a bluish ambient; "moving" is white with a key that sweeps from the upper left to the
// upper right over the clip (forFrame). White is exactly the generator's light before it had
// colours.
struct Light {
  std::array<float, 3> ambient{kAmbient, kAmbient, kAmbient};
  std::array<float, 3> key{1 - kAmbient, 1 - kAmbient, 1 - kAmbient}, fill{0, 0, 0};
  Vec3 keyDirection = kLight;
  Vec3 fillDirection = Vec3{0.75f, 0.1f, 0.65f}.normalized();
  bool white = true, moving = false;

  explicit Light(const std::string& kind) {
    if (kind == "white") return;
    if (kind == "moving") {
      moving = true;
      return;
    }
    white = false;
    // Colours of luminance 1, so that the light is as bright as the white one.
    auto ofLuminanceOne = [](std::array<float, 3> c) {
      const float y = rec709Luminance(c[0], c[1], c[2]);
      for (float& v : c) v /= y;
      return c;
    };
    auto scaled = [](std::array<float, 3> c, float k) {
      for (float& v : c) v *= k;
      return c;
    };
    if (kind == "coloured") {
      const auto pink = ofLuminanceOne({1.0f, 0.55f, 0.72f});
      ambient = scaled(pink, kAmbient);
      key = scaled(pink, 1 - kAmbient);
    } else if (kind == "mixed") {
      ambient = scaled(ofLuminanceOne({0.85f, 0.9f, 1.0f}), 0.25f);
      key = scaled(ofLuminanceOne({1.0f, 0.74f, 0.5f}), 0.55f);
      fill = scaled(ofLuminanceOne({0.5f, 0.7f, 1.0f}), 0.4f);
    } else {
      throw Error("synth: light '" + kind + "' is unknown (use white, coloured, mixed or moving)");
    }
  }
  // The light of frame f of `frames`: the moving key at its place, 60 degrees left of the view
  // at the first frame to 60 degrees right at the last.
  Light forFrame(int f, int frames) const {
    Light l = *this;
    if (!moving) return l;
    const float phi = (kPi / 3) * (frames > 1 ? 2.0f * f / (frames - 1) - 1 : 0.0f);
    l.keyDirection = Vec3{0.8f * std::sin(phi), 0.5f, 0.3f + 0.5f * std::cos(phi)}.normalized();
    return l;
  }
  std::array<float, 3> at(const Vec3& n) const {
    const float k = std::max(0.0f, n.dot(keyDirection)), f = std::max(0.0f, n.dot(fillDirection));
    return {ambient[0] + key[0] * k + fill[0] * f, ambient[1] + key[1] * k + fill[1] * f,
            ambient[2] + key[2] * k + fill[2] * f};
  }
  // What a wall facing the camera gets, of luminance 1: the tint of the whole scene.
  std::array<float, 3> wallTint() const {
    if (white) return {1, 1, 1};
    auto c = at(Vec3{0, 0, 1});
    const float y = rec709Luminance(c[0], c[1], c[2]);
    for (float& v : c) v /= y;
    return c;
  }
};

// The garment's print, as a function of the pattern coordinates in cm.
struct Print {
  std::string kind;
  std::array<float, 3> a, b, c;  // linear albedo
  float angle = 0;
  float period = 5;

  std::array<float, 3> at(float u, float v) const {
    if (kind == "plain") return a;
    const float ca = std::cos(angle), sa = std::sin(angle);
    const float s = (ca * u + sa * v) / period, t = (-sa * u + ca * v) / period;
    if (kind == "stripes") {
      const float f = s - std::floor(s);
      return f < 0.5f ? a : (f < 0.62f ? c : b);
    }
    if (kind == "checks")
      return (static_cast<int>(std::floor(s)) + static_cast<int>(std::floor(t))) % 2 ? a : b;
    // prints: staggered dots with a smaller dot between them
    const float row = std::floor(t);
    const float sx = s + 0.5f * (static_cast<int>(row) % 2);
    const float dx = sx - std::floor(sx) - 0.5f, dy = t - row - 0.5f;
    if (dx * dx + dy * dy < 0.28f * 0.28f) return c;
    const float ex = sx - std::floor(sx), ey = t - row;
    if (ex * ex + ey * ey < 0.1f * 0.1f) return b;
    return a;
  }
};

Print makePrint(const std::string& kind, unsigned seed) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  auto colour = [&](float lo, float hi) {
    return std::array<float, 3>{lo + (hi - lo) * unit(random), lo + (hi - lo) * unit(random),
                                lo + (hi - lo) * unit(random)};
  };
  Print print;
  print.kind = kind;
  print.a = colour(0.35f, 0.8f);
  print.b = colour(0.03f, 0.25f);
  print.c = colour(0.1f, 0.7f);
  print.angle = (unit(random) - 0.5f) * kPi / 3;
  print.period = kind == "checks" ? 6.0f : 5.0f;
  return print;
}

// What stands behind the garment. Cluttered: a wallpaper whose ground is within a few percent of
// the print's main colour (so that colour alone cannot cut the garment out), with faint stripes,
// and posters of other prints hung over it, some behind the garment.
class Backdrop {
 public:
  Backdrop(const std::string& kind, const Print& garment, int size, unsigned seed)
      : cluttered_(kind == "cluttered"), size_(size) {
    if (!cluttered_) return;
    std::mt19937 random(seed * 7919u + 13u);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    for (int c = 0; c < 3; ++c)
      wall_[c] = std::clamp(garment.a[c] * (0.94f + 0.12f * unit(random)), 0.0f, 1.0f);
    const char* kinds[] = {"checks", "stripes", "prints"};
    for (int k = 0; k < 5; ++k) {
      Poster p;
      p.print = makePrint(kinds[k % 3], seed * 31u + k);
      p.print.period = 2.5f + 2 * unit(random);
      p.x0 = unit(random) * 0.8f, p.y0 = unit(random) * 0.8f;
      p.x1 = p.x0 + 0.15f + 0.25f * unit(random), p.y1 = p.y0 + 0.15f + 0.3f * unit(random);
      posters_.push_back(p);
    }
  }

  //! Linear colour at pixel (x, y).
  std::array<float, 3> at(int x, int y) const {
    const float fx = (x + 0.5f) / size_, fy = (y + 0.5f) / size_;
    if (!cluttered_) return {0.08f + 0.06f * fy, 0.09f + 0.05f * fy, 0.11f + 0.03f * fy};
    for (auto p = posters_.rbegin(); p != posters_.rend(); ++p)
      if (fx >= p->x0 && fx < p->x1 && fy >= p->y0 && fy < p->y1)
        return p->print.at(64 * (fx - p->x0), 64 * (fy - p->y0));
    const float stripe = std::fmod(64 * fx, 6.0f) < 1.5f ? 0.92f : 1.0f;
    return {wall_[0] * stripe, wall_[1] * stripe, wall_[2] * stripe};
  }

 private:
  struct Poster {
    Print print;
    float x0, y0, x1, y1;  // share of the frame
  };
  bool cluttered_;
  int size_;
  std::array<float, 3> wall_{};
  std::vector<Poster> posters_;
};

// One frame's simulated state.
struct FrameState {
  std::vector<Vec3> cloth;
  synth::Body body;
  double strain = 0;
};

// Everything known at one pixel of one frame.
struct FrameRaster {
  synth::MeshRaster cloth;
  synth::BodyRaster body;
  synth::BodyRaster occluder;
  std::vector<char> garment;  // the cloth is nearer than the body: the garment's silhouette
  std::vector<char> covered;  // the occluder is the nearest surface (over the cloth or not)
};

FrameRaster rasterize(const FrameState& state, const synth::RenderMesh& cloth,
                      const synth::Body& occluder, const synth::OrthoCamera& camera) {
  FrameRaster r{synth::rasterizeMesh(state.cloth, cloth.triangles(), camera),
                synth::rasterizeBody(state.body, camera),
                synth::rasterizeBody(occluder, camera),
                {},
                {}};
  r.garment.resize(r.cloth.triangle.size());
  r.covered.resize(r.garment.size());
  for (size_t i = 0; i < r.garment.size(); ++i) {
    r.garment[i] = r.cloth.triangle[i] >= 0 && r.cloth.depth[i] > r.body.depth[i];
    r.covered[i] = r.occluder.depth[i] > std::max(r.cloth.depth[i], r.body.depth[i]);
  }
  return r;
}

Vec3 interpolate(const std::vector<Vec3>& values, const std::array<int, 3>& tri,
                 const std::array<float, 3>& w) {
  return values[tri[0]] * w[0] + values[tri[1]] * w[1] + values[tri[2]] * w[2];
}

// Flow from `from` to the frame whose cloth is `to`, with occlusion: the surface point must be the
// nearest surface at its new pixel (within a depth tolerance that grows with the pixel size), and
// not behind the occluder in either frame.
void flowBetween(const FrameRaster& from, const synth::RenderMesh& cloth,
                 const std::vector<Vec3>& to, const FrameRaster& toRaster,
                 const synth::OrthoCamera& camera, Image& flow, Image& occluded) {
  flow = Image::make(camera.width, camera.height, 2);
  occluded = Image::make(camera.width, camera.height, 1);
  occluded.storedType = PixelType::UInt8;
  const float tolerance = 1.0f + 3.0f * camera.cmPerPixel;
  for (int y = 0; y < camera.height; ++y)
    for (int x = 0; x < camera.width; ++x) {
      const size_t i = static_cast<size_t>(y) * camera.width + x;
      if (!from.garment[i]) continue;
      const auto& tri = cloth.triangles()[from.cloth.triangle[i]];
      const Vec3 p = interpolate(to, tri, from.cloth.weights[i]);
      const float cx = camera.column(p), cy = camera.row(p);
      flow.at(x, y, 0) = cx - (x + 0.5f);
      flow.at(x, y, 1) = cy - (y + 0.5f);
      const int tx = static_cast<int>(std::floor(cx)), ty = static_cast<int>(std::floor(cy));
      bool visible =
          !from.covered[i] && tx >= 0 && ty >= 0 && tx < camera.width && ty < camera.height;
      if (visible) {
        const size_t j = static_cast<size_t>(ty) * camera.width + tx;
        visible = toRaster.garment[j] && !toRaster.covered[j] &&
                  std::abs(toRaster.cloth.depth[j] - p.z) < tolerance;
      }
      occluded.at(x, y) = visible ? 0.0f : 1.0f;
    }
}

// One instant of the clip as the camera sees it: the frame's linear colour, and the truth behind
// it (the albedo and shading of what is seen, the cloth's UV where the garment is seen, the
// cloth's normal wherever the garment is, seen or behind the occluder).
struct Exposure {
  Image colour, albedo, shading, uv, seen, normal;
};

Exposure expose(const FrameRaster& r, const std::vector<Vec3>& cloth, const synth::RenderMesh& mesh,
                const Print& print, const Backdrop& backdrop, const Light& light,
                const synth::OrthoCamera& camera) {
  const int w = camera.width, h = camera.height;
  const std::vector<Vec3> normals = synth::vertexNormals(cloth, mesh.triangles());
  const std::array<float, 3> tint = light.wallTint();
  Exposure e{Image::make(w, h, 3), Image::make(w, h, 3), Image::make(w, h, light.white ? 1 : 3),
             Image::make(w, h, 4), Image::make(w, h, 1), Image::make(w, h, 3)};
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const size_t i = static_cast<size_t>(y) * w + x;
      std::array<float, 3> colour = backdrop.at(x, y);
      for (int c = 0; c < 3; ++c) colour[c] *= tint[c];
      if (r.body.depth[i] > -1e30f) {
        const auto s = light.at(r.body.normal[i]);
        colour = {0.62f * s[0], 0.42f * s[1], 0.33f * s[2]};
      }
      auto setShading = [&](const std::array<float, 3>& s) {
        for (int c = 0; c < e.shading.channels; ++c) e.shading.at(x, y, c) = s[c];
      };
      if (r.garment[i]) {
        const auto& tri = mesh.triangles()[r.cloth.triangle[i]];
        const auto& wt = r.cloth.weights[i];
        const Vec3 n = interpolate(normals, tri, wt).normalized();
        e.normal.at(x, y, 0) = n.x, e.normal.at(x, y, 1) = n.y, e.normal.at(x, y, 2) = n.z;
        const Vec3 facing = n.z >= 0 ? n : n * -1.0f;  // the side the camera sees
        const auto s = light.at(facing);
        float u = 0, v = 0;
        for (int k = 0; k < 3; ++k) {
          u += wt[k] * mesh.pattern()[tri[k]][0];
          v += wt[k] * mesh.pattern()[tri[k]][1];
        }
        const auto a = print.at(u, v);
        for (int c = 0; c < 3; ++c) {
          colour[c] = a[c] * s[c];
          e.albedo.at(x, y, c) = a[c];
        }
        setShading(s);
        e.uv.at(x, y, 0) = u / camera.cmPerPixel;  // pixels of arc length
        e.uv.at(x, y, 1) = v / camera.cmPerPixel;
        e.uv.at(x, y, 2) = static_cast<float>(mesh.panels()[tri[0]]);
        e.uv.at(x, y, 3) = 1;
        e.seen.at(x, y) = 1;
      }
      if (r.covered[i]) {
        // The occluder in front: gt/ knows the skin's albedo and light, and no cloth is seen.
        const auto s = light.at(r.occluder.normal[i]);
        const std::array<float, 3> skin{0.68f, 0.47f, 0.37f};
        for (int c = 0; c < 3; ++c) colour[c] = skin[c] * s[c], e.albedo.at(x, y, c) = skin[c];
        setShading(s);
        for (int c = 0; c < 4; ++c) e.uv.at(x, y, c) = 0;
        e.seen.at(x, y) = 0;
      }
      for (int c = 0; c < 3; ++c) e.colour.at(x, y, c) = colour[c];
    }
  return e;
}

// The offsets, in simulation steps, of the instants a shutter of `angle` degrees averages for one
// frame (centred on it; one instant, 0, for no blur).
std::vector<int> shutterSteps(double angle, int substeps) {
  if (angle <= 0) return {0};
  constexpr int kInstants = 5;
  std::vector<int> steps;
  for (int k = 0; k < kInstants; ++k) {
    const int step = static_cast<int>(
        std::lround((double(k) / (kInstants - 1) - 0.5) * angle / 360.0 * substeps));
    if (steps.empty() || steps.back() != step) steps.push_back(step);
  }
  return steps;
}

// The camera's grain on a frame in its stored values (the same for the frame and its answer).
Image grainOf(const SynthSettings& s, int frame) {
  Image noise = Image::make(s.size, s.size, 3);
  if (s.grain <= 0) return noise;
  std::mt19937 random(s.seed * 1000003u + static_cast<unsigned>(frame));
  std::normal_distribution<float> normal(0.0f, static_cast<float>(s.grain));
  for (float& v : noise.pixels) v = normal(random);
  return noise;
}

void validate(const SynthSettings& s) {
  synth::makeScene(s.preset, s.seed);  // throws for an unknown preset
  if (s.frames < 1 || s.frames > 10000) throw Error("synth: --frames must be 1 to 10000");
  if (s.size < 16 || s.size > 8192) throw Error("synth: --size must be 16 to 8192 pixels");
  if (s.fps <= 0) throw Error("synth: --fps must be positive");
  if (s.substeps < 1 || s.iterations < 1)
    throw Error("synth: substeps and iterations must be >= 1");
  synth::Occluder(s.occluder, s.occluderShare, s.frames, {});  // throws for a bad kind or share
  Light{s.light};                                              // throws for an unknown light
  if (!(s.grain >= 0 && s.grain <= 0.5)) throw Error("synth: --grain must be 0 to 0.5");
  if (!(s.shutterAngle >= 0 && s.shutterAngle <= 360))
    throw Error("synth: --shutter must be 0 to 360 degrees");
  if (s.background != "plain" && s.background != "cluttered")
    throw Error("synth: background '" + s.background + "' is unknown (use plain or cluttered)");
  const std::vector<std::string> prints{"auto", "stripes", "checks", "prints", "plain"};
  if (std::find(prints.begin(), prints.end(), s.texture) == prints.end())
    throw Error("synth: texture '" + s.texture +
                "' is unknown (use stripes, checks, prints, plain)");
}

}  // namespace

SynthReport runSynth(const SynthSettings& settings, const fs::path& out,
                     const ProgressSink& progress, const AnswerRenderer& answer) {
  validate(settings);
  synth::Scene scene = synth::makeScene(settings.preset, settings.seed);
  synth::Cloth& cloth = scene.cloth;

  // Simulate first (the camera frames the garment over the whole clip), recording each frame.
  const float dt = static_cast<float>(1.0 / (settings.fps * settings.substeps));
  const int settleSteps = static_cast<int>(std::ceil(scene.recordStart / dt));
  const std::vector<int> shutter = shutterSteps(settings.shutterAngle, settings.substeps);
  const int totalSteps = settleSteps + (settings.frames - 1) * settings.substeps + shutter.back();
  synth::Cloth::Settings physics;
  physics.iterations = settings.iterations;
  std::vector<FrameState> frames;
  std::map<int, FrameState> instants;  // by step: what the open shutter sees besides the frames
  std::set<int> instantSteps;
  for (int f = 0; f < settings.frames; ++f)
    for (int offset : shutter)
      if (offset != 0) instantSteps.insert(settleSteps + f * settings.substeps + offset);
  for (int step = 0; step <= totalSteps; ++step) {
    const float t = step * dt;
    scene.animate(cloth, physics, t);
    const synth::Body body = scene.body(t);
    if (step > 0) cloth.step(dt, body, physics);
    if (step >= settleSteps && (step - settleSteps) % settings.substeps == 0 &&
        int(frames.size()) < settings.frames)
      frames.push_back({cloth.positions(), body, cloth.meanStrain()});
    if (instantSteps.count(step)) instants[step] = {cloth.positions(), body, 0};
    if (step % 64 == 0)
      reportProgress(progress, 0.5 * step / totalSteps, "simulating " + settings.preset);
  }

  // Render a smoother mesh than the one simulated (see RenderMesh).
  const synth::RenderMesh mesh(cloth, kRenderSubdivisions);
  for (auto& f : frames) f.cloth = mesh.positions(f.cloth);
  for (auto& [step, f] : instants) f.cloth = mesh.positions(f.cloth);

  // One camera for the clip: the garment's bounds over all frames, with a margin.
  float x0 = std::numeric_limits<float>::max(), x1 = -x0, y0 = x0, y1 = -x0, z1 = -x0;
  for (const auto& f : frames)
    for (const Vec3& p : f.cloth) {
      x0 = std::min(x0, p.x), x1 = std::max(x1, p.x), y0 = std::min(y0, p.y),
      y1 = std::max(y1, p.y), z1 = std::max(z1, p.z);
    }
  const synth::Occluder occluder(settings.occluder, settings.occluderShare, settings.frames,
                                 {x0, x1, y0, y1, z1});
  synth::OrthoCamera camera;
  camera.width = camera.height = settings.size;
  camera.cmPerPixel = 1.15f * std::max(x1 - x0, y1 - y0) / settings.size;
  camera.left = 0.5f * (x0 + x1) - 0.5f * settings.size * camera.cmPerPixel;
  camera.top = 0.5f * (y0 + y1) + 0.5f * settings.size * camera.cmPerPixel;

  ClipSettings clipSettings;
  clipSettings.fps = settings.fps;
  clipSettings.cmPerPixel = camera.cmPerPixel;
  fs::create_directories(out);
  writeClipSettings(out / "clip.json", clipSettings);

  const Print print =
      makePrint(settings.texture == "auto" ? scene.texture : settings.texture, settings.seed);
  const Backdrop backdrop(settings.background, print, settings.size, settings.seed);
  const Light sceneLight(settings.light);
  const auto colors = ColorConfig::builtIn();
  const int w = camera.width, h = camera.height;
  SynthReport report;
  report.cmPerPixel = camera.cmPerPixel;
  double garmentPixels = 0, tilted = 0, flowSum = 0, flowPixels = 0, occludedPixels = 0;
  double coverSum = 0;

  std::vector<FrameRaster> rasters(frames.size());
  auto rasterAt = [&](int i) -> const FrameRaster& {
    if (rasters[i].garment.empty()) rasters[i] = rasterize(frames[i], mesh, occluder.at(i), camera);
    return rasters[i];
  };
  const ColorLabel data = colors->label(color_role::kData),
                   linear = colors->label(colors->linearSpace());
  for (int f = 0; f < settings.frames; ++f) {
    reportProgress(
        progress, 0.5 + 0.5 * f / settings.frames,
        "rendering frame " + std::to_string(f + 1) + " of " + std::to_string(settings.frames));
    const FrameRaster& r = rasterAt(f);
    const Light light = sceneLight.forFrame(f, settings.frames);
    const Exposure truth = expose(r, frames[f].cloth, mesh, print, backdrop, light, camera);

    // The frame (and its answer) through the open shutter: the mean of its instants.
    Image frame = Image::make(w, h, 3), answered = Image::make(w, h, 3);
    for (int offset : shutter) {
      const int step = settleSteps + f * settings.substeps + offset;
      std::optional<Exposure> instant;
      if (offset != 0)
        instant = expose(rasterize(instants.at(step), mesh, occluder.at(f), camera),
                         instants.at(step).cloth, mesh, print, backdrop, light, camera);
      const Exposure& e = instant ? *instant : truth;
      for (size_t i = 0; i < frame.pixels.size(); ++i)
        frame.pixels[i] += e.colour.pixels[i] / shutter.size();
      if (answer) {
        const Image a = answer(e.colour, e.uv, e.shading, e.seen, camera.cmPerPixel);
        for (size_t i = 0; i < answered.pixels.size(); ++i)
          answered.pixels[i] += a.pixels[i] / shutter.size();
      }
    }
    const Image grain = grainOf(settings, f);
    auto encode = [&](Image& im) {
      colors->convert(im, colors->linearSpace(), color_role::kImages);
      for (size_t i = 0; i < im.pixels.size(); ++i)
        im.pixels[i] = std::clamp(im.pixels[i] + grain.pixels[i], 0.0f, 1.0f);
    };

    Image mask = Image::make(w, h, 1), normalMap = Image::make(w, h, 3);
    Image holdout = Image::make(w, h, 1);
    mask.storedType = holdout.storedType = PixelType::UInt8;
    size_t framePixels = 0, covered = 0;
    DensePoseIuv iuv;
    iuv.width = w;
    iuv.height = h;
    iuv.part.assign(static_cast<size_t>(w) * h, 0);
    iuv.u.assign(iuv.part.size(), 0.0f);
    iuv.v.assign(iuv.part.size(), 0.0f);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const size_t i = static_cast<size_t>(y) * w + x;
        if (r.body.depth[i] > -1e30f) {
          iuv.part[i] = r.body.part[i];
          iuv.u[i] = std::round(r.body.u[i] * 255) / 255;
          iuv.v[i] = std::round(r.body.v[i] * 255) / 255;
        }
        if (r.garment[i]) {
          mask.at(x, y) = 1;
          // Camera space: x right, y up, z towards the camera.
          for (int c = 0; c < 3; ++c) normalMap.at(x, y, c) = truth.normal.at(x, y, c);
          ++garmentPixels, ++framePixels;
          if (std::abs(truth.normal.at(x, y, 2)) < std::cos(25 * kPi / 180)) ++tilted;
        }
        if (r.covered[i]) {
          // What a normal estimator and DensePose would see of the occluder, while the mask keeps
          // the garment's silhouette (no holdout was made) and gt/ knows better.
          const Vec3& n = r.occluder.normal[i];
          iuv.part[i] = r.occluder.part[i];
          iuv.u[i] = std::round(r.occluder.u[i] * 255) / 255;
          iuv.v[i] = std::round(r.occluder.v[i] * 255) / 255;
          holdout.at(x, y) = 1;
          if (r.garment[i]) {
            normalMap.at(x, y, 0) = n.x, normalMap.at(x, y, 1) = n.y, normalMap.at(x, y, 2) = n.z;
            ++covered;
          }
        }
      }
    encode(frame);
    const std::string name = frameFileName(f, "");
    writeImage(out / "frames" / (name + ".png"), frame, PixelType::UInt8);
    if (answer) {
      encode(answered);
      writeImage(out / "gt/answer" / (name + ".png"), answered, PixelType::UInt8);
    }
    writeImage(out / "masks" / (name + ".png"), mask);
    writeImage(out / "normals" / (name + ".exr"), normalMap, PixelType::Float, data);
    writeDensePose(out / "densepose" / (name + ".png"), iuv);
    writeImage(out / "gt/uv" / (name + ".exr"), truth.uv, PixelType::Float, data);
    writeImage(out / "gt/albedo" / (name + ".exr"), truth.albedo, PixelType::Half, linear);
    writeImage(out / "gt/shading" / (name + ".exr"), truth.shading, PixelType::Half, linear);
    if (settings.occluder != "none") writeImage(out / "gt/holdout" / (name + ".png"), holdout);
    if (covered > 0) ++report.occluderFrames, coverSum += double(covered) / framePixels;

    Image flow, occluded;
    if (f + 1 < settings.frames) {
      flowBetween(r, mesh, frames[f + 1].cloth, rasterAt(f + 1), camera, flow, occluded);
      writeFlow(out / "gt/flow/fwd" / (name + ".flo"), flow);
      writeImage(out / "gt/occlusion/fwd" / (name + ".png"), occluded);
      for (size_t i = 0; i < r.garment.size(); ++i) {
        if (!r.garment[i]) continue;
        flowSum += std::hypot(flow.pixels[2 * i], flow.pixels[2 * i + 1]);
        ++flowPixels;
        occludedPixels += occluded.pixels[i];
      }
    }
    if (f > 0) {
      flowBetween(r, mesh, frames[f - 1].cloth, rasterAt(f - 1), camera, flow, occluded);
      writeFlow(out / "gt/flow/bwd" / (name + ".flo"), flow);
      writeImage(out / "gt/occlusion/bwd" / (name + ".png"), occluded);
    }
    if (f > 0) rasters[f - 1] = {};  // keep only the frames still needed
    report.meanStrain += frames[f].strain / settings.frames;
  }
  report.tiltedFraction = garmentPixels > 0 ? tilted / garmentPixels : 0;
  report.meanFlow = flowPixels > 0 ? flowSum / flowPixels : 0;
  report.occludedFraction = flowPixels > 0 ? occludedPixels / flowPixels : 0;
  report.garmentFraction = garmentPixels / (static_cast<double>(w) * h * settings.frames);
  report.occluderCover = report.occluderFrames ? coverSum / report.occluderFrames : 0;
  writeTextAtomically(out / "gt/synth.json",
                      nlohmann::json{{"settings", settings}, {"report", report}}.dump(2) + "\n");
  reportProgress(progress, 1.0, "wrote " + out.string());
  return report;
}

}  // namespace weft
