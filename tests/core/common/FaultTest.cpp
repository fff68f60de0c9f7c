// Faults as tests (docs/reliability.md, "Faults"): a job whose disk fills up or is read-only ends
// with a message naming the file and the cause, leaves the output it was to replace as it was, and
// leaves no temporary behind. The disks are small tmpfs mounts (the tests need root to mount them
// and are skipped without it).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/mount.h>
#include <unistd.h>

#include <fstream>

#include "ExpectError.h"
#include "SynthClip.h"
#include "TempDir.h"
#include "clip/Clip.h"
#include "clip/UvMap.h"
#include "color/ColorConfig.h"
#include "common/AtomicFile.h"
#include "ingest/Import.h"
#include "io/ImageIO.h"
#include "project/Project.h"
#include "retexture/ExportJob.h"
#include "retexture/RenderJob.h"
#include "uvfit/FitJob.h"

using namespace weft;
namespace fs = std::filesystem;

namespace {
// A tmpfs of `kib` KiB at `where`, filled up to `leftKib` KiB free when asked.
class SmallDisk {
 public:
  SmallDisk(const fs::path& where, int kib, bool readOnly = false) : where_(where) {
    fs::create_directories(where);
    const std::string options = "size=" + std::to_string(kib) + "k";
    mounted_ =
        ::mount("tmpfs", where.c_str(), "tmpfs", readOnly ? MS_RDONLY : 0, options.c_str()) == 0;
  }
  ~SmallDisk() {
    if (mounted_) ::umount(where_.c_str());
  }
  bool mounted() const { return mounted_; }
  // Fills the disk but for about `leftKib` KiB.
  void fill(int leftKib) {
    const fs::space_info space = fs::space(where_);
    const auto size = static_cast<std::streamsize>(space.available) - leftKib * 1024;
    std::ofstream filler(where_ / "filler", std::ios::binary);
    const std::string block(4096, '\0');
    for (std::streamsize done = 0; done + 4096 <= size; done += 4096)
      filler.write(block.data(), 4096);
  }
  // The temporaries jobs left on the disk.
  std::vector<std::string> hidden() const { return test::leftovers(where_); }

 private:
  fs::path where_;
  bool mounted_ = false;
};

class Faults : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::TempDir;
    test::makeSynthClip(dir_->path() / "clip", "dress", 6, 160, 1);
    const Clip clip = Clip::open(dir_->path() / "clip");
    writeUvMaps(dir_->path() / "result/uv", clip, identityUvMaps(clip));
  }
  static void TearDownTestSuite() { delete dir_; }
  static Clip clip() { return Clip::open(dir_->path() / "clip"); }
  static RenderSettings render(const fs::path& output) {
    RenderSettings s;
    s.texture.file = std::string(WEFT_TEXTURE_SHELF) + "/checks.png";
    s.output = output.string();
    return s;
  }
  static void run(const RenderSettings& s) {
    runRender(clip(), *ColorConfig::builtIn(), dir_->path() / "result/uv", s,
              dir_->path() / "cache", nullptr);
  }
  static inline test::TempDir* dir_ = nullptr;
};
}  // namespace

TEST_F(Faults, AFullDiskEndsAVideoRenderAndKeepsTheOldVideo) {
  SmallDisk disk(dir_->path() / "full-video", 256);
  if (!disk.mounted()) GTEST_SKIP() << "no tmpfs mount here (needs root)";
  const fs::path video = dir_->path() / "full-video/out.mp4";
  writeTextAtomically(video, "the old video");
  disk.fill(8);
  test::expectError([&] { run(render(video)); }, "no space left on device");
  EXPECT_EQ(readTextFile(video), "the old video");
  EXPECT_TRUE(disk.hidden().empty()) << disk.hidden().front();
}

TEST_F(Faults, AFullDiskEndsASequenceExportAndProjectSaveNamingTheFile) {
  SmallDisk disk(dir_->path() / "full", 192);
  if (!disk.mounted()) GTEST_SKIP() << "no tmpfs mount here (needs root)";
  const fs::path root = dir_->path() / "full";
  writeTextAtomically(root / "seq/f.1001.exr", "the old frame");
  writeTextAtomically(root / "project.weft", "the old project");
  disk.fill(16);
  test::expectError([&] { run(render(root / "seq/f.####.exr")); }, "no space left on device");
  EXPECT_EQ(readTextFile(root / "seq/f.1001.exr"), "the old frame");
  ExportSettings passes;
  passes.render = render("");
  passes.passes = {"stmap"};
  test::expectError(
      [&] {
        runExport(clip(), *ColorConfig::builtIn(), dir_->path() / "result/uv", passes,
                  root / "passes", dir_->path() / "cache", nullptr);
      },
      "stmap");
  Project project;
  project.clip = (dir_->path() / "clip").string();
  project.render.texture.file = std::string(300000, 'x');  // more than the disk holds
  test::expectError([&] { writeProject(root / "project.weft", project); },
                    "no space left on device");
  EXPECT_EQ(readTextFile(root / "project.weft"), "the old project");
  FitSettings quick = FitSettings::named("preview");
  quick.iterations = 2;
  test::expectError([&] { runFit(clip(), quick, root / "fit", false, nullptr); },
                    "no space left on device");
  EXPECT_TRUE(disk.hidden().empty()) << disk.hidden().front();
}

TEST_F(Faults, AReadOnlyDiskIsCalledReadOnly) {
  SmallDisk disk(dir_->path() / "read-only", 64, true);
  if (!disk.mounted()) GTEST_SKIP() << "no tmpfs mount here (needs root)";
  test::expectError([&] { run(render(dir_->path() / "read-only/out.mp4")); },
                    "read-only file system");
  test::expectError([&] { run(render(dir_->path() / "read-only/f.####.png")); },
                    "read-only file system");
  // A disk that is neither full nor read-only adds nothing to a message.
  EXPECT_EQ(diskProblem(dir_->path()), "");
  EXPECT_EQ(diskProblem("/proc/self"), "");
}

// A job killed outright leaves its temporaries; the next run of the same output removes them (and
// only those whose process is gone), and the output it was replacing is still there meanwhile.
TEST_F(Faults, AKilledRenderLeavesTheOldVideoAndTheNextRunCleansUp) {
  const fs::path out = dir_->path() / "killed";
  writeTextAtomically(out / "out.mp4", "the old video");
  const std::string command = "'" WEFT_CLI_PATH "' render '" + (dir_->path() / "clip").string() +
                              "' --uv '" + (dir_->path() / "result").string() +
                              "' --texture '" WEFT_TEXTURE_SHELF "/checks.png' --out '" +
                              (out / "out.mp4").string() + "'";
  const fs::path pidFile = out / "pid";
  ASSERT_EQ(
      std::system((command + " > /dev/null 2>&1 & echo $! > '" + pidFile.string() + "'").c_str()),
      0);
  const pid_t pid = std::stoi(readTextFile(pidFile));
  // Killed once the encoder's temporary file is there, mid-render.
  const fs::path temporary = out / (".out.tmp" + std::to_string(pid) + ".mp4");
  for (int i = 0; i < 400 && !fs::exists(temporary); ++i) ::usleep(25000);
  ASSERT_TRUE(fs::exists(temporary));
  ::kill(pid, SIGKILL);
  for (int i = 0; i < 400 && ::kill(pid, 0) == 0; ++i) ::usleep(25000);
  EXPECT_EQ(readTextFile(out / "out.mp4"), "the old video");
  EXPECT_TRUE(fs::exists(temporary));
  // Another live process's temporary and a hidden file of the user's stay.
  writeTextAtomically(out / (".out.tmp" + std::to_string(::getpid()) + ".mp4"), "in use");
  writeTextAtomically(out / ".notes", "mine");
  ASSERT_EQ(std::system((command + " > /dev/null 2>&1").c_str()), 0);
  EXPECT_FALSE(fs::exists(temporary));
  EXPECT_TRUE(fs::exists(out / (".out.tmp" + std::to_string(::getpid()) + ".mp4")));
  EXPECT_TRUE(fs::exists(out / ".notes"));
  EXPECT_NE(readTextFile(out / "out.mp4"), "the old video");
}

// Two fits into one result folder: the second is refused while the first holds it.
TEST_F(Faults, AResultFolderBeingWrittenIsRefusedToASecondJob) {
  const fs::path result = dir_->path() / "locked";
  {
    const FolderLock first(result, "a fit");
    FitSettings quick = FitSettings::named("preview");
    quick.iterations = 1;
    test::expectError([&] { runFit(clip(), quick, result, false, nullptr); },
                      "another job is writing it (a fit, process " + std::to_string(::getpid()));
    EXPECT_FALSE(fs::exists(result / "settings.json"));
  }
  const FolderLock again(result, "a fit");  // let go with the first
}

// An import of frames onto a full disk names the cause; importing masks over a clip's good ones
// onto a full disk leaves the clip's masks as they were.
TEST_F(Faults, AFullDiskEndsAnImportAndKeepsTheClipsMasks) {
  SmallDisk disk(dir_->path() / "full-import", 768);
  if (!disk.mounted()) GTEST_SKIP() << "no tmpfs mount here (needs root)";
  const fs::path root = dir_->path() / "full-import";
  test::makeSynthClip(root / "small", "sheet", 3, 48, 1);
  const Image before = Clip::open(root / "small").mask(1);
  disk.fill(4);
  ImportSettings frames;
  test::expectError(
      [&] {
        runImport(dir_->path() / "clip/frames", root / "copy", frames, *ColorConfig::builtIn(),
                  nullptr);
      },
      "no space left on device");
  // The clip's own masks (a copy off the disk), brought in again over them.
  fs::remove_all(dir_->path() / "small-masks");
  fs::copy(root / "small/masks", dir_->path() / "small-masks");
  ImportSettings masks;
  masks.layer = ImportLayer::Masks;
  std::error_code ec;
  fs::remove(root / "filler", ec);
  disk.fill(1);
  test::expectError(
      [&] {
        runImport(dir_->path() / "small-masks", root / "small", masks, *ColorConfig::builtIn(),
                  nullptr);
      },
      "no space left on device");
  EXPECT_EQ(Clip::open(root / "small").mask(1).pixels, before.pixels);
  EXPECT_TRUE(disk.hidden().empty()) << disk.hidden().front();
}
