#include "synth/SynthSettings.h"

#include <nlohmann/json.hpp>

#include "common/JsonFields.h"

namespace weft {

namespace {
struct Fields {
  template <typename S, typename F>
  void operator()(S& s, F&& f) const {
    f("preset", s.preset);
    f("frames", s.frames);
    f("size", s.size);
    f("seed", s.seed);
    f("fps", s.fps);
    f("texture", s.texture);
    f("substeps", s.substeps);
    f("iterations", s.iterations);
    f("occluder", s.occluder);
    f("occluder_share", s.occluderShare);
    f("background", s.background);
    f("light", s.light);
    f("grain", s.grain);
    f("shutter_angle", s.shutterAngle);
  }
};
}  // namespace

void to_json(nlohmann::json& j, const SynthSettings& s) {
  fieldsToJson(j, s, Fields{});
}

void from_json(const nlohmann::json& j, SynthSettings& s) {
  fieldsFromJson(j, s, Fields{});
}

void to_json(nlohmann::json& j, const SynthReport& r) {
  j = {{"mean_strain", r.meanStrain},
       {"tilted_fraction", r.tiltedFraction},
       {"mean_flow_px", r.meanFlow},
       {"occluded_fraction", r.occludedFraction},
       {"garment_fraction", r.garmentFraction},
       {"cm_per_pixel", r.cmPerPixel},
       {"occluder_frames", r.occluderFrames},
       {"occluder_cover", r.occluderCover}};
}

void from_json(const nlohmann::json& j, SynthReport& r) {
  r.meanStrain = j.at("mean_strain").get<double>();
  r.tiltedFraction = j.at("tilted_fraction").get<double>();
  r.meanFlow = j.at("mean_flow_px").get<double>();
  r.occludedFraction = j.at("occluded_fraction").get<double>();
  r.garmentFraction = j.at("garment_fraction").get<double>();
  r.cmPerPixel = j.at("cm_per_pixel").get<double>();
  r.occluderFrames = j.contains("occluder_frames") ? numberAs<int>(j.at("occluder_frames")) : 0;
  r.occluderCover = j.value("occluder_cover", 0.0);
}

}  // namespace weft
