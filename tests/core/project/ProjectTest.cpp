#include <gtest/gtest.h>

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <random>
#include <thread>

#include "ExpectError.h"
#include "FoldClip.h"
#include "TempDir.h"
#include "common/AtomicFile.h"
#include "io/ImageIO.h"
#include "project/Project.h"

extern char** environ;

using namespace weft;
namespace fs = std::filesystem;

namespace {

Project sample(const test::TempDir& dir) {
  test::writeFoldClip(dir / "shot/clip", {});
  writeImage(dir / "shot/fabric.png", Image::make(8, 8, 3, 0.5f), PixelType::UInt8);
  Project p;
  p.clip = (dir / "shot/clip").string();
  p.fit = FitSettings::named("preview");
  p.fit.iterations = 321;
  p.render.texture.file = (dir / "shot/fabric.png").string();
  p.render.texture.cmPerRepeat = 33;
  p.render.texture.rotationDegrees = 15;
  return p;
}

}  // namespace

TEST(Project, SavesAndReopensIdenticallyWithRelativePaths) {
  test::TempDir dir;
  const Project p = sample(dir);
  writeProject(dir / "shot/shot.weft", p);
  EXPECT_EQ(readProject(dir / "shot/shot.weft"), p);
  const std::string text = readTextFile(dir / "shot/shot.weft");
  EXPECT_NE(text.find("\"clip\": \"clip\""), std::string::npos) << text;
  EXPECT_NE(text.find("\"fabric.png\""), std::string::npos) << text;
  // The project folder moved elsewhere opens with its clip and texture found there.
  fs::rename(dir / "shot", dir / "archive");
  const Project moved = readProject(dir / "archive/shot.weft");
  EXPECT_EQ(moved.clip, (dir / "archive/clip").string());
  EXPECT_EQ(moved.render.texture.file, (dir / "archive/fabric.png").string());
  EXPECT_EQ(moved.fit.iterations, 321);
  EXPECT_EQ(resultFolder(moved), dir / "archive/clip/results/fit");
}

TEST(Project, CorruptOrForeignFilesSayWhatIsWrongAndChangeNothing) {
  test::TempDir dir;
  const Project p = sample(dir);
  const fs::path file = dir / "shot/shot.weft";
  writeProject(file, p);
  const std::string good = readTextFile(file);
  const std::pair<std::string, std::string> cases[] = {
      {"", "empty"},
      {good.substr(0, good.size() / 2), "not a readable Weft project"},
      {"[1, 2, 3]", "not a Weft project"},
      {"{\"clip\": \"clip\"}", "not a Weft project"},
      {"{\"weft_project\": 99, \"clip\": \"clip\"}", "newer Weft"},
      {"{\"weft_project\": 1, \"clip\": \"elsewhere\"}", "clip folder"},
      {"{\"weft_project\": 1, \"clip\": \"clip\", \"fit\": {\"iterations\": \"many\"}}", "malformed"},
  };
  for (const auto& [text, message] : cases) {
    writeTextAtomically(dir / "bad.weft", text);
    fs::copy_file(dir / "bad.weft", dir / "shot/bad.weft", fs::copy_options::overwrite_existing);
    test::expectError([&] { readProject(dir / "shot/bad.weft"); }, message);
    test::expectError([&] { readProject(dir / "shot/bad.weft"); }, "bad.weft");
    EXPECT_EQ(readTextFile(dir / "shot/bad.weft"), text) << "a failed open must not write";
  }
  // A missing texture is recovered from: the project opens without it, with a warning.
  fs::remove(dir / "shot/fabric.png");
  std::vector<std::string> warnings;
  const Project recovered = readProject(file, &warnings);
  EXPECT_TRUE(recovered.render.texture.file.empty());
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("fabric.png"), std::string::npos);
  EXPECT_EQ(recovered.fit.iterations, 321);
}

TEST(Project, VersionZeroIsMigrated) {
  test::TempDir dir;
  sample(dir);
  writeTextAtomically(dir / "shot/old.weft", R"({"weft_project": 0, "clip": "clip",
      "texture": {"file": "fabric.png", "cm_per_repeat": 12}})");
  const Project p = readProject(dir / "shot/old.weft");
  EXPECT_EQ(p.render.texture.cmPerRepeat, 12);
  EXPECT_EQ(p.render.texture.file, (dir / "shot/fabric.png").string());
}

// A writer killed with SIGKILL at 50 random moments always leaves a project that opens as exactly
// the old or the new version.
TEST(Project, AWriterKilledAtAnyMomentLeavesTheOldOrTheNewVersion) {
  test::TempDir dir;
  test::writeFoldClip(dir / "clip", {});
  const fs::path file = dir / "p.weft";
  Project a, b;
  a.clip = b.clip = (dir / "clip").string();
  a.fit.iterations = 100, b.fit.iterations = 200;
  a.render.texture.cmPerRepeat = 20, b.render.texture.cmPerRepeat = 30;
  writeProject(file, a);
  std::mt19937 random(7);
  std::uniform_int_distribution<int> delay(0, 4000);  // microseconds
  int sawA = 0, sawB = 0;
  for (int k = 0; k < 50; ++k) {
    std::string exe = WEFT_PROJECT_WRITER, path = file.string(), clip = (dir / "clip").string();
    char* argv[] = {exe.data(), path.data(), clip.data(), nullptr};
    pid_t child = 0;
    fs::remove(path + ".ready");
    ASSERT_EQ(posix_spawn(&child, exe.c_str(), nullptr, nullptr, argv, environ), 0);
    // Once it is writing (past its start-up), at a random moment within a few writes.
    for (int wait = 0; wait < 20000 && !fs::exists(path + ".ready"); ++wait)
      std::this_thread::sleep_for(std::chrono::microseconds(500));
    std::this_thread::sleep_for(std::chrono::microseconds(delay(random)));
    kill(child, SIGKILL);
    int status = 0;
    waitpid(child, &status, 0);
    const Project read = readProject(file);
    ASSERT_TRUE(read == a || read == b) << "kill " << k << ": " << readTextFile(file);
    (read == a ? sawA : sawB)++;
  }
  EXPECT_GT(sawA, 0);  // both versions seen: the kills did land between and during writes
  EXPECT_GT(sawB, 0);
}

// A farm renders a project with weft-cli exactly as the clip with the same settings.
TEST(Project, TheCommandLineRendersAProjectLikeItsClip) {
  test::TempDir dir;
  Project p = sample(dir);
  const std::string cli = WEFT_CLI_PATH;
  const fs::path result = resultFolder(p);
  ASSERT_EQ(std::system((cli + " baseline '" + p.clip + "' --method identity --out '" + result.string() + "' > /dev/null").c_str()), 0);
  writeProject(dir / "shot/shot.weft", p);
  ASSERT_EQ(std::system((cli + " render '" + (dir / "shot/shot.weft").string() + "' --out '" + (dir / "a.####.png").string() +
                         "' > /dev/null 2>&1").c_str()), 0);
  ASSERT_EQ(std::system((cli + " render '" + p.clip + "' --uv '" + result.string() + "' --texture '" + p.render.texture.file +
                         "' --scale 33 --rotate 15 --out '" + (dir / "b.####.png").string() + "' > /dev/null 2>&1").c_str()), 0);
  for (int k = 1001; k <= 1003; ++k) {
    const std::string name = "." + std::to_string(k) + ".png";
    ASSERT_TRUE(fs::exists(dir / ("a" + name)));
    EXPECT_EQ(readTextFile(dir / ("a" + name)), readTextFile(dir / ("b" + name))) << k;
  }
}
