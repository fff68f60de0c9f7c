#include "retexture/ExportJob.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>

#include "clip/Clip.h"
#include "clip/LayerOverlay.h"
#include "clip/UvMap.h"
#include "color/ColorConfig.h"
#include "common/Error.h"
#include "common/JsonFields.h"
#include "common/Parallel.h"
#include "io/FrameWriter.h"
#include "prepare/Shading.h"
#include "retexture/RenderJob.h"
#include "retexture/Retexture.h"

namespace fs = std::filesystem;

namespace weft {

namespace {
struct Fields {
  template <typename S, typename F>
  void operator()(S& s, F&& f) const {
    f("render", s.render);
    f("passes", s.passes);
    f("grid_video", s.gridVideo);
  }
};
}  // namespace

bool ExportSettings::operator==(const ExportSettings& o) const {
  return nlohmann::json(*this) == nlohmann::json(o);
}

void to_json(nlohmann::json& j, const ExportSettings& s) {
  fieldsToJson(j, s, Fields{});
}

void from_json(const nlohmann::json& j, ExportSettings& s) {
  fieldsFromJson(j, s, Fields{});
}

namespace {
constexpr float kGridOpacity = 0.9f;
constexpr double kMatteFeather = 1.5;  // as render's default edge
const char* const kPasses[] = {"stmap", "uv",    "albedo", "shading",
                               "matte", "grain", "motion", "grid"};

bool wants(const ExportSettings& s, const std::string& pass) {
  return std::find(s.passes.begin(), s.passes.end(), pass) != s.passes.end();
}
}  // namespace

void runExport(const Clip& clip, const ColorConfig& colors, const fs::path& uvFolder,
               const ExportSettings& settings, const fs::path& out, const fs::path& cacheFolder,
               const ProgressSink& progress) {
  for (const std::string& pass : settings.passes)
    if (std::find(std::begin(kPasses), std::end(kPasses), pass) == std::end(kPasses))
      throw Error("export pass '" + pass +
                  "' is unknown (use stmap, uv, albedo, shading, matte, grain, motion, grid)");
  checkRenderSettings(settings.render);
  const int last = lastFrameOf(clip, settings.render.firstFrame, settings.render.lastFrame);
  const bool cloth = wants(settings, "matte") || wants(settings, "grain");
  std::unique_ptr<FabricTexture> texture;
  if (wants(settings, "stmap") || wants(settings, "albedo") || cloth)
    texture = std::make_unique<FabricTexture>(settings.render.texture, colors, cacheFolder);
  std::unique_ptr<ShadingEstimator> shading;
  if (wants(settings, "shading") || cloth)
    shading = clipShading(clip, colors, uvFolder, settings.render, progressPart(progress, 0, 0.3));
  const bool withNormals = shading && shading->needsNormals();
  const bool withMotion = wants(settings, "motion") || (cloth && settings.render.shutterAngle > 0);
  const std::array<double, 3> grain =
      wants(settings, "grain") ? renderGrain(clip, settings.render) : std::array<double, 3>{};
  // The matte's cloth is the render's, with the export's own feather and the edge behind it.
  RenderSettings matteSettings = settings.render;
  matteSettings.featherPixels = kMatteFeather;
  matteSettings.edge = "background";
  auto writer = [&](const std::string& pass, const char* extension) {
    fs::create_directories(out / pass);
    const bool video = pass == "grid" && settings.gridVideo;
    const fs::path name = out / pass / (video ? pass + ".mp4" : pass + ".####." + extension);
    return std::make_unique<FrameWriter>(
        name.string(), clip.width(), clip.height(), clip.settings().fps,
        settings.render.sequenceStart,
        std::string(extension) == "exr" ? std::optional(PixelType::Float) : std::nullopt);
  };
  // UV, STMap and motion are data; the linear passes are in the scene-linear space (a coloured
  // shading ratio too: it scales light in those primaries); the grain is added in the clip's own
  // values, and the grid is drawn over the frames.
  std::map<std::string, std::unique_ptr<FrameWriter>> writers;
  for (const std::string& pass : settings.passes) {
    writers[pass] = writer(pass, pass == "grid" ? "png" : "exr");
    const bool data = pass == "stmap" || pass == "uv" || pass == "motion";
    writers[pass]->setColorLabel(colors.label(data ? std::string(color_role::kData)
                                              : pass == "grid" || pass == "grain"
                                                  ? clip.settings().colorSpace
                                                  : colors.linearSpace()));
  }

  const double cmPerPixel = clothCmPerPixel(clip);
  const bool periodic = settings.render.texture.wrap == "periodic";
  const int total = last - settings.render.firstFrame + 1;
  ClipFrame in;
  RenderBuffers buffers;  // the matte's
  for (int t = settings.render.firstFrame; t <= last; ++t) {
    const int done = t - settings.render.firstFrame;
    reportProgress(progress, 0.3 + 0.7 * done / total,
                   "frame " + std::to_string(done + 1) + " of " + std::to_string(total));
    in = ClipFrame(clip, colors, uvFolder, t, true, withNormals, withMotion, std::move(in));
    const UvMap& map = in.uv;
    const Image& mask = in.mask;
    if (wants(settings, "stmap")) {
      Image st = Image::make(map.width, map.height, 4);
      for (int y = 0; y < map.height; ++y)
        for (int x = 0; x < map.width; ++x) {
          if (mask.at(x, y) < 0.5f || map.at(x, y, 3) < 0.5f) continue;
          double s, tt;
          texture->textureCoordinates(cmPerPixel * map.at(x, y, 0), cmPerPixel * map.at(x, y, 1), s,
                                      tt);
          if (periodic) s -= std::floor(s), tt -= std::floor(tt);
          st.at(x, y, 0) = static_cast<float>(s);
          st.at(x, y, 1) = static_cast<float>(1 - tt);  // Nuke: origin at the bottom-left
          st.at(x, y, 3) = 1;
        }
      writers["stmap"]->write(st);
    }
    if (wants(settings, "uv")) writers["uv"]->write(map);
    if (wants(settings, "albedo")) {
      const Image weight = compositeWeight(insideDistance(mask, map), nullptr, 0);
      Image albedo = Image::make(map.width, map.height, 4);
      const float maxStep = seamStep(map);
      parallelRows(map.height, [&](int first, int last) {
        const FabricTexture::Sampler sampler(*texture);
        for (int y = first; y < last; ++y)
          for (int x = 0; x < map.width; ++x)
            if (weight.at(x, y) > 0)
              placedTexture(map, x, y, maxStep, sampler, cmPerPixel, &albedo.at(x, y, 0));
      });
      writers["albedo"]->write(albedo);
    }
    const Image frameShading = shading ? shading->shading(in.shadingFrame()) : Image();
    if (wants(settings, "shading")) writers["shading"]->write(frameShading);
    if (cloth) {
      // Over the plate, the matte gives the render; the grain pass is what the render then adds.
      renderCloth(clip, in, *shading, *texture, matteSettings, buffers);
      const Image& matte = buffers.cloth;
      if (wants(settings, "matte")) writers["matte"]->write(matte);
      if (wants(settings, "grain")) writers["grain"]->write(grainLayer(in, matte, grain));
    }
    if (wants(settings, "motion")) {
      // Nuke's motion layer: forward vectors in R, G and backward in B, A, with y up.
      const Image v = garmentMotion(in.motion, insideDistance(mask, map));
      Image motion = Image::make(map.width, map.height, 4);
      for (size_t p = 0; p < size_t(map.width) * map.height; ++p) {
        const float vx = v.pixels[2 * p], vy = v.pixels[2 * p + 1];
        motion.pixels[4 * p] = vx, motion.pixels[4 * p + 1] = -vy;
        motion.pixels[4 * p + 2] = -vx, motion.pixels[4 * p + 3] = vy;
      }
      writers["motion"]->write(motion);
    }
    if (wants(settings, "grid"))
      writers["grid"]->write(
          overlayFrame(clip, colors, t, OverlayLayer::UvGrid, kGridOpacity, OverlayMaps{&map}));
  }
  for (auto& [pass, w] : writers) w->close();
  reportProgress(progress, 1.0, "wrote " + out.string());
}

}  // namespace weft
