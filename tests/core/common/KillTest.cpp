// kill -9 at random moments of every job that writes (docs/reliability.md, "Faults"): a killed run
// leaves under each final name the old version or the new one, whole (a fit's maps and a layer's
// files as a folder, frames of a sequence file by file), and the next run of the same job removes
// what the killed one left and writes what an uninterrupted run writes. The project save has its
// own such test (Project.AWriterKilledAtAnyMomentLeavesTheOldOrTheNewVersion).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <functional>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "SynthClip.h"
#include "TempDir.h"
#include "common/AtomicFile.h"
#include "common/Error.h"
#include "io/ImageIO.h"

using namespace weft;
namespace fs = std::filesystem;

namespace {
// Every file under `folder` but the hidden ones, by relative path, with its content: an image's
// pixels (EXR headers carry the time they were written), another file's bytes. An image that does
// not read whole is "unreadable".
using Snapshot = std::map<std::string, std::string>;

std::string content(const fs::path& file) {
  if (!isImageFile(file)) return readTextFile(file);
  try {
    const Image image = readImage(file);
    return std::to_string(image.width) + "x" + std::to_string(image.height) + "x" +
           std::to_string(image.channels) + ":" +
           std::string(reinterpret_cast<const char*>(image.pixels.data()),
                       image.pixels.size() * sizeof(float));
  } catch (const Error&) {
    return "unreadable";
  }
}

Snapshot snapshot(const fs::path& folder) {
  Snapshot files;
  std::error_code ec;
  if (!fs::exists(folder, ec)) return files;
  for (auto it = fs::recursive_directory_iterator(folder); it != fs::recursive_directory_iterator();
       ++it) {
    if (it->path().filename().string().front() == '.') {
      if (it->is_directory()) it.disable_recursion_pending();
      continue;
    }
    if (it->is_regular_file()) files[fs::relative(it->path(), folder).string()] = content(*it);
  }
  return files;
}

// The names of the files in which two snapshots differ ("" when they are the same).
std::string differences(const Snapshot& a, const Snapshot& b) {
  std::string names;
  for (const auto& [name, bytes] : a)
    if (!b.count(name) || b.at(name) != bytes) names += " " + name;
  for (const auto& [name, bytes] : b)
    if (!a.count(name)) names += " " + name;
  return names;
}

// The files of `files` under `prefix` ("uv/").
Snapshot under(const Snapshot& files, const std::string& prefix) {
  Snapshot part;
  for (const auto& [name, bytes] : files)
    if (name.rfind(prefix, 0) == 0) part[name] = bytes;
  return part;
}

// Runs weft-cli with `args`, killed with SIGKILL `killAfter` seconds in (never when negative) or
// as soon as `killWhen` says so; returns the seconds it ran, and whether it was killed.
struct JobRun {
  double seconds = 0;
  bool killed = false;
};

JobRun runCli(const std::vector<std::string>& args, double killAfter = -1,
              const std::function<bool()>& killWhen = {}) {
  const auto start = std::chrono::steady_clock::now();
  const pid_t child = fork();
  if (child == 0) {
    const int quiet = ::open("/dev/null", O_WRONLY);
    ::dup2(quiet, STDOUT_FILENO);
    ::dup2(quiet, STDERR_FILENO);
    std::vector<char*> argv{const_cast<char*>(WEFT_CLI_PATH)};
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(WEFT_CLI_PATH, argv.data());
    _exit(127);
  }
  JobRun run;
  int status = 0;
  for (;;) {
    run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (::waitpid(child, &status, WNOHANG) == child) break;
    if ((killAfter >= 0 && run.seconds >= killAfter) || (killWhen && killWhen())) {
      ::kill(child, SIGKILL);
      ::waitpid(child, &status, 0);
      run.killed = true;
      break;
    }
    ::usleep(killWhen ? 200 : 2000);
  }
  if (!run.killed) {
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << args[0] << " failed";
  }
  return run;
}

class KilledJobs : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::TempDir;
    test::makeSynthClip(dir_->path() / "clip", "dress", 6, 128, 1);
    runCli(fitArgs(dir_->path() / "result", 40));
  }
  static void TearDownTestSuite() { delete dir_; }
  static std::string at(const std::string& name) { return (dir_->path() / name).string(); }
  // Fits of different lengths give different maps (the seed may not: the field solver has no
  // random start).
  static std::vector<std::string> fitArgs(const fs::path& out, int iterations) {
    return {"fit",      at("clip"), "--out",   out.string(),
            "--preset", "preview",  "--iters", std::to_string(iterations)};
  }
  static std::string texture(const std::string& name) {
    return std::string(WEFT_TEXTURE_SHELF) + "/" + name + ".png";
  }

  // Runs `job` (whose output folder is `out`) killed at `kills` moments drawn at random over an
  // uninterrupted run's time, checking after each kill with `check(the output's files)`; then runs
  // it through and expects no leftovers and what the uninterrupted run wrote (in `reference`).
  template <typename Check>
  void killAtRandom(const std::vector<std::string>& job, const std::vector<std::string>& reference,
                    const fs::path& out, const fs::path& referenceOut, const Check& check,
                    int kills = 4) {
    const double seconds = runCli(reference).seconds;
    const Snapshot fresh = snapshot(referenceOut);
    ASSERT_FALSE(fresh.empty());
    std::mt19937 random(7);
    std::uniform_real_distribution<double> moment(0.05, 0.95);
    int killed = 0;
    for (int k = 0; k < kills; ++k) {
      const double when = moment(random) * seconds;
      const JobRun run = runCli(job, when);
      killed += run.killed;
      SCOPED_TRACE("killed after " + std::to_string(when) + " s of " + std::to_string(seconds));
      check(snapshot(out), fresh);
    }
    EXPECT_GT(killed, 0) << "every run ended before its kill";
    runCli(job);
    EXPECT_TRUE(test::leftovers(out).empty()) << test::leftovers(out).front();
    check(snapshot(out), fresh);
  }

  static inline test::TempDir* dir_ = nullptr;
};

// Each file under a final name is the old one or the new one.
void expectEachFileOldOrNew(const Snapshot& now, const Snapshot& old, const Snapshot& fresh,
                            const std::string& prefix = "") {
  for (const auto& [name, bytes] : now) {
    const auto o = old.find(name), f = fresh.find(prefix + name);
    EXPECT_TRUE((o != old.end() && o->second == bytes) || (f != fresh.end() && f->second == bytes))
        << name << " is neither the old file nor the new one";
  }
}
}  // namespace

TEST_F(KilledJobs, AFitLeavesTheOldMapsOrTheNewOnesAndRunsThroughAfter) {
  const fs::path out = dir_->path() / "fit";
  runCli(fitArgs(out, 20));  // the old result, a shorter fit
  const Snapshot old = snapshot(out);
  ASSERT_NE(differences(under(old, "uv/"), under(snapshot(dir_->path() / "result"), "uv/")), "");
  killAtRandom(fitArgs(out, 40), fitArgs(dir_->path() / "fit-reference", 40), out,
               dir_->path() / "fit-reference", [&](const Snapshot& now, const Snapshot& fresh) {
                 for (const std::string folder : {"uv/", "quality/"}) {
                   const Snapshot maps = under(now, folder);
                   EXPECT_TRUE(maps == under(old, folder) || maps == under(fresh, folder))
                       << folder << " holds maps of two fits";
                 }
                 const auto settings = now.find("settings.json");
                 ASSERT_NE(settings, now.end());
                 EXPECT_TRUE(settings->second == old.at("settings.json") ||
                             settings->second == fresh.at("settings.json"));
               });
  // And once more, the moment the first new map is whole on disk (in uv/, or in a folder beside).
  const auto start = fs::file_time_type::clock::now();
  const auto aMapIsWritten = [&] {
    std::error_code ec;
    for (const auto& entry : fs::recursive_directory_iterator(out, ec)) {
      const std::string path = entry.path().string();
      const bool newMap = path.find("/.uv.tmp") != std::string::npos ||
                          (path.find("/uv/") != std::string::npos &&
                           entry.path().filename().string().front() != '.');
      if (newMap && entry.is_regular_file(ec) && entry.last_write_time(ec) > start) return true;
    }
    return false;
  };
  const Snapshot before = snapshot(out);
  ASSERT_TRUE(runCli(fitArgs(out, 20), -1, aMapIsWritten).killed);
  EXPECT_EQ(differences(under(snapshot(out), "uv/"), under(before, "uv/")), "")
      << "a fit killed while it wrote its maps left some of them new";
  runCli(fitArgs(out, 40));
  EXPECT_EQ(differences(under(snapshot(out), "uv/"),
                        under(snapshot(dir_->path() / "fit-reference"), "uv/")),
            "");
}

TEST_F(KilledJobs, ARenderToASequenceLeavesEachFrameOldOrNew) {
  const fs::path out = dir_->path() / "render";
  const auto render = [&](const fs::path& folder, const std::string& print) {
    return std::vector<std::string>{
        "render",    at("clip"),     "--uv",  at("result"),
        "--texture", texture(print), "--out", (folder / "f.####.png").string()};
  };
  runCli(render(out, "stripes"));
  const Snapshot old = snapshot(out);
  killAtRandom(render(out, "checks"), render(dir_->path() / "render-reference", "checks"), out,
               dir_->path() / "render-reference", [&](const Snapshot& now, const Snapshot& fresh) {
                 EXPECT_EQ(now.size(), old.size());
                 expectEachFileOldOrNew(now, old, fresh);
               });
  EXPECT_EQ(differences(snapshot(out), snapshot(dir_->path() / "render-reference")), "");
}

TEST_F(KilledJobs, AnExportLeavesEachPassFileOldOrNew) {
  const fs::path out = dir_->path() / "export";
  const auto exportTo = [&](const fs::path& folder, const std::string& print) {
    return std::vector<std::string>{"export",    at("clip"),          "--uv",  at("result"),
                                    "--texture", texture(print),      "--out", folder.string(),
                                    "--passes",  "stmap,albedo,matte"};
  };
  runCli(exportTo(out, "stripes"));
  const Snapshot old = snapshot(out);
  killAtRandom(exportTo(out, "checks"), exportTo(dir_->path() / "export-reference", "checks"), out,
               dir_->path() / "export-reference", [&](const Snapshot& now, const Snapshot& fresh) {
                 expectEachFileOldOrNew(now, old, fresh);
               });
  EXPECT_EQ(differences(snapshot(out), snapshot(dir_->path() / "export-reference")), "");
}

TEST_F(KilledJobs, AnImportLeavesTheOldFramesOrMasksOrTheNewOnes) {
  // Frames make a new clip (an import refuses a folder that has frames): each killed import
  // leaves none or all of them, and an import into what it left runs through.
  const auto importFrames = [&](const fs::path& clip) {
    return std::vector<std::string>{"import",      at("clip") + "/frames", "--out",
                                    clip.string(), "--max-size",           "120"};
  };
  const fs::path framesReference = dir_->path() / "imported-framesReference";
  const double seconds = runCli(importFrames(framesReference)).seconds;
  const Snapshot fresh = snapshot(framesReference);
  std::mt19937 random(7);
  std::uniform_real_distribution<double> moment(0.05, 0.95);
  for (int k = 0; k < 4; ++k) {
    const fs::path out = dir_->path() / ("imported-" + std::to_string(k));
    const double when = moment(random) * seconds;
    SCOPED_TRACE("killed after " + std::to_string(when) + " s of " + std::to_string(seconds));
    runCli(importFrames(out), when);
    const Snapshot frames = under(snapshot(out), "frames/");
    EXPECT_TRUE(frames.empty() || frames == under(fresh, "frames/"))
        << "frames/ holds part of an import";
    if (frames.empty()) runCli(importFrames(out));
    EXPECT_EQ(differences(snapshot(out), fresh), "");
    EXPECT_TRUE(test::leftovers(out).empty()) << test::leftovers(out).front();
  }

  // Masks, the user's work: brought in again (grown) over the clip's own, the old set or the new.
  const fs::path clip = dir_->path() / "masked", reference = dir_->path() / "masked-reference";
  fs::copy(at("clip"), clip, fs::copy_options::recursive);
  fs::copy(at("clip"), reference, fs::copy_options::recursive);
  const auto importMasks = [&](const fs::path& into) {
    return std::vector<std::string>{
        "import", at("clip") + "/masks", "--out", into.string(), "--as", "masks", "--grow", "3"};
  };
  const Snapshot oldMasks = under(snapshot(clip), "masks/");
  killAtRandom(importMasks(clip), importMasks(reference), clip, reference,
               [&](const Snapshot& now, const Snapshot& fresh) {
                 const Snapshot masks = under(now, "masks/");
                 EXPECT_TRUE(masks == oldMasks || masks == under(fresh, "masks/"))
                     << "masks/ holds masks of two imports";
               });
  EXPECT_EQ(differences(under(snapshot(clip), "masks/"), under(snapshot(reference), "masks/")), "");
}
