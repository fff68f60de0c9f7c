// A settings file of each kind Weft reads (the first byte picks the kind): `weft-cli fit
// --settings`, a fit result's settings.json, and the plain value structs a project holds.
#include "FuzzInput.h"
#include "clip/LayerOverlay.h"
#include "common/JsonFields.h"
#include "ingest/Import.h"
#include "ingest/MaskJob.h"
#include "ingest/ModelRecipe.h"
#include "retexture/ExportJob.h"
#include "retexture/RenderJob.h"
#include "synth/SynthSettings.h"
#include "uvfit/FitSettings.h"

namespace {
template <typename S>
void readAs(const std::filesystem::path& file, const char* what) {
  S settings;
  weft::fuzz::loadOrRefuse([&] { weft::readSettingsFile(file, what, settings); });
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace weft;
  if (size == 0) return 0;
  const auto file = fuzz::freshFolder() / "settings.json";
  fuzz::writeBytes(file, data + 1, size - 1);
  switch (data[0] % 8) {
    case 0:
      readAs<FitSettings>(file, "fit settings");
      break;
    case 1:
      readAs<RenderSettings>(file, "render settings");
      break;
    case 2:
      readAs<ExportSettings>(file, "export settings");
      break;
    case 3:
      readAs<MaskSettings>(file, "mask settings");
      break;
    case 4:
      readAs<ImportSettings>(file, "import settings");
      break;
    case 5:
      readAs<SynthSettings>(file, "synthetic clip settings");
      break;
    case 6:
      readAs<OverlaySettings>(file, "preview settings");
      break;
    default:
      fuzz::loadOrRefuse([&] { readRecipeFile(file); });
      break;
  }
  return 0;
}
