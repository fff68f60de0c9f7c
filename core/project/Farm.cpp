#include "project/Farm.h"

#include <sys/stat.h>

#include <nlohmann/json.hpp>
#include <sstream>

#include "clip/Clip.h"
#include "common/AtomicFile.h"
#include "common/Error.h"
#include "common/Process.h"
#include "io/SequencePattern.h"
#include "project/Project.h"

namespace fs = std::filesystem;

namespace weft {

namespace {
// A word for bash, whatever it holds.
std::string quoted(const std::string& word) {
  std::string q = "'";
  for (char c : word) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

void writeScript(const fs::path& file, const std::string& text) {
  writeTextAtomically(file, text);
  ::chmod(file.c_str(), 0755);
}

// Runs an engine's command; throws naming it and quoting what it said when it fails.
std::string run(const std::vector<std::string>& command) {
  const ProgramRun r = runProgram(command, true);
  if (!r.started)
    throw Error("farm: " + command[0] +
                " is not installed here (Slurm's client commands; Debian: slurm-client)");
  if (r.status != 0) {
    std::string said = r.output;
    while (!said.empty() && (said.back() == '\n' || said.back() == ' ')) said.pop_back();
    throw Error("farm: " + command[0] + " failed (" + (said.empty() ? "no message" : said) + ")");
  }
  return r.output;
}

// sbatch --parsable prints "ID" or "ID;CLUSTER".
std::string jobId(const std::string& printed) {
  std::string id = printed.substr(0, printed.find_first_of(";\n"));
  if (id.empty() || id.find_first_not_of("0123456789") != std::string::npos)
    throw Error("farm: sbatch printed no job id (" + printed + ")");
  return id;
}
}  // namespace

fs::path farmFolder(const fs::path& projectFile) {
  fs::path folder = projectFile;
  return folder.replace_extension(".farm");
}

std::vector<FarmJob> submitToFarm(const fs::path& projectFile, const FarmSettings& s,
                                  const fs::path& cli) {
  if (s.engine != "slurm")
    throw Error("farm: unknown engine '" + s.engine +
                "' (slurm; docs/farm.md maps the jobs onto OpenCue and Deadline)");
  if (s.chunk < 1) throw Error("farm: --chunk must be at least 1 frame");
  if (!SequencePattern::parse(s.output))
    throw Error(
        "farm: --out must be an image sequence (a #### pattern such as shot.####.exr): "
        "the tasks write their frames side by side");
  const Project project = readProject(projectFile);
  const Clip clip = openProjectClip(project);
  const int first = project.render.firstFrame,
            last = lastFrameOf(clip, first, project.render.lastFrame);
  const int tasks = (last - first + s.chunk) / s.chunk;

  const fs::path folder = farmFolder(fs::absolute(projectFile));
  fs::create_directories(folder);
  const std::string projectArg = quoted(fs::absolute(projectFile).string());
  const std::string weftArg = quoted(fs::absolute(cli).string());
  const std::string name = projectFile.stem().string();

  std::vector<FarmJob> jobs;
  if (s.fit) {
    const fs::path script = folder / "fit.sh";
    writeScript(script, "#!/bin/bash\n#SBATCH --job-name=weft-fit-" + name +
                            "\n#SBATCH --output=" + (folder / "fit-%j.log").string() + "\nexec " +
                            weftArg + " fit " + projectArg + "\n");
    jobs.push_back({"fit", script, ""});
  }
  // Task k renders frames first + k * chunk on, numbered as a single render numbers them.
  std::ostringstream render;
  render << "#!/bin/bash\n#SBATCH --job-name=weft-render-" << name << "\n#SBATCH --array=0-"
         << tasks - 1 << "\n#SBATCH --output=" << (folder / "render-%A_%a.log").string() << "\n"
         << "from=$((" << first << " + SLURM_ARRAY_TASK_ID * " << s.chunk << "))\n"
         << "to=$((from + " << s.chunk - 1 << "))\n"
         << "if [ $to -gt " << last << " ]; then to=" << last << "; fi\n"
         << "exec " << weftArg << " render " << projectArg << " --out "
         << quoted(fs::absolute(s.output).string()) << " --frames $from-$to --start $(("
         << project.render.sequenceStart - first << " + from))\n";
  writeScript(folder / "render.sh", render.str());
  jobs.push_back({"render", folder / "render.sh", ""});

  for (FarmJob& job : jobs) {
    std::vector<std::string> sbatch{"sbatch", "--parsable"};
    if (!s.partition.empty()) sbatch.push_back("--partition=" + s.partition);
    if (job.name == "render" && s.fit) sbatch.push_back("--dependency=afterok:" + jobs[0].id);
    sbatch.push_back(job.script.string());
    job.id = jobId(run(sbatch));
  }
  nlohmann::json record = nlohmann::json::array();
  for (const FarmJob& job : jobs)
    record.push_back({{"name", job.name}, {"id", job.id}, {"script", job.script.string()}});
  writeTextAtomically(folder / "jobs.json", record.dump(2) + "\n");
  return jobs;
}

std::vector<FarmJobState> farmStatus(const fs::path& projectFile) {
  const fs::path record = farmFolder(projectFile) / "jobs.json";
  if (!fs::exists(record))
    throw Error(projectFile.string() + ": nothing submitted (no " + record.string() + ")");
  // The record's jobs, each an object of strings (what submitToFarm writes).
  std::vector<FarmJobState> states;
  try {
    for (const auto& job : nlohmann::json::parse(readTextFile(record)))
      states.push_back(
          {job.at("name").get<std::string>(), job.at("id").get<std::string>(), "", 0, 0});
  } catch (const nlohmann::json::exception&) {
    throw Error(record.string() + ": not a record of farm jobs");
  }
  for (FarmJobState& state : states) {
    // One line a job (each task of an array): "... JobState=COMPLETED ...". Slurm forgets a
    // finished job after MinJobAge (300 s by default); accounting (sacct) keeps it longer.
    const ProgramRun shown = runProgram({"scontrol", "show", "job", "-o", state.id}, true);
    std::istringstream lines(shown.output);
    std::string unfinished, outcome;  // a task still waiting or running; one that ended otherwise
    for (std::string line; std::getline(lines, line);) {
      const size_t at = line.find("JobState=");
      if (at == std::string::npos) continue;
      FarmJobState task{"", "", line.substr(at + 9, line.find(' ', at) - at - 9)};
      ++state.total;
      if (task.completed())
        ++state.done;
      else if (task.inProgress())
        unfinished = task.state;
      else
        outcome = task.state;  // FAILED, CANCELLED, TIMEOUT, ...
    }
    state.state = !outcome.empty() ? outcome : !unfinished.empty() ? unfinished : "COMPLETED";
    if (state.total == 0) {
      const ProgramRun acct =
          runProgram({"sacct", "-n", "-P", "-X", "-j", state.id, "-o", "State"});
      state.state = acct.status == 0 && !acct.output.empty()
                        ? acct.output.substr(0, acct.output.find('\n'))
                        : "UNKNOWN (the engine no longer lists it)";
    }
  }
  return states;
}

}  // namespace weft
