#include "synth/SynthSettings.h"

#include <nlohmann/json.hpp>

namespace weft {

void to_json(nlohmann::json& j, const SynthSettings& s) {
  j = {{"preset", s.preset},     {"frames", s.frames},
       {"size", s.size},         {"seed", s.seed},
       {"fps", s.fps},           {"texture", s.texture},
       {"substeps", s.substeps}, {"iterations", s.iterations}};
}

void from_json(const nlohmann::json& j, SynthSettings& s) {
  const SynthSettings d;
  s.preset = j.value("preset", d.preset);
  s.frames = j.value("frames", d.frames);
  s.size = j.value("size", d.size);
  s.seed = j.value("seed", d.seed);
  s.fps = j.value("fps", d.fps);
  s.texture = j.value("texture", d.texture);
  s.substeps = j.value("substeps", d.substeps);
  s.iterations = j.value("iterations", d.iterations);
}

void to_json(nlohmann::json& j, const SynthReport& r) {
  j = {{"mean_strain", r.meanStrain},
       {"tilted_fraction", r.tiltedFraction},
       {"mean_flow_px", r.meanFlow},
       {"occluded_fraction", r.occludedFraction},
       {"garment_fraction", r.garmentFraction},
       {"cm_per_pixel", r.cmPerPixel}};
}

void from_json(const nlohmann::json& j, SynthReport& r) {
  r.meanStrain = j.at("mean_strain").get<double>();
  r.tiltedFraction = j.at("tilted_fraction").get<double>();
  r.meanFlow = j.at("mean_flow_px").get<double>();
  r.occludedFraction = j.at("occluded_fraction").get<double>();
  r.garmentFraction = j.at("garment_fraction").get<double>();
  r.cmPerPixel = j.at("cm_per_pixel").get<double>();
}

}  // namespace weft
