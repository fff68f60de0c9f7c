#include "FarmCommands.h"

#include <filesystem>
#include <iostream>

#include "project/Farm.h"

namespace fs = std::filesystem;

namespace weft::cli {

int runFarmCommand(const Arguments& args) {
  const std::string verb = args.positional().size() > 2 ? args.positional()[2] : "";
  if (verb != "submit" && verb != "status")
    throw UsageError("farm needs submit or status (weft-cli help farm)");
  if (args.positional().size() < 4) throw UsageError("farm " + verb + " needs a PROJECT.weft");
  const fs::path project = args.positional()[3];
  if (verb == "submit") {
    FarmSettings s;
    s.engine = args.value("engine", s.engine);
    s.chunk = args.integer("chunk", s.chunk, 1, 1000000);
    s.output = args.value("out", "");
    if (s.output.empty()) throw UsageError("farm submit needs --out (a #### sequence pattern)");
    s.partition = args.value("partition", "");
    s.fit = !args.flag("no-fit");
    // The nodes run this weft-cli, by its absolute path.
    const auto jobs = submitToFarm(project, s, fs::read_symlink("/proc/self/exe"));
    for (const FarmJob& job : jobs)
      std::cout << job.name << ": job " << job.id << " (" << job.script.string() << ")\n";
    std::cout << "follow it with: weft-cli farm status " << project.string() << "\n";
    return 0;
  }
  int unfinished = 0, failed = 0;
  for (const FarmJobState& job : farmStatus(project)) {
    std::cout << job.name << ": job " << job.id << " " << job.state;
    if (job.total > 1) std::cout << " (" << job.done << " of " << job.total << " tasks done)";
    std::cout << "\n";
    failed += !job.completed() && !job.inProgress();
    unfinished += job.inProgress();
  }
  return failed ? 1 : unfinished ? 3 : 0;
}

}  // namespace weft::cli
