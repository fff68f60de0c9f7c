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
#include "clip/Clip.h"
#include "common/AtomicFile.h"
#include "common/Process.h"
#include "ingest/Import.h"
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
      {"{\"weft_project\": 1, \"clip\": \"clip\", \"fit\": {\"iterations\": \"many\"}}",
       "fit: iterations: must be a number, not string \"many\""},
      {"{\"weft_project\": 1e30, \"clip\": \"clip\"}", "not a Weft project"},
      {"{\"weft_project\": 4294967297, \"clip\": \"clip\"}",
       "\"weft_project\" (the version) must be a whole number from"},
      // The strict reader: a misspelt key is refused rather than left at its default.
      {"{\"weft_project\": 1, \"clip\": \"clip\", \"fit\": {\"weightTmp\": 7}}",
       "fit: unknown key 'weightTmp'"},
      {"{\"weft_project\": 1, \"clip\": \"clip\", \"render\": {\"shadding\": \"auto\"}}",
       "render: unknown key 'shadding'"},
      {"{\"weft_project\": 1, \"clip\": \"clip\", \"exports\": {}}", "unknown key 'exports'"},
      {"{\"weft_project\": 1, \"clip\": \"clip\", \"fit\": {\"iterations\": 1e6122}}",
       "not a readable Weft project"},
      // A version-0 file whose texture would move into a "render" that is not an object.
      {"{\"weft_project\": 0, \"clip\": \"clip\", \"texture\": {}, \"render\": \"x\"}",
       "\"render\" must be an object of render settings, not string"},
      {"{\"weft_project\": 1, \"clip\": \"clip\", \"fit\": {\"solver\": \"fields\"}}",
       "fit: solver: solver 'fields' is unknown (use field, network or local-global)"},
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

// A project file decides where jobs write only within its own folders.
TEST(Project, AResultOutsideTheProjectsFoldersOrAFileAsAssetsIsRefused) {
  test::TempDir dir;
  Project p = sample(dir);
  fs::create_directories(dir / "elsewhere");
  fs::create_directory_symlink(dir / "elsewhere", dir / "shot/clip/link");
  for (const fs::path& result :
       {dir / "elsewhere", dir / "shot/clip/../../elsewhere", dir / "shot/clip/link"}) {
    p.result = result.string();
    writeProject(dir / "shot/shot.weft", p);
    test::expectError([&] { readProject(dir / "shot/shot.weft"); },
                      "its \"result\" (" + fs::path(p.result).lexically_normal().string());
  }
  p.result = (dir / "shot/clip/results/other").string();  // inside the clip folder: fine
  writeProject(dir / "shot/shot.weft", p);
  EXPECT_EQ(resultFolder(readProject(dir / "shot/shot.weft")), dir / "shot/clip/results/other");
  p.result.clear();
  writeTextAtomically(dir / "shot/notes.txt", "not a folder");
  p.assets = (dir / "shot/notes.txt").string();
  writeProject(dir / "shot/shot.weft", p);
  test::expectError([&] { readProject(dir / "shot/shot.weft"); }, "is a file, not a folder");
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

// Version 1 wrote tmp_robust_px 2 for every fit, read by the local/global solver alone: a field
// fit's becomes the field's own default, a local/global fit's and a value someone chose stay.
TEST(Project, VersionOneFieldFitsGetTheFieldsLinkThreshold) {
  test::TempDir dir;
  sample(dir);
  auto read = [&](const std::string& fit) {
    writeTextAtomically(dir / "shot/old.weft",
                        R"({"weft_project": 1, "clip": "clip", "fit": )" + fit + "}");
    return readProject(dir / "shot/old.weft").fit.tmpRobustPx;
  };
  EXPECT_EQ(read(R"({"solver": "field", "tmp_robust_px": 2})"), FitSettings{}.tmpRobustPx);
  EXPECT_EQ(read(R"({"tmp_robust_px": 2})"), FitSettings{}.tmpRobustPx);
  EXPECT_EQ(read(R"({"solver": "local-global", "tmp_robust_px": 2})"), 2);
  EXPECT_EQ(read(R"({"solver": "field", "tmp_robust_px": 3})"), 3);
  EXPECT_NE(FitSettings{}.tmpRobustPx, 2);  // else this test checks nothing
}

// A writer killed with SIGKILL at 50 random moments, while it saves a project with its asset
// folder, always leaves a project that opens as exactly the old or the new version, with that
// version's assets.
TEST(Project, AWriterKilledAtAnyMomentLeavesTheOldOrTheNewVersion) {
  test::TempDir dir;
  test::writeFoldClip(dir / "clip", {});
  const fs::path file = dir / "p.weft";
  // Two versions of the assets, told apart by frame 0's mask.
  for (const char* version : {"a", "b"}) {
    writeImage(dir / version / "masks/000000.png",
               Image::make(64, 48, 1, version[0] == 'a' ? 0.0f : 1.0f), PixelType::UInt8);
  }
  Project a, b;
  a.clip = b.clip = (dir / "clip").string();
  a.assets = (dir / "a").string(), b.assets = (dir / "b").string();
  a.fit.iterations = 100, b.fit.iterations = 200;
  a.render.texture.cmPerRepeat = 20, b.render.texture.cmPerRepeat = 30;
  const auto start = std::chrono::steady_clock::now();
  saveProjectAs(file, a);
  const auto saveMicroseconds = std::chrono::duration_cast<std::chrono::microseconds>(
                                    std::chrono::steady_clock::now() - start)
                                    .count();
  std::mt19937 random(7);
  // Kills land anywhere within the next few saves.
  std::uniform_int_distribution<long> delay(0, 4000 + 3 * saveMicroseconds);
  int sawA = 0, sawB = 0;
  for (int k = 0; k < 50; ++k) {
    std::string exe = WEFT_PROJECT_WRITER, path = file.string(), clip = a.clip, assetsA = a.assets,
                assetsB = b.assets;
    char* argv[] = {exe.data(), path.data(), clip.data(), assetsA.data(), assetsB.data(), nullptr};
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
    std::vector<std::string> warnings;
    Project read = readProject(file, &warnings);
    ASSERT_TRUE(warnings.empty()) << "kill " << k << ": " << warnings[0];
    const bool isA = read.fit.iterations == 100;
    const Image mask = readImage(fs::path(read.assets) / "masks/000000.png");
    EXPECT_EQ(mask.pixels[0], isA ? 0.0f : 1.0f)
        << "kill " << k << ": the JSON and its assets disagree";
    read.assets = (isA ? a : b).assets;
    ASSERT_TRUE(read == (isA ? a : b)) << "kill " << k << ": " << readTextFile(file);
    (isA ? sawA : sawB)++;
  }
  EXPECT_GT(sawA, 0);  // both versions seen: the kills did land between and during writes
  EXPECT_GT(sawB, 0);
  // The next save clears what the crashes left: one asset folder, no partial copies.
  saveProjectAs(file, b);
  int folders = 0;
  for (const auto& entry : fs::directory_iterator(dir.path()))
    if (entry.path().filename().string().find("p.assets") != std::string::npos) ++folders;
  EXPECT_EQ(folders, 1);
}

// Saving as a project gives it an asset folder holding copies of the clip's layers (normals in
// Weft's convention) and its fit; later work goes there and leaves the clip folder alone.
TEST(Project, SavingGivesTheProjectItsOwnAssetFolder) {
  test::TempDir dir;
  Project p = sample(dir);
  ClipSettings stored = Clip::open(p.clip).settings();
  stored.normals.xRight = false;  // not Weft's convention: the copy must convert
  writeClipSettings(fs::path(p.clip) / "clip.json", stored);
  const Clip original = Clip::open(p.clip);
  ASSERT_GT(original.layerCount(ClipLayer::Mask), 0);
  ASSERT_GT(original.layerCount(ClipLayer::Normals), 0);
  writeTextAtomically(fs::path(p.clip) / "results/fit/uv/marker.txt", "fitted\n");
  const fs::path file = dir / "shot/shot.weft";
  const Project saved = saveProjectAs(file, p);
  EXPECT_EQ(saved.assets, (dir / "shot/shot.assets").string());
  EXPECT_EQ(readProject(file), saved);
  EXPECT_NE(readTextFile(file).find("\"assets\": \"shot.assets\""), std::string::npos);
  EXPECT_EQ(resultFolder(saved), dir / "shot/shot.assets/fit");
  EXPECT_EQ(readTextFile(resultFolder(saved) / "uv/marker.txt"), "fitted\n");
  const Clip clip = openProjectClip(saved);
  EXPECT_EQ(clip.layerDirectory(ClipLayer::Mask), dir / "shot/shot.assets/masks");
  EXPECT_EQ(clip.layerDirectory(ClipLayer::FlowForward),
            original.layerDirectory(ClipLayer::FlowForward));
  for (int i = 0; i < clip.frameCount(); ++i) {
    EXPECT_EQ(clip.mask(i).pixels, original.mask(i).pixels);
    // The same directions in the image frame, whatever convention the clip stores them in.
    const Image n = clip.normals(i), m = original.normals(i);
    const auto s = clip.settings().normals.toImageFrame(),
               t = original.settings().normals.toImageFrame();
    float worst = 0;
    for (size_t k = 0; k < n.pixels.size(); ++k)
      worst = std::max(worst, std::abs(n.pixels[k] * s[k % 3] - m.pixels[k] * t[k % 3]));
    EXPECT_LT(worst, 1e-6f) << "frame " << i;
  }
  // A mask changed in the project leaves the clip's own untouched.
  writeImage(clip.layerPath(ClipLayer::Mask, 0), Image::make(clip.width(), clip.height(), 1, 0.0f),
             PixelType::UInt8);
  EXPECT_EQ(Clip::open(p.clip).mask(0).pixels, original.mask(0).pixels);
  // An import while the project is open goes into its assets too.
  for (int i = 0; i < clip.frameCount(); ++i)
    writeImage(dir / "matte" / (std::to_string(i) + ".png"),
               Image::make(clip.width(), clip.height(), 1, 1.0f), PixelType::UInt8);
  ImportSettings matte;
  matte.layer = ImportLayer::Masks;
  runImport(dir / "matte", saved.clip, matte, *ColorConfig::builtIn(), {}, saved.assets);
  EXPECT_EQ(openProjectClip(saved).mask(1).pixels,
            std::vector<float>(clip.width() * clip.height(), 1.0f));
  EXPECT_EQ(Clip::open(p.clip).mask(1).pixels, original.mask(1).pixels);
  // Saving again keeps the folder; saving as another file copies it; saving another project over
  // that file replaces its assets and removes the ones no project names any more.
  EXPECT_EQ(saveProjectAs(file, saved).assets, saved.assets);
  const Project copy = saveProjectAs(dir / "shot/take2.weft", saved);
  EXPECT_EQ(copy.assets, (dir / "shot/take2.assets").string());
  EXPECT_EQ(readImage(fs::path(copy.assets) / "masks/000000.png").pixels,
            openProjectClip(saved).mask(0).pixels);
  const Project over = saveProjectAs(dir / "shot/take2.weft", p);
  EXPECT_EQ(over.assets, (dir / "shot/take2.assets-2").string());
  EXPECT_FALSE(fs::exists(dir / "shot/take2.assets"));
  EXPECT_EQ(readImage(fs::path(over.assets) / "masks/000000.png").pixels, original.mask(0).pixels);
  // A missing asset folder is recovered from: the project opens on the clip's own layers.
  fs::remove_all(saved.assets);
  std::vector<std::string> warnings;
  const Project recovered = readProject(file, &warnings);
  EXPECT_TRUE(recovered.assets.empty());
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("asset folder"), std::string::npos);
}

// The fit result (its flow cache, checkpoint and maps: the big part) is shared with the project's
// asset folder, not copied; a new version written on either side leaves the other's alone.
TEST(Project, SavingSharesTheFitResultsFilesRatherThanCopyingThem) {
  test::TempDir dir;
  const Project p = sample(dir);
  const fs::path fit = fs::path(p.clip) / "results/fit";
  writeTextAtomically(fit / "cache/fwd-0.flo", "flow\n");
  writeTextAtomically(fit / "settings.json", "{}\n");
  const FolderLock lock(fit, "a test");  // a fit running on the clip's result
  const Project saved = saveProjectAs(dir / "shot/shot.weft", p);
  const fs::path shared = resultFolder(saved) / "cache/fwd-0.flo";
  EXPECT_TRUE(fs::equivalent(shared, fit / "cache/fwd-0.flo"));  // one file, two names
  EXPECT_EQ(fs::hard_link_count(shared), 2u);
  EXPECT_FALSE(fs::exists(resultFolder(saved) / ".weft-lock"));  // the job's, not the copy's
  // The project's refit replaces the file: the clip's result keeps its own.
  writeTextAtomically(shared, "refitted\n");
  EXPECT_EQ(readTextFile(fit / "cache/fwd-0.flo"), "flow\n");
  EXPECT_EQ(readTextFile(shared), "refitted\n");
  // Saved as another file, the asset folder's files are shared the same way.
  const Project copy = saveProjectAs(dir / "shot/take2.weft", saved);
  EXPECT_TRUE(fs::equivalent(fs::path(copy.assets) / "fit/settings.json", fit / "settings.json"));
  EXPECT_TRUE(fs::equivalent(fs::path(copy.assets) / "masks/000000.png",
                             fs::path(saved.assets) / "masks/000000.png"));
}

// Where a hard link cannot be made (another disk), the files are copied.
TEST(Project, FilesOnAnotherDiskAreCopied) {
  const fs::path other = "/dev/shm";
  std::error_code ec;
  if (!fs::is_directory(other, ec) || ::access(other.c_str(), W_OK) != 0)
    GTEST_SKIP() << other << " is not a writable folder on another file system here";
  test::TempDir dir;
  const fs::path from = other / ("weft-share-" + std::to_string(::getpid()));
  writeTextAtomically(from / "a/b.txt", "b\n");
  copySharingFiles(from, dir / "to");
  EXPECT_EQ(readTextFile(dir / "to/a/b.txt"), "b\n");
  EXPECT_EQ(fs::hard_link_count(dir / "to/a/b.txt"), 1u);
  fs::remove_all(from);
}

// A farm renders a project with weft-cli exactly as the clip with the same settings.
TEST(Project, TheCommandLineRendersAProjectLikeItsClip) {
  test::TempDir dir;
  Project p = sample(dir);
  const fs::path result = resultFolder(p);
  const auto cli = [](std::vector<std::string> args) {
    args.insert(args.begin(), WEFT_CLI_PATH);
    const ProgramRun run = runProgram(args, true);
    EXPECT_EQ(run.status, 0) << run.output;
    return run.status == 0;
  };
  ASSERT_TRUE(cli({"baseline", p.clip, "--method", "identity", "--out", result.string()}));
  writeProject(dir / "shot/shot.weft", p);
  ASSERT_TRUE(
      cli({"render", (dir / "shot/shot.weft").string(), "--out", (dir / "a.####.png").string()}));
  ASSERT_TRUE(cli({"render", p.clip, "--uv", result.string(), "--texture", p.render.texture.file,
                   "--scale", "33", "--rotate", "15", "--out", (dir / "b.####.png").string()}));
  for (int k = 1001; k <= 1003; ++k) {
    const std::string name = "." + std::to_string(k) + ".png";
    ASSERT_TRUE(fs::exists(dir / ("a" + name)));
    EXPECT_EQ(readTextFile(dir / ("a" + name)), readTextFile(dir / ("b" + name))) << k;
  }
}
