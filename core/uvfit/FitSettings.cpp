#include "uvfit/FitSettings.h"

#include <nlohmann/json.hpp>

#include "common/Error.h"

namespace weft {

namespace {
// One list of the fields, so that JSON, comparison and the presets cannot drift apart.
template <typename S, typename F>
void fields(S& s, F&& f) {
  f("preset", s.preset);
  f("working_size", s.workingSize);
  f("crop_margin", s.cropMargin);
  f("min_normal_z", s.minNormalZ);
  f("fourier_features", s.fourierFeatures);
  f("fourier_sigma", s.fourierSigma);
  f("layers", s.layers);
  f("width", s.width);
  f("activation", s.activation);
  f("feature_channels", s.featureChannels);
  f("weight_geo", s.weightGeo);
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
}  // namespace

bool FitSettings::operator==(const FitSettings& o) const {
  return nlohmann::json(*this) == nlohmann::json(o);
}

void to_json(nlohmann::json& j, const FitSettings& s) {
  j = nlohmann::json::object();
  fields(s, [&](const char* key, const auto& value) { j[key] = value; });
}

void from_json(const nlohmann::json& j, FitSettings& s) {
  fields(s, [&](const char* key, auto& value) {
    if (j.contains(key)) j.at(key).get_to(value);
  });
}

FitSettings FitSettings::named(const std::string& preset) {
  FitSettings s;
  if (preset == "default") return s;
  s.preset = preset;
  if (preset == "paper") {
    // The paper: 12-layer ReLU MLP (width not given: 256), Fourier features R^2 -> R^128,
    // L = L_geo + 0.2 L_prox + 0.01 L_z + 0.3 L_tmp, Adam, batch 2048, lr 1e-4.
    s.layers = 12;
    s.width = 256;
    s.activation = "relu";
    s.learningRate = 1e-4;
    s.schedule = "constant";
    s.weightZ = 0.01;
    s.weightTmp = 0.3;
    s.proxWarmup = 0;
    s.iterations = 3000;
    return s;
  }
  if (preset == "preview") {
    s.layers = 4;
    s.width = 64;
    s.batch = 1024;
    s.iterations = 300;
    s.proxWarmup = 60;
    return s;
  }
  throw Error("fit preset '" + preset + "' is unknown (use default, paper or preview)");
}

}  // namespace weft
