#include "uvfit/FitSettings.h"

#include <algorithm>
#include <nlohmann/json.hpp>
#include <thread>

#include "common/Error.h"
#include "common/JsonFields.h"

namespace weft {

namespace {
// One list of the fields, so that JSON, comparison and the presets cannot drift apart.
struct Fields {
  template <typename S, typename F>
  void operator()(S& s, F&& f) const {
    f("preset", s.preset);
    f("working_size", s.workingSize);
    f("crop_margin", s.cropMargin);
    f("min_normal_z", s.minNormalZ);
    f("flow_input", s.flowInput);
    f("proxy_along_flow", s.proxyAlongFlow);
    f("solver", s.solver);
    f("field_levels", s.fieldLevels);
    f("field_frames", s.fieldFrames);
    f("converge_below", s.convergeBelow);
    f("plateau_below", s.plateauBelow);
    f("tmp_robust_px", s.tmpRobustPx);
    f("fold_hidden_px", s.foldHiddenPx);
    f("window_frames", s.windowFrames);
    f("fourier_features", s.fourierFeatures);
    f("fourier_sigma", s.fourierSigma);
    f("layers", s.layers);
    f("width", s.width);
    f("activation", s.activation);
    f("proxy_residual", s.proxyResidual);
    f("feature_channels", s.featureChannels);
    f("encoder", s.encoder);
    f("backbone", s.backbone);
    f("frame_code", s.frameCode);
    f("weight_geo", s.weightGeo);
    f("geo_terms", s.geoTerms);
    f("geo_relative", s.geoRelative);
    f("weight_prox", s.weightProx);
    f("weight_z", s.weightZ);
    f("weight_tmp", s.weightTmp);
    f("prox_warmup", s.proxWarmup);
    f("jacobian", s.jacobian);
    f("iterations", s.iterations);
    f("batch", s.batch);
    f("learning_rate", s.learningRate);
    f("schedule", s.schedule);
    f("checkpoint_every", s.checkpointEvery);
    f("seed", s.seed);
    f("device", s.device);
    f("threads", s.threads);
  }
};
}  // namespace

bool FitSettings::operator==(const FitSettings& o) const {
  return nlohmann::json(*this) == nlohmann::json(o);
}

void to_json(nlohmann::json& j, const FitSettings& s) {
  fieldsToJson(j, s, Fields{});
}

void from_json(const nlohmann::json& j, FitSettings& s) {
  fieldsFromJson(j, s, Fields{});
}

PrepareSettings FitSettings::preparation() const {
  return {workingSize,    cropMargin,
          minNormalZ,     flowInput,
          proxyAlongFlow, weightTmp,
          weightProx,     solver == SolverKind::LocalGlobal && foldHiddenPx > 0};
}

int FitSettings::threadCount() const {
  return threads > 0 ? threads
                     : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

void FitSettings::validate() const {
  auto positive = [](const char* key, double value) {
    if (!(value > 0)) throw Error(std::string("fit setting ") + key + " must be positive");
  };
  positive("working_size", workingSize);
  positive("field_levels", fieldLevels);
  positive("field_frames", fieldFrames);
  positive("fourier_features", fourierFeatures);
  positive("layers", layers);
  positive("width", width);
  positive("batch", batch);
  positive("learning_rate", learningRate);
  positive("checkpoint_every", checkpointEvery);
  positive("min_normal_z", minNormalZ);
  positive("tmp_robust_px", tmpRobustPx);
  if (!(convergeBelow >= 0 && convergeBelow < 1))
    throw Error("fit setting converge_below must be from 0 to below 1");
  if (!(plateauBelow >= 0 && plateauBelow < 1))
    throw Error("fit setting plateau_below must be from 0 to below 1");
  if (windowFrames < 0 || windowFrames == 1)
    throw Error(
        "fit setting window_frames must be 0 (automatic) or at least 2: each window after the "
        "first begins with the last frame of the one before");
  if (iterations < 0 || featureChannels < 0 || frameCode < 0 || proxWarmup < 0 || threads < 0)
    throw Error(
        "fit settings iterations, feature_channels, frame_code, prox_warmup and threads must not "
        "be negative");
  // Past a few working grids across, a fold line's edge would stand for more cloth than the
  // garment has, and the solve's sums lose their precision long before the numbers overflow.
  if (!(foldHiddenPx >= 0 && foldHiddenPx <= 4.0 * workingSize))
    throw Error("fit setting fold_hidden_px must be from 0 to 4 x working_size (" +
                std::to_string(4 * workingSize) +
                "): working pixels of cloth per radian of the normal's turn");
  for (double w : {weightGeo, weightProx, weightZ, weightTmp})
    if (w < 0) throw Error("fit settings: loss weights must not be negative");
  // The field solver indexes a window's maps (u and v of field_frames frames) with 32 bits.
  if (solver == SolverKind::Field && 2.0 * fieldFrames * workingSize * workingSize >= 2147483648.0)
    throw Error(
        "fit settings field_frames and working_size are too large together for the field "
        "solver (2 x field_frames x working_size^2 must stay below 2^31)");
}

int FitSettings::stepsFor(int frames) const {
  if (iterations > 0) return iterations;
  switch (solver) {
    case SolverKind::Field:
      return std::max(300, 25 * frames);
    case SolverKind::Network:
      return 1500;
    case SolverKind::LocalGlobal:
      return 200;
  }
  return 1500;
}

FitSettings FitSettings::named(const std::string& preset) {
  FitSettings s;
  if (preset == "default") return s;
  s.preset = preset;
  if (preset == "paper" || preset == "paper-warm") {
    // The paper: 12-layer ReLU MLP (width not given: 256), Fourier features R^2 -> R^128,
    // L = L_geo + 0.2 L_prox + 0.01 L_z + 0.3 L_tmp, Adam, batch 2048, lr 1e-4.
    s.solver = SolverKind::Network;
    s.flowInput = FlowInput::Frame;  // DIS on the frames, as optical flow is usually run
    s.proxyAlongFlow = false;
    s.layers = 12;
    s.width = 256;
    s.activation = Activation::Relu;
    s.learningRate = 1e-4;
    s.schedule = Schedule::Constant;
    s.weightZ = 0.01;
    s.geoRelative = false;
    s.proxyResidual = false;
    s.frameCode = 0;
    s.jacobian = JacobianMethod::Autograd;  // the paper does not say (docs/method.md)
    s.weightTmp = 0.3;
    s.proxWarmup = 0;
    s.iterations = 3000;
    if (preset == "paper-warm") {
      // The one reading of what the paper leaves unstated that ends below the proxy's error
      // (docs/method.md): first a few hundred steps on L_prox alone, then until the loss settles.
      s.proxWarmup = 300;
      s.iterations = 20000;
      s.plateauBelow = 0.01;
    }
    return s;
  }
  if (preset == "network") {
    // Weft's network (its default before the field solver): the comparison the benchmark keeps.
    s.solver = SolverKind::Network;
    s.learningRate = 1e-3;
    s.weightTmp = 100;
    s.proxyAlongFlow = false;
    return s;
  }
  if (preset == "local-global") {
    s.solver = SolverKind::LocalGlobal;
    s.weightProx = 1e-3;  // a gauge more than a pull: see docs/method.md
    s.tmpRobustPx = 2.0;  // each solver's own, as measured (docs/method.md)
    s.threads = 0;        // its frames in parallel, on every core
    return s;
  }
  if (preset == "preview") {
    s.iterations = 300;
    return s;
  }
  throw Error("fit preset '" + preset +
              "' is unknown (use default, preview, local-global, network, paper or paper-warm)");
}

}  // namespace weft
