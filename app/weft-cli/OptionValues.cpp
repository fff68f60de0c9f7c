#include "OptionValues.h"

#include <cstdio>
#include <vector>

#include "common/Error.h"
#include "ingest/Import.h"

namespace weft::cli {

std::string requireClip(const cli::Arguments& args, const char* command) {
  if (args.positional().size() < 3) throw UsageError(std::string(command) + " needs a CLIP folder");
  return args.positional()[2];
}

std::optional<Project> projectArgument(const std::filesystem::path& target) {
  if (target.extension() != ".weft") return std::nullopt;
  std::vector<std::string> warnings;
  Project project = readProject(target, &warnings);
  for (const std::string& w : warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  return project;
}

void frameRange(const cli::Arguments& args, int& first, int& last) {
  const auto range = args.value("frames");
  if (!range) return;
  const size_t dash = range->find('-');
  auto index = [&](const std::string& text) {
    size_t used = 0;
    const int value = std::stoi(text, &used);
    if (used != text.size() || value < 0) throw std::invalid_argument(text);
    return value;
  };
  try {
    first = index(range->substr(0, dash));
    last = dash == std::string::npos ? first : index(range->substr(dash + 1));
  } catch (const std::exception&) {
    throw UsageError("--frames needs A-B (frame indices from 0), not '" + *range + "'");
  }
  if (last < first)
    throw UsageError("--frames " + *range + " is reversed (write the first frame first)");
}

std::array<int, 4> rectangle(const cli::Arguments& args, const std::string& name) {
  const auto text = args.value(name);
  return text ? parseRectangle(*text, "--" + name) : std::array<int, 4>{0, 0, 0, 0};
}

MaskCleanup maskCleanup(const cli::Arguments& args) {
  MaskCleanup c;
  c.fillHoles = args.flag("fill-holes");
  c.largestOnly = args.flag("largest");
  c.grow = args.integer("grow", 0, 0, 4096);
  c.shrink = args.integer("shrink", 0, 0, 4096);
  c.feather = args.number("feather", 0);
  return c;
}

void renderOptions(const cli::Arguments& args, const ColorConfig& colors, RenderSettings& s,
                   const std::string& settingsOrigin) {
  TexturePlacement& p = s.texture;
  if (const auto texture = args.value("texture")) p.file = *texture;
  p.colorSpace = args.value("texture-space", p.colorSpace);
  p.cmPerRepeat = args.number("scale", p.cmPerRepeat);
  p.rotationDegrees = args.number("rotate", p.rotationDegrees);
  if (const auto offset = args.value("offset")) {
    if (std::sscanf(offset->c_str(), "%lf,%lf", &p.offsetU, &p.offsetV) != 2)
      throw UsageError("--offset needs U,V (in repeats), not '" + *offset + "'");
  }
  p.wrap = args.value("wrap", p.wrap);
  if (const auto shading = args.value("shading")) s.shading = parseEnum<ShadingMethod>(*shading);
  if (const auto color = args.value("shading-color"))
    s.shadingColor = parseEnum<ShadingColor>(*color);
  if (const auto garment = args.value("garment-color")) {
    auto& g = s.garmentColor;
    if (std::sscanf(garment->c_str(), "%lf,%lf,%lf", &g[0], &g[1], &g[2]) != 3)
      throw UsageError("--garment-color needs R,G,B (linear), not '" + *garment + "'");
    if (!args.value("shading-color")) s.shadingColor = ShadingColor::Garment;
  }
  if (args.flag("no-grain")) s.grain = false;
  s.shutterAngle = args.number("shutter", s.shutterAngle);
  s.sequenceStart = args.integer("start", s.sequenceStart, 0, 99999999);
  frameRange(args, s.firstFrame, s.lastFrame);
  colors.requireColorSpace(p.colorSpace,
                           args.value("texture-space") ? "--texture-space" : settingsOrigin);
}

}  // namespace weft::cli
