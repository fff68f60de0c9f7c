#include "uvfit/FitJob.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "clip/Clip.h"
#include "clip/ClipReport.h"
#include "clip/UvMap.h"
#include "common/AtomicFile.h"
#include "common/ComputeDevice.h"
#include "common/Error.h"
#include "common/Parallel.h"
#include "io/ImageIO.h"
#include "prepare/SurfaceMetric.h"
#include "uvfit/Trainer.h"

namespace fs = std::filesystem;

namespace weft {

namespace {

// Frames whose full-resolution maps are made and written side by side: one per core (a 1080p
// map is 33 MB, and its quality map reads the frame's normals and mask beside it).
int mapWindow() {
  return static_cast<int>(std::max(2u, std::thread::hardware_concurrency()));
}

// Where the preparation's and the training's shares of the progress bar end, by each phase's
// expected time, so that the bar (and the ETA read off it) moves at one pace through the fit.
// Measured on 2 cores (docs/benchmarks.md): the preparation about 0.08 s a frame (its flow and
// proxies on the working grid) and 0.03 us a full-resolution pixel, the maps 0.01 s a frame and
// 0.12 us a pixel; a step of the field solver about 26 ms, of the network 0.12 s, an iteration
// of the local/global solver 2.2 ms a frame. The local/global solver converges long before its
// 200 iterations at most: the 82-frame benchmark dress in 63, the 8-frame garments in 33-77.
std::pair<double, double> phaseEnds(const Clip& clip, const FitSettings& settings) {
  const double frames = clip.frameCount(), pixels = double(clip.width()) * clip.height();
  const double prepare = frames * (0.08 + 3e-8 * pixels), maps = frames * (0.01 + 1.2e-7 * pixels);
  const bool converging = settings.solver == SolverKind::LocalGlobal;
  const double step = settings.solver == SolverKind::Field     ? 0.026
                      : settings.solver == SolverKind::Network ? 0.12
                                                               : 0.0022 * frames;
  const int steps = settings.stepsFor(clip.frameCount());
  const double train = step * (converging ? std::min(steps, 60) : steps);
  const double total = prepare + train + maps;
  return {prepare / total, (prepare + train) / total};
}

// Per-pixel residuals that show where not to trust the result: sqrt of the L_geo terms against
// the clip's normals (|n_z| clamped as in training), |g_t(x) - g_t+1(x + flow)| in pixels, the
// fold lines (the normal's turn in radians, on both pixels of each edge where it is sharp), and 1
// where the garment faces away (its back, mirrored, which the one map does not follow).
Image qualityMap(const Clip& clip, int t, const UvMap& uv, const UvMap* next, const PreparedClip& p,
                 double minNormalZ) {
  Image quality = Image::make(uv.width, uv.height, 4);
  const Image normals = clip.normals(t), mask = clip.mask(t);
  for (int y = 0; y < mask.height; ++y)
    for (int x = 0; x < mask.width; ++x)
      if (mask.at(x, y) >= 0.5f && clip.settings().normals.facesAway(normals.at(x, y, 2)))
        quality.at(x, y, 3) = 1;
  const Image metric = clampedSurfaceMetric(normals, clip.settings().normals, mask, minNormalZ);
  const Image folds = foldLines(normals, clip.settings().normals, mask);
  for (int y = 0; y < folds.height; ++y)
    for (int x = 0; x < folds.width; ++x) {
      const float right = folds.at(x, y, 0), down = folds.at(x, y, 1);
      float& here = quality.at(x, y, 2);
      here = std::max({here, right, down});
      if (right > 0) quality.at(x + 1, y, 2) = std::max(quality.at(x + 1, y, 2), right);
      if (down > 0) quality.at(x, y + 1, 2) = std::max(quality.at(x, y + 1, 2), down);
    }
  const float maxStep = seamStep(uv);
  const CropTransform& crop = p.crop;
  for (int y = 0; y < uv.height; ++y)
    for (int x = 0; x < uv.width; ++x) {
      float J[4];
      // E >= 1 wherever the metric is defined; 0 means no usable normal here.
      if (uv.at(x, y, 3) < 0.5f || metric.at(x, y, 0) == 0 || !uvJacobian(uv, x, y, maxStep, J))
        continue;
      const double E = metric.at(x, y, 0), F = metric.at(x, y, 1), G = metric.at(x, y, 2);
      const double r1 = J[0] * J[0] + J[2] * J[2] - E, r2 = J[1] * J[1] + J[3] * J[3] - G,
                   r3 = J[0] * J[1] + J[2] * J[3] - F;
      quality.at(x, y, 0) = static_cast<float>(std::sqrt(r1 * r1 + r2 * r2 + r3 * r3));
      // The working grid's flow, read at this pixel and brought to full resolution.
      if (next) {
        int wx, wy;
        const PreparedFrame& f = p.frames[t];
        if (!crop.workingPixel(x, y, wx, wy) || f.flowValid.at(wx, wy) < 0.5f) continue;
        float there[2];
        if (sampleUv(*next, static_cast<float>(x + 0.5 + f.flow.at(wx, wy, 0) / crop.scale),
                     static_cast<float>(y + 0.5 + f.flow.at(wx, wy, 1) / crop.scale), 0, there))
          quality.at(x, y, 1) = std::hypot(there[0] - uv.at(x, y, 0), there[1] - uv.at(x, y, 1));
      }
    }
  return quality;
}

}  // namespace

void runFit(const Clip& clip, const FitSettings& settings, const fs::path& result, bool resume,
            const ProgressSink& progress, const FitObserver& observer, const FitPeek& peek) {
  settings.validate();  // before the minutes of preparation
  resolveDevice(settings.device);
  if (const std::string gap = numberingGap(clip); !gap.empty())
    throw Error(clip.folder().string() + ": " + gap +
                ": the flow would tie frames that are not neighbours (renumber the frames, or fit "
                "each unbroken run as a clip of its own)");
  const auto start = std::chrono::steady_clock::now();
  // Where the wall time went, for the report: each phase's seconds.
  auto since = start;
  const auto phase = [&since] {
    const auto now = std::chrono::steady_clock::now();
    const double seconds = std::chrono::duration<double>(now - since).count();
    since = now;
    return seconds;
  };
  const FolderLock lock(result, "a fit");
  for (const char* folder : {"", "uv", "cache", "quality"}) removeStaleTemporaries(result / folder);
  const fs::path checkpoint = result / "checkpoint.pt";
  const auto [preparedEnd, trainedEnd] = phaseEnds(clip, settings);
  PreparedClip prepared = PreparedClip::prepare(clip, settings.preparation(), result / "cache",
                                                progressPart(progress, 0.0, preparedEnd));
  const PrepareReport prep = prepared.report;
  const double prepareSeconds = phase();
  // Building the solver can take seconds (the local/global solver factors every frame's system).
  reportProgress(progress, preparedEnd,
                 "setting up the " + std::string(nameOf(settings.solver)) + " solver");
  Trainer trainer(std::move(prepared), settings);
  if (resume) trainer.loadCheckpoint(checkpoint);
  const double setupSeconds = phase();
  trainer.run(checkpoint, progressPart(progress, preparedEnd, trainedEnd), observer, peek);
  trainer.releaseTraining();
  const double trainSeconds = phase();

  // Each folder whole, the old or the new: a render never reads maps of two fits.
  StagedFolder uv(result / "uv"), quality(result / "quality");
  // The full-resolution maps a window of frames at a time (a 1080p map is 33 MB), so memory does
  // not grow with the clip; a frame's quality map reads the next frame's map too.
  const int n = clip.frameCount();
  std::vector<UvMap> maps;  // frames first, first + 1, ...
  for (int first = 0; first < n;) {
    reportProgress(
        progress, trainedEnd + (1 - trainedEnd) * first / n,
        "writing the UV maps: frame " + std::to_string(first + 1) + " of " + std::to_string(n));
    const int end = std::min(n, first + mapWindow());
    while (first + static_cast<int>(maps.size()) < std::min(n, end + 1))
      maps.push_back(trainer.uvMap(clip, first + static_cast<int>(maps.size())));
    parallelFor(end - first, [&](int i) {
      const int t = first + i;
      const std::string name = frameFileName(clip.frameNumber(t), ".exr");
      // Zero outside the garment: the file holds the box around it.
      writeImageCropped(uv.path() / name, maps[i], PixelType::Float, ColorLabel::data());
      writeImage(quality.path() / name,
                 qualityMap(clip, t, maps[i], t + 1 < n ? &maps[i + 1] : nullptr,
                            trainer.prepared(), settings.minNormalZ),
                 PixelType::Half, ColorLabel::data());
    });
    maps.erase(maps.begin(), maps.begin() + (end - first));
    first = end;
  }
  uv.commit();
  quality.commit();
  const double mapSeconds = phase();
  writeLossTrace(result, trainer.trace());
  // With the maps it describes, not before: a fit that fails or is stopped on the way leaves an
  // earlier result's settings as they were.
  writeTextAtomically(result / "settings.json", nlohmann::json(settings).dump(2) + "\n");
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const nlohmann::json report{{"garment_pixels", prep.garmentPixels},
                              {"clamped_normals", prep.clampedNormals},
                              {"facing_away", prep.facingAway},
                              {"missing_normals", prep.missingNormals},
                              {"held_out_pixels", prep.heldOutPixels},
                              {"flow", prep.flowSource},
                              {"proxy", prep.proxySource},
                              {"proxy_scale", prep.proxyScale},
                              {"proxy_flipped_fraction", prep.proxyFlipped},
                              {"occluded_fraction", prep.occludedFraction},
                              {"proxy_flow_shift_px", prep.proxyFlowShift},
                              {"iterations", trainer.iteration()},
                              {"seconds", seconds},
                              {"phase_seconds",
                               {{"prepare", prepareSeconds},
                                {"solver_setup", setupSeconds},
                                {"train", trainSeconds},
                                {"maps", mapSeconds}}},
                              {"crop",
                               {{"x0", trainer.prepared().crop.x0},
                                {"y0", trainer.prepared().crop.y0},
                                {"scale", trainer.prepared().crop.scale},
                                {"size", trainer.prepared().crop.size}}}};
  writeTextAtomically(result / "report.json", report.dump(2) + "\n");
  reportProgress(progress, 1.0, "wrote " + result.string());
}

namespace {
constexpr const char* kLossHeader = "iteration,total,geo,prox,z,tmp,pixels_per_second";
}  // namespace

void writeLossTrace(const fs::path& result, const std::vector<FitStep>& trace) {
  std::ostringstream csv;
  csv << kLossHeader << "\n";
  for (const auto& r : trace)
    csv << r.iteration << "," << r.total << "," << r.geo << "," << r.prox << "," << r.z << ","
        << r.tmp << "," << r.pixelsPerSecond << "\n";
  writeTextAtomically(result / "losses.csv", csv.str());
}

std::vector<FitStep> readLossTrace(const fs::path& result) {
  const fs::path file = result / "losses.csv";
  std::error_code ec;
  if (!fs::exists(file, ec)) return {};
  std::istringstream in(readTextFile(file));
  std::string line;
  if (!std::getline(in, line) || line != kLossHeader)
    throw Error(file.string() + ": not a losses file (its first line is not '" + kLossHeader +
                "')");
  std::vector<FitStep> trace;
  for (int number = 2; std::getline(in, line); ++number) {
    if (line.empty()) continue;
    // strtod, not a stream: a fit that diverged wrote "nan" or "inf", which streams refuse.
    double value[7];
    const char* at = line.c_str();
    bool ok = true;
    for (int k = 0; k < 7 && ok; ++k) {
      char* end = nullptr;
      value[k] = std::strtod(at, &end);
      ok = end != at && *end == (k < 6 ? ',' : '\0');
      at = end + 1;
    }
    if (!ok || !(value[0] >= 0 && value[0] <= 1e9))
      throw Error(file.string() + ": line " + std::to_string(number) +
                  " is not a step number and 6 numbers, separated by commas");
    FitStep s;
    s.iteration = static_cast<int>(value[0]);
    s.total = value[1], s.geo = value[2], s.prox = value[3], s.z = value[4], s.tmp = value[5];
    s.pixelsPerSecond = value[6];
    trace.push_back(s);
  }
  return trace;
}

}  // namespace weft
