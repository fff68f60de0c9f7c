// The ingest jobs' settings as JSON, each struct's fields listed once (common/JsonFields.h).
#include <nlohmann/json.hpp>

#include "common/JsonFields.h"
#include "ingest/Import.h"
#include "ingest/MaskJob.h"

namespace weft {

namespace {
struct CleanupFields {
  template <typename S, typename F>
  void operator()(S& s, F&& f) const {
    f("fill_holes", s.fillHoles);
    f("largest_only", s.largestOnly);
    f("grow", s.grow);
    f("shrink", s.shrink);
    f("feather", s.feather);
  }
};
struct EncodingFields {
  template <typename S, typename F>
  void operator()(S& s, F&& f) const {
    f("range", s.range);
    f("flip_x", s.flipX);
    f("flip_y", s.flipY);
    f("flip_z", s.flipZ);
  }
};
struct ImportFields {
  template <typename S, typename F>
  void operator()(S& s, F&& f) const {
    f("layer", s.layer);
    f("start", s.start);
    f("end", s.end);
    f("step", s.step);
    f("max_size", s.maxSize);
    f("crop", s.crop);
    f("fps", s.fps);
    f("color_space", s.colorSpace);
    f("label_set", s.labelSet);
    f("labels", s.labels);
    f("screen", s.screen);
    f("threshold", s.threshold);
    f("cleanup", s.cleanup);
    f("normals", s.normals);
  }
};
struct MaskFields {
  template <typename S, typename F>
  void operator()(S& s, F&& f) const {
    f("parts", s.parts);
    f("exclude_parts", s.excludeParts);
    f("screen", s.screen);
    f("grabcut", s.grabCut);
    f("intersect", s.intersect);
    f("propagate_from", s.propagateFrom);
    f("propagation", s.propagation);
    f("cleanup", s.cleanup);
    f("first_frame", s.firstFrame);
    f("last_frame", s.lastFrame);
  }
};
}  // namespace

void to_json(nlohmann::json& j, const MaskCleanup& s) {
  fieldsToJson(j, s, CleanupFields{});
}
void from_json(const nlohmann::json& j, MaskCleanup& s) {
  fieldsFromJson(j, s, CleanupFields{});
}
void to_json(nlohmann::json& j, const NormalEncoding& s) {
  fieldsToJson(j, s, EncodingFields{});
}
void from_json(const nlohmann::json& j, NormalEncoding& s) {
  fieldsFromJson(j, s, EncodingFields{});
}
void to_json(nlohmann::json& j, const ImportSettings& s) {
  fieldsToJson(j, s, ImportFields{});
}
void from_json(const nlohmann::json& j, ImportSettings& s) {
  fieldsFromJson(j, s, ImportFields{});
}
void to_json(nlohmann::json& j, const MaskSettings& s) {
  fieldsToJson(j, s, MaskFields{});
}
void from_json(const nlohmann::json& j, MaskSettings& s) {
  fieldsFromJson(j, s, MaskFields{});
}

bool ImportSettings::operator==(const ImportSettings& o) const {
  return nlohmann::json(*this) == nlohmann::json(o);
}
bool MaskSettings::operator==(const MaskSettings& o) const {
  return nlohmann::json(*this) == nlohmann::json(o);
}

}  // namespace weft
