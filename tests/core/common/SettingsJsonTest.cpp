// Every settings struct reads back what it writes, and its reader is strict: an unknown key or a
// value of the wrong type is refused with the key named.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "TempDir.h"
#include "clip/LayerOverlay.h"
#include "common/Error.h"
#include "common/JsonFields.h"
#include "ingest/Import.h"
#include "ingest/MaskJob.h"
#include "retexture/ExportJob.h"
#include "synth/SynthSettings.h"
#include "uvfit/FitSettings.h"

using namespace weft;

namespace {

template <typename S>
void expectStrictRoundTrip(const S& changed, const char* someKey) {
  const nlohmann::json j = changed;
  EXPECT_TRUE(j.get<S>() == changed) << j.dump();
  EXPECT_FALSE(S{} == changed) << "the example should differ from the defaults";
  nlohmann::json extra = j;
  extra["bogus_key"] = 1;
  try {
    (void)extra.get<S>();
    ADD_FAILURE() << "an unknown key was accepted: " << extra.dump();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("unknown key 'bogus_key'"), std::string::npos) << e.what();
  }
  nlohmann::json wrong = j;
  wrong[someKey] = nlohmann::json::array({1, 2, 3, 4, 5});
  try {
    (void)wrong.get<S>();
    ADD_FAILURE() << "a wrong type was accepted for " << someKey;
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).rfind(std::string(someKey) + ": ", 0), 0u) << e.what();
  }
}

}  // namespace

TEST(SettingsJson, EverySettingsStructRoundTripsAndIsReadStrictly) {
  FitSettings fit = FitSettings::named("paper");
  fit.geoTerms = GeoTerms::Distance;
  expectStrictRoundTrip(fit, "learning_rate");

  RenderSettings render;
  render.shading = ShadingMethod::TextureMedian;
  render.texture.cmPerRepeat = 3;
  render.codec = "prores";
  render.shadingColor = ShadingColor::Garment;
  render.garmentColor = {0.5, 0.25, 0.125};
  render.grain = false;
  render.shutterAngle = 172.8;
  expectStrictRoundTrip(render, "feather_pixels");

  ExportSettings exported;
  exported.render = render;
  exported.passes = {"uv", "matte"};
  exported.gridVideo = true;
  expectStrictRoundTrip(exported, "grid_video");

  ImportSettings import;
  import.layer = ImportLayer::Normals;
  import.crop = {1, 2, 30, 40};
  import.cleanup.grow = 3;
  import.normals.flipY = true;
  expectStrictRoundTrip(import, "step");

  MaskSettings mask;
  mask.parts = {"torso"};
  mask.propagateFrom = {0, 24};
  mask.cleanup.feather = 1.5;
  expectStrictRoundTrip(mask, "intersect");

  OverlaySettings overlay;
  overlay.layer = OverlayLayer::UvGrid;
  overlay.opacity = 0.9f;
  expectStrictRoundTrip(overlay, "opacity");

  SynthSettings synth;
  synth.preset = "sheet";
  synth.frames = 3;
  synth.light = "mixed";
  synth.grain = 0.015;
  synth.shutterAngle = 270;
  expectStrictRoundTrip(synth, "frames");
}

TEST(SettingsJson, ASettingsFileNamesTheFileAndTheKey) {
  test::TempDir dir;
  writeTextAtomically(dir / "fit.json", R"({"solver": "fields"})");
  FitSettings s;
  try {
    readSettingsFile(dir / "fit.json", "fit settings", s);
    ADD_FAILURE() << "a bad solver was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("fit.json: fit settings: solver: solver 'fields' is "
                                         "unknown (use field, network or local-global)"),
              std::string::npos)
        << e.what();
  }
  writeTextAtomically(dir / "fit.json", R"({"solver": "network", "iterations": 12})");
  readSettingsFile(dir / "fit.json", "fit settings", s);
  EXPECT_EQ(s.solver, SolverKind::Network);
  EXPECT_EQ(s.iterations, 12);
}
