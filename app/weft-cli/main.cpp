// weft-cli: the headless program. The commands live in Commands.cpp, one table entry each.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <new>
#include <optional>

#include "Commands.h"
#include "common/Error.h"
#include "common/LargeBuffers.h"
#include "common/Progress.h"
#include "common/SingleThreadedMath.h"

using namespace weft;

namespace {

const char* kIntro = R"(weft-cli - geometry-aware garment re-texturing, headless

usage: weft-cli COMMAND [ARGS] [OPTIONS]
)";

const char* kOutro = R"(
options for every command:
  -h, --help                  this text (weft-cli help markdown: the same as Markdown)

Long commands print a progress line with an ETA; Ctrl-C stops them cleanly. Exit status: 0 done,
1 an error (the message names the file and the problem), 2 a usage mistake, 130 stopped.
)";

int usage(const std::string& message) {
  std::fprintf(stderr, "weft-cli: %s\n(see weft-cli --help)\n", message.c_str());
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  restartWithSingleThreadedMath(argv);
  reuseLargeBuffers();
  std::optional<cli::Arguments> parsed;
  try {
    parsed.emplace(argc, argv, cli::flagsOf(commands()));
  } catch (const Error& e) {
    return usage(e.what());
  }
  const cli::Arguments& args = *parsed;
  const auto& words = args.positional();
  const std::string name = words.size() > 1 ? words[1] : "";
  if (args.flag("help") || name == "-h" || name == "help") {
    if (words.size() > 2 && words[2] == "markdown")
      std::cout << cli::markdownReference("weft-cli", commands());
    else
      std::cout << cli::helpText("weft-cli", commands(), kIntro, kOutro);
    return 0;
  }
  if (args.flag("version")) return findCommand(commands(), "version")->run(args);
  if (name.empty()) return usage("no command given");
  const cli::Command* command = findCommand(commands(), name);
  if (!command) return usage("unknown command '" + name + "'");
  try {
    requireKnownOptions(*command, args);
  } catch (const Error& e) {
    return usage(e.what());
  }
  try {
    return command->run(args);
  } catch (const cli::UsageError& e) {
    return usage(e.what());
  } catch (const Cancelled&) {
    std::fprintf(stderr, "\nweft-cli: stopped at your request; finished files were kept\n");
    return 130;
  } catch (const Error& e) {
    std::fprintf(stderr, "weft-cli: %s\n", e.what());
    return 1;
  } catch (const std::filesystem::filesystem_error& e) {
    // A folder that cannot be made, a read-only or full disk: the path and the system's reason.
    std::fprintf(stderr, "weft-cli: %s: %s\n", e.path1().string().c_str(),
                 e.code().message().c_str());
    return 1;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "weft-cli: out of memory (try a smaller --max-size or fewer frames)\n");
    return 1;
  } catch (const std::exception& e) {
    // A library's own exception (LibTorch's carries a stack trace): its first line is the reason.
    const std::string what = e.what();
    std::fprintf(stderr, "weft-cli: %s\n", what.substr(0, what.find('\n')).c_str());
    return 1;
  }
}
