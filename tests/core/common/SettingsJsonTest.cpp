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

// nlohmann casts a number to the field's type as it is: an integer too large wraps and a float
// out of range is undefined behaviour. Each must be refused, naming the key and the bounds.
TEST(SettingsJson, ANumberTheFieldCannotHoldIsRefused) {
  const auto refused = [](const char* text, const std::string& expected) {
    try {
      (void)nlohmann::json::parse(text).get<FitSettings>();
      ADD_FAILURE() << "accepted " << text;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
  };
  const std::string intRange = "must be a whole number from -2147483648 to 2147483647, not ";
  refused(R"({"batch": 211111111111111111111})", "batch: " + intRange + "2.111111111111111e+20");
  refused(R"({"batch": 4294967297})", "batch: " + intRange + "4294967297");
  refused(R"({"batch": -3000000000})", "batch: " + intRange + "-3000000000");
  refused(R"({"batch": 2.5})", "batch: " + intRange + "2.5");
  refused(R"({"seed": -1})", "seed: must be a whole number from 0 to 4294967295, not -1");
  refused(R"({"batch": "many"})", "batch: must be a number, not string \"many\"");
  try {
    (void)nlohmann::json::parse(R"({"opacity": 1e39})").get<OverlaySettings>();
    ADD_FAILURE() << "a float beyond FLT_MAX was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("opacity: is out of range: 1e+39"), std::string::npos)
        << e.what();
  }

  // What the field can hold still reads, a whole number written as a float included.
  const auto s =
      nlohmann::json::parse(R"({"batch": 4096.0, "seed": 4294967295})").get<FitSettings>();
  EXPECT_EQ(s.batch, 4096);
  EXPECT_EQ(s.seed, 4294967295u);
}
