// weft-cli: the headless face of Weft, for batch work and render farms. Links weft_core only.
#include <cstdio>
#include <iostream>
#include <string>

#include "Arguments.h"
#include "ProgressLine.h"
#include "clip/Clip.h"
#include "clip/ClipReport.h"
#include "clip/PreviewJob.h"
#include "color/ColorConfig.h"
#include "common/Device.h"
#include "common/Error.h"

using namespace weft;

namespace {

const char* kHelp = R"(weft-cli - geometry-aware garment re-texturing, headless

usage: weft-cli COMMAND [ARGS] [OPTIONS]

commands:
  info CLIP                 frames, size, fps, which inputs are present, what is missing or
                            inconsistent (exit status 1 when there are problems)
  preview CLIP --out OUT    the frames with a layer blended over them, to a video (.mp4, .mov,
                            .mkv, .avi) or an image sequence pattern (out/frame.####.png)
      --layer mask|normals|none   layer to blend (default mask)
      --opacity A                 of the layer, 0-1 (default 0.5)
      --frames A-B                frame indices to write (default all)
      --start N                   number of the first file of a sequence (default 1001)
  colorspaces               the colour spaces, displays and views of the OCIO config
  version                   library versions and the compute devices this build can use

options for every command:
  --ocio FILE               OpenColorIO config to use (default: $OCIO, else Weft's built-in config)
  -h, --help                this text

Long commands print a progress line with an ETA; Ctrl-C stops them cleanly.
)";

int usage(const std::string& message) {
  std::fprintf(stderr, "weft-cli: %s\n(see weft-cli --help)\n", message.c_str());
  return 2;
}

std::string requireClip(const cli::Arguments& args, const char* command) {
  if (args.positional().size() < 3) throw Error(std::string(command) + " needs a CLIP folder");
  return args.positional()[2];
}

int runInfo(const cli::Arguments& args) {
  args.requireKnown({"ocio"});
  const Clip clip = Clip::open(requireClip(args, "info"));
  const auto colors = ColorConfig::load(args.value("ocio", ""));
  const ClipReport report = inspectClip(clip, *colors);
  std::cout << clip.folder().string() << "\n" << report.text();
  return report.ok() ? 0 : 1;
}

int runPreview(const cli::Arguments& args) {
  args.requireKnown({"ocio", "out", "layer", "opacity", "frames", "start"});
  const Clip clip = Clip::open(requireClip(args, "preview"));
  const auto colors = ColorConfig::load(args.value("ocio", ""));
  PreviewSettings settings;
  settings.output = args.value("out", "");
  if (settings.output.empty()) throw Error("preview needs --out (a video or a #### pattern)");
  settings.layer = args.value("layer", settings.layer);
  settings.opacity = static_cast<float>(args.number("opacity", settings.opacity));
  settings.sequenceStart = static_cast<int>(args.number("start", settings.sequenceStart));
  if (const auto range = args.value("frames")) {
    const size_t dash = range->find('-');
    try {
      settings.firstFrame = std::stoi(range->substr(0, dash));
      settings.lastFrame = dash == std::string::npos ? settings.firstFrame
                                                     : std::stoi(range->substr(dash + 1));
    } catch (const std::exception&) {
      throw Error("--frames needs A-B, not '" + *range + "'");
    }
  }
  cli::ProgressLine line;
  runPreview(clip, *colors, settings, line.sink());
  return 0;
}

int runColorSpaces(const cli::Arguments& args) {
  args.requireKnown({"ocio"});
  const auto colors = ColorConfig::load(args.value("ocio", ""));
  std::cout << "OCIO config: " << colors->source() << "\ncolour spaces:\n";
  for (const auto& name : colors->colorSpaces()) std::cout << "  " << name << "\n";
  std::cout << "scene-linear working space: " << colors->linearSpace() << "\ndisplays:\n";
  for (const auto& display : colors->displays()) {
    std::cout << "  " << display << ":";
    for (const auto& view : colors->views(display)) std::cout << " [" << view << "]";
    std::cout << "\n";
  }
  return 0;
}

int runVersion() {
  std::cout << "weft-cli " << WEFT_VERSION << "\n";
  for (const auto& line : libraryVersions()) std::cout << "  " << line << "\n";
  std::cout << "devices:";
  for (const auto& device : availableDevices()) std::cout << " " << device;
  std::cout << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const cli::Arguments args(argc, argv, {"help", "version"});
    const auto& words = args.positional();
    const std::string command = words.size() > 1 ? words[1] : "";
    if (args.flag("help") || command == "-h" || command == "help") {
      std::cout << kHelp;
      return 0;
    }
    if (args.flag("version") || command == "version") return runVersion();
    if (command.empty()) return usage("no command given");
    if (command == "info") return runInfo(args);
    if (command == "preview") return runPreview(args);
    if (command == "colorspaces") return runColorSpaces(args);
    return usage("unknown command '" + command + "'");
  } catch (const Cancelled&) {
    std::fprintf(stderr, "\nweft-cli: stopped at your request; finished files were kept\n");
    return 130;
  } catch (const Error& e) {
    std::fprintf(stderr, "weft-cli: %s\n", e.what());
    return 1;
  }
}
