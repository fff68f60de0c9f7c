#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace weft {

//! What `weft-cli farm submit` sends to a render farm's engine: a project's fit as one job, and its
//! render as an array job of frame chunks that starts once the fit has succeeded. Each job runs
//! this weft-cli on the project file, so every node needs the project, its clip and Weft at the
//! same paths (a shared disk), as farms are set up.
struct FarmSettings {
  std::string engine = "slurm";  //!< the only engine so far (docs/farm.md maps the jobs to others)
  int chunk = 10;                //!< frames per render task
  std::string output;            //!< the render's image sequence (a #### pattern)
  std::string partition;         //!< the engine's queue ("": its default)
  bool fit = true;               //!< false: the project's fit result is there; render only
};

//! One job of a submission, with the id the engine gave it.
struct FarmJob {
  std::string name;              //!< "fit" or "render"
  std::filesystem::path script;  //!< the batch script written for it
  std::string id;                //!< the engine's job id
};

//! The folder of a project's submissions: NAME.farm beside NAME.weft.
std::filesystem::path farmFolder(const std::filesystem::path& projectFile);

//! Writes the batch scripts of a project's jobs into its farm folder and submits them (Slurm's
//! sbatch, the render with --dependency=afterok on the fit), then records the job ids in
//! FOLDER/jobs.json. `cli` is the weft-cli the nodes run. Throws weft::Error naming the problem
//! (no output pattern, an engine that is not installed, sbatch's own message when it refuses).
std::vector<FarmJob> submitToFarm(const std::filesystem::path& projectFile, const FarmSettings& s,
                                  const std::filesystem::path& cli);

//! A job of the project's last submission as the engine reports it.
struct FarmJobState {
  std::string name, id;
  std::string state;        //!< Slurm's: PENDING, RUNNING, COMPLETED, FAILED, CANCELLED, ...
  int done = 0, total = 0;  //!< an array job's finished tasks of all

  bool completed() const { return state == "COMPLETED"; }
  bool inProgress() const { return state == "PENDING" || state == "RUNNING"; }
};
//! Each job of the project's last submission (FOLDER/jobs.json), asked of the engine.
std::vector<FarmJobState> farmStatus(const std::filesystem::path& projectFile);

}  // namespace weft
