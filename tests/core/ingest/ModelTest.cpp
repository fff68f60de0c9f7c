// Learned models through both runtimes (ONNX through OpenCV's DNN module, TorchScript through
// LibTorch), checked with stand-ins whose outputs are known functions of the input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <opencv2/dnn.hpp>
#include <sstream>

#include "ExpectError.h"
#include "TempDir.h"
#include "TinyModels.h"
#include "clip/Clip.h"
#include "clip/ClipReport.h"
#include "color/ColorConfig.h"
#include "common/AtomicFile.h"
#include "common/Process.h"
#include "ingest/Estimate.h"
#include "ingest/Import.h"
#include "ingest/LearnedModel.h"
#include "ingest/ModelLibrary.h"
#include "io/ImageIO.h"
#include "io/VideoReader.h"
#include "retexture/RenderJob.h"
#include "uvfit/FitJob.h"
#include "uvfit/FitSettings.h"

namespace fs = std::filesystem;
using namespace weft;

namespace {

class ModelTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::TempDir;
    const ProgramRun run = runProgram({"/usr/bin/python3", WEFT_TEST_SUPPORT "/make_onnx_models.py",
                                       (dir_->path() / "onnx").string()},
                                      true);
    ASSERT_EQ(run.status, 0)
        << "the ONNX stand-ins need Debian's python3-onnx (scripts/install-deps.sh)\n"
        << run.output;
  }
  static void TearDownTestSuite() { delete dir_; }
  static fs::path onnx(const std::string& name) { return dir_->path() / "onnx" / name; }
  static inline test::TempDir* dir_ = nullptr;
};

// A frame whose red runs across (x / width), green down (y / height), blue constant.
Image gradientFrame(int width, int height) {
  Image frame = Image::make(width, height, 3);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      frame.at(x, y, 0) = (x + 0.5f) / width;
      frame.at(x, y, 1) = (y + 0.5f) / height;
      frame.at(x, y, 2) = 0.25f;
    }
  return frame;
}

ModelRecipe identityRecipe(ModelFit fit) {
  ModelRecipe r;
  r.output = ModelOutput::Normals;
  r.inputSize = {32, 32};
  r.fit = fit;
  return r;
}

// The largest difference from `expected` over the pixels `where` picks.
template <typename Where>
float largestError(const Image& raw, const Image& expected, Where where) {
  float worst = 0;
  for (int y = 0; y < raw.height; ++y)
    for (int x = 0; x < raw.width; ++x)
      if (where(x, y))
        for (int c = 0; c < 3; ++c)
          worst = std::max(worst, std::abs(raw.at(x, y, c) - expected.at(x, y, c)));
  return worst;
}

// A clip of `frames` frames of size w x h, each painted by `paint(x, y, rgb)`.
template <typename Paint>
fs::path paintedClip(const fs::path& folder, int frames, int w, int h, Paint paint) {
  for (int t = 0; t < frames; ++t) {
    Image f = Image::make(w, h, 3);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) paint(x, y, &f.at(x, y, 0));
    writeImage(folder / "source" / ("f." + std::to_string(10 + t) + ".png"), f, PixelType::UInt8);
  }
  runImport((folder / "source/f.##.png").string(), folder / "clip", {}, *ColorConfig::builtIn(),
            nullptr);
  return folder / "clip";
}

// Red garment in the middle, a green arm across it, a blue head above, dark elsewhere.
void shirtAndArm(int x, int y, float* rgb) {
  rgb[0] = rgb[1] = rgb[2] = 0.05f;
  if (x >= 16 && x < 48 && y >= 16 && y < 44) rgb[0] = 0.9f, rgb[1] = rgb[2] = 0.05f;
  if (x >= 8 && x < 56 && y >= 28 && y < 34) rgb[1] = 0.9f, rgb[0] = rgb[2] = 0.05f;
  if (x >= 24 && x < 40 && y < 12) rgb[2] = 0.9f, rgb[0] = rgb[1] = 0.05f;
}
bool inGarment(int x, int y) {
  return x >= 16 && x < 48 && y >= 16 && y < 44 && !(y >= 28 && y < 34);
}
bool inHoldout(int x, int y) {
  return (x >= 8 && x < 56 && y >= 28 && y < 34) || (x >= 24 && x < 40 && y < 12);
}

}  // namespace

// Each fit maps the frame into the input and the output back: the identity model's output is the
// frame again, wherever the model saw it.
TEST_F(ModelTest, FitsPlaceTheFrameAndBringTheOutputBack) {
  const Image frame = gradientFrame(48, 30);  // wider than the square input
  for (const ModelFit fit : {ModelFit::Resize, ModelFit::Letterbox, ModelFit::Crop}) {
    const LearnedModel model(onnx("normals.onnx"), identityRecipe(fit));
    const Image raw = model.rawOutput(frame);
    ASSERT_EQ(raw.width, 48);
    ASSERT_EQ(raw.height, 30);
    ASSERT_EQ(raw.channels, 3);
    // Away from the edges, where the half-size output's blur stays inside the frame.
    const int margin = 4;
    auto inside = [&](int x, int y) {
      const bool cropped = fit == ModelFit::Crop && (x < 9 + margin || x >= 39 - margin);
      return !cropped && x >= margin && x < 48 - margin && y >= margin && y < 30 - margin;
    };
    EXPECT_LT(largestError(raw, frame, inside), 0.04f) << nameOf(fit);
    if (fit == ModelFit::Crop) {  // a square crop of the middle: the sides were never seen
      for (int y = 0; y < 30; ++y) EXPECT_EQ(raw.at(0, y, 0), 0.0f) << y;
    }
  }
}

TEST_F(ModelTest, ChannelOrderRangeMeanAndStdAreTheRecipes) {
  const Image frame = gradientFrame(32, 32);
  ModelRecipe r = identityRecipe(ModelFit::Resize);
  r.channels = "bgr";
  r.inputRange = {0, 255};
  r.mean = {10, 20, 30};
  r.std = {2, 4, 8};
  const Image raw = LearnedModel(onnx("normals.onnx"), r).rawOutput(frame);
  // Input channel c is the frame's channel 2 - c, scaled to 0-255, normalised.
  for (int y = 8; y < 24; y += 5)
    for (int x = 8; x < 24; x += 5)
      for (int c = 0; c < 3; ++c) {
        const float expected = (255 * frame.at(x, y, 2 - c) - r.mean[c]) / r.std[c];
        EXPECT_NEAR(raw.at(x, y, c), expected, 0.04f * 255 / r.std[c]) << x << "," << y << " " << c;
      }
}

TEST_F(ModelTest, TheTorchScriptRuntimeFollowsTheSameRecipe) {
  test::TempDir dir;
  test::writeTinyNormalModel(dir / "normals.pt");  // returns x * 0.5 + 0.5, half size
  ModelRecipe r = readModelRecipe(dir / "normals.pt");
  r.inputSize = {32, 32};
  r.fit = ModelFit::Letterbox;
  const Image frame = gradientFrame(48, 30);
  const Image torch = LearnedModel(dir / "normals.pt", r).rawOutput(frame);
  // The mean and std of 0.5 undone by the model's own * 0.5 + 0.5: the frame again, as through
  // the ONNX identity.
  r.mean = {0, 0, 0}, r.std = {1, 1, 1};
  const Image onnxRaw = LearnedModel(onnx("normals.onnx"), r).rawOutput(frame);
  float worst = 0;
  for (size_t p = 0; p < torch.pixels.size(); ++p)
    worst = std::max(worst, std::abs(torch.pixels[p] - onnxRaw.pixels[p]));
  EXPECT_LT(worst, 1e-4f);
}

// A parser's labels become the garment masks and the holdouts, through either runtime.
TEST_F(ModelTest, AParsersLabelsBecomeMasksAndHoldouts) {
  test::TempDir dir;
  test::writeTinyParser(dir / "parser.pt", 64, 48);  // its recipe parser.json fits both
  fs::copy_file(onnx("parser.onnx"), dir / "parser.onnx");
  for (const char* model : {"parser.pt", "parser.onnx"}) {
    const fs::path clip = paintedClip(dir / (std::string(model) + "-clip"), 2, 64, 48, shirtAndArm);
    const fs::path file = dir / model;
    EstimateSettings s;
    s.parsing = file.string();
    s.garment = {"upper-clothes"};
    s.holdout = {"arms", "hair"};
    const EstimateReport report = runEstimate(Clip::open(clip), s, nullptr);
    EXPECT_EQ(report.layers, (std::vector<std::string>{"masks", "holdout"}));
    const Clip c = Clip::open(clip);
    ASSERT_EQ(c.layerCount(ClipLayer::Mask), 2);
    ASSERT_EQ(c.layerCount(ClipLayer::Holdout), 2);
    int wrong = 0;
    for (int t = 0; t < 2; ++t) {
      const Image mask = c.mask(t), holdout = c.holdout(t);
      for (int y = 0; y < 48; ++y)
        for (int x = 0; x < 64; ++x) {
          wrong += (mask.at(x, y) >= 0.5f) != inGarment(x, y);
          wrong += (holdout.at(x, y) >= 0.5f) != inHoldout(x, y);
        }
    }
    EXPECT_EQ(wrong, 0) << model;
  }
}

TEST_F(ModelTest, EstimatedNormalsAndMasksAreWhatTheFitAndInfoAccept) {
  test::TempDir dir;
  const fs::path clip = paintedClip(dir.path(), 3, 64, 48, shirtAndArm);
  fs::copy_file(onnx("normals.onnx"), dir / "normals.onnx");
  fs::copy_file(onnx("parser.onnx"), dir / "parser.onnx");
  writeTextAtomically(
      dir / "normals.json",
      R"({"output": "normals", "input_size": [64, 48], "normals": {"range": "unit"}})");
  writeTextAtomically(dir / "parser.json", R"({"output": "parsing", "input_size": [64, 48]})");
  EstimateSettings s;
  s.normals = (dir / "normals.onnx").string();
  s.parsing = (dir / "parser.onnx").string();
  s.garment = {"upper-clothes", "left-arm"};
  const EstimateReport report = runEstimate(Clip::open(clip), s, nullptr);
  EXPECT_EQ(report.layers, (std::vector<std::string>{"normals", "masks"}));
  const Clip c = Clip::open(clip);
  EXPECT_TRUE(inspectClip(c, *ColorConfig::builtIn()).ok());
  const std::string first = frameFileName(c.frameNumber(0), ".exr"),
                    last = frameFileName(c.frameNumber(2), ".exr");
  EXPECT_EQ(readColorLabel(c.layerDirectory(ClipLayer::Normals) / first).colorSpace, "Raw");
  // The red garment's stored colour (0.9, 0.05, 0.05) decoded as 2c - 1 and made unit.
  const Image n = c.normals(0);
  const float x = 0.8f, y = -0.9f, len = std::sqrt(x * x + 2 * y * y);
  EXPECT_NEAR(n.at(20, 20, 0), x / len, 0.02f);
  FitSettings fit = FitSettings::named("preview");
  fit.iterations = 10;
  runFit(c, fit, dir / "fit", false, nullptr);
  EXPECT_TRUE(fs::exists(dir / "fit/uv" / last));
  RenderSettings render;
  render.texture.file = (fs::path(WEFT_DEFAULT_CLIP) / "../../textures/checks.png").string();
  render.output = (dir / "out/f.####.png").string();
  runRender(c, *ColorConfig::builtIn(), dir / "fit/uv", render, dir / "fit/cache", nullptr);
  EXPECT_TRUE(fs::exists(dir / "out/f.1003.png"));

  // With an asset folder (a project's), the layers go there and the clip folder is left alone.
  const fs::path assets = dir / "assets";
  s.normals.clear();
  s.garment = {"upper-clothes"};
  runEstimate(Clip::open(clip, assets), s, nullptr);
  EXPECT_TRUE(fs::exists(assets / "masks" / frameFileName(c.frameNumber(0), ".png")));
  int armInClipMask = 0;
  const Image clipMask = Clip::open(clip).mask(0);
  for (int x = 16; x < 48; ++x) armInClipMask += clipMask.at(x, 30) >= 0.5f;
  EXPECT_EQ(armInClipMask, 32);  // still the first estimate's garment, arm included
}

TEST_F(ModelTest, BrokenOrMismatchedModelsAreRefusedByName) {
  test::TempDir dir;
  test::expectError([&] { LearnedModel(onnx("broken.onnx"), ModelRecipe{}); }, "broken.onnx");
  test::expectError([&] { LearnedModel(dir / "missing.onnx", ModelRecipe{}); }, "missing.onnx");
  const Image frame = gradientFrame(32, 32);
  ModelRecipe normals = identityRecipe(ModelFit::Resize);
  test::expectError([&] { LearnedModel(onnx("parser.onnx"), normals).rawOutput(frame); },
                    "returned 20 channels; a normals model returns 3");
  ModelRecipe atr;
  atr.output = ModelOutput::Parsing;
  atr.inputSize = {32, 32};
  atr.labelSet = "atr";
  test::expectError([&] { LearnedModel(onnx("parser.onnx"), atr).rawOutput(frame); },
                    "its recipe's label set has 18");
  writeTextAtomically(dir / "m.json", R"({"output": "normals", "input_size": [0, 10]})");
  test::expectError([&] { readModelRecipe(dir / "m.onnx"); }, "input_size must be positive");
  writeTextAtomically(dir / "m.json", R"({"output": "normal"})");
  test::expectError([&] { readModelRecipe(dir / "m.onnx"); }, "m.json");
  test::expectError([&] { readModelRecipe(dir / "none.onnx"); }, "none.json");
  const fs::path clip = paintedClip(dir.path(), 1, 64, 48, shirtAndArm);
  fs::copy_file(onnx("parser.onnx"), dir / "parser.onnx");
  writeTextAtomically(dir / "parser.json", R"({"output": "parsing", "input_size": [64, 48]})");
  EstimateSettings s;
  s.parsing = (dir / "parser.onnx").string();
  s.garment = {"shirt"};
  test::expectError([&] { runEstimate(Clip::open(clip), s, nullptr); },
                    "label 'shirt' is not in the labels of model");
  s.garment = {};
  s.normals = s.parsing;
  s.parsing = "";
  test::expectError([&] { runEstimate(Clip::open(clip), s, nullptr); },
                    "makes parsing, not normals");
}

TEST_F(ModelTest, AddingAModelChecksItAndInstallsItWithItsRecipe) {
  test::TempDir dir;
  ::setenv("WEFT_MODELS", (dir / "models").c_str(), 1);
  writeTextAtomically(dir / "abc.txt", "abc");
  EXPECT_EQ(sha256Of(dir / "abc.txt"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  writeTextAtomically(dir / "recipe.json", R"({"output": "matte", "input_size": [16, 16]})");
  const ModelCheck check = addModel(onnx("matte.onnx"), "standin-matte", dir / "recipe.json");
  EXPECT_EQ(check.sha256, sha256Of(onnx("matte.onnx")));
  const InstalledModel found = findModel("standin-matte");
  EXPECT_EQ(found.recipe.output, ModelOutput::Matte);
  EXPECT_TRUE(fs::exists(dir / "models/standin-matte.onnx"));
  ASSERT_EQ(installedModels().size(), 1u);
  // Refused: a file that is no model, a model its recipe does not fit, an unknown model without
  // a recipe, a name that is not a plain word.
  test::expectError([&] { addModel(onnx("broken.onnx"), "x", dir / "recipe.json"); },
                    "broken.onnx");
  writeTextAtomically(dir / "normals-recipe.json",
                      R"({"output": "normals", "input_size": [8, 8]})");
  test::expectError([&] { addModel(onnx("parser.onnx"), "x", dir / "normals-recipe.json"); },
                    "returned 20 channels");
  test::expectError([&] { addModel(onnx("matte.onnx"), "x"); }, "needs its recipe");
  test::expectError([&] { addModel(onnx("matte.onnx"), "../x", dir / "recipe.json"); },
                    "plain word");
  EXPECT_EQ(installedModels().size(), 1u);
  test::expectError([&] { findModel("not-there"); }, "weft-cli models add");
  ::unsetenv("WEFT_MODELS");
}

// Does OpenCV 4.6's DNN module run what ViT and DPT models are made of? Each operator graph is run
// against numpy's answer; the ones that do not run are the measured answer (docs/models.md).
TEST_F(ModelTest, OpenCvDnnRunsTheOperatorsOfViTAndDptModels) {
  std::ifstream listing(onnx("probes.txt"));
  std::map<std::string, std::string> results;
  std::string line;
  while (std::getline(listing, line)) {
    std::istringstream fields(line);
    std::string name, in, out;
    fields >> name >> in >> out;
    auto shape = [](const std::string& text) {
      std::vector<int> dims;
      std::stringstream list(text);
      for (std::string d; std::getline(list, d, ',');) dims.push_back(std::stoi(d));
      return dims;
    };
    auto read = [](const fs::path& file, size_t count) {
      std::vector<float> values(count);
      std::ifstream f(file, std::ios::binary);
      f.read(reinterpret_cast<char*>(values.data()), std::streamsize(count * sizeof(float)));
      return values;
    };
    const std::vector<int> inShape = shape(in), outShape = shape(out);
    size_t inCount = 1, outCount = 1;
    for (int d : inShape) inCount *= size_t(d);
    for (int d : outShape) outCount *= size_t(d);
    std::vector<float> input = read(onnx("probe-" + name + ".in"), inCount);
    const std::vector<float> expected = read(onnx("probe-" + name + ".out"), outCount);
    try {
      cv::dnn::Net net = cv::dnn::readNetFromONNX(onnx("probe-" + name + ".onnx").string());
      net.setInput(cv::Mat(int(inShape.size()), inShape.data(), CV_32F, input.data()));
      const cv::Mat result = net.forward();
      float worst = result.total() == outCount ? 0.0f : 1e9f;
      for (size_t i = 0; i < outCount && result.total() == outCount; ++i)
        worst = std::max(worst, std::abs(result.ptr<float>()[i] - expected[i]));
      results[name] = worst < 1e-3f ? "runs" : "wrong (" + std::to_string(worst) + ")";
    } catch (const cv::Exception& e) {
      results[name] = "fails: " + e.msg.substr(0, 120);
    }
  }
  for (const auto& [name, result] : results)
    std::printf("  %-22s %s\n", name.c_str(), result.c_str());
  ASSERT_EQ(results.size(), 13u);
  // What docs/models.md reports: the single operators run, but layer normalisation over tokens
  // does not (in any of the forms exporters write), and a whole attention block and the tanh GELU
  // come out wrong. A change here is news for the docs.
  for (const char* runs :
       {"gelu-erf", "matmul-constant", "matmul-computed", "softmax-last-axis",
        "pow-3-negative-base", "tokens-to-map", "resize-bilinear", "conv-transpose"})
    EXPECT_EQ(results[runs], "runs") << runs;
  for (const char* fails :
       {"layernorm-op17", "layernorm-decomposed", "layernorm-axis-2", "attention", "gelu-tanh"})
    EXPECT_NE(results[fails], "runs") << fails;
}

namespace {
Image quadrant(const Image& frame, int qx, int qy) {
  const int w = frame.width / 2, h = frame.height / 2;
  Image q = Image::make(w, h, 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) q.at(x, y, c) = frame.at(qx * w + x, qy * h + y, c);
  return q;
}
}  // namespace

// With a real DAViD normal model at hand (WEFT_REAL_MODELS names its folder), the DAViD video's
// RGB panel through it must match the normal panel DAViD's authors published beside it (their
// model's output, H.264-compressed) over the lilac shirt: mean angle under 10 degrees.
TEST(RealModels, DavidNormalsMatchThePanelItsAuthorsPublished) {
  const char* folder = std::getenv("WEFT_REAL_MODELS");
  if (!folder)
    GTEST_SKIP() << "set WEFT_REAL_MODELS to a folder holding DAViD's normal-model-*.onnx (or its "
                    "TorchScript form, .pt)";
  const KnownModel* david = nullptr;
  for (const KnownModel& k : knownModels())
    if (k.name == "david-normals") david = &k;
  ASSERT_TRUE(david);
  VideoReader video(fs::path(WEFT_SHARED_DATA) / "real/david/7774623-hd_720_1280_30fps.mp4");
  const Image frame = video.frame(0);
  const Image rgb = quadrant(frame, 0, 0), green = quadrant(frame, 1, 0),
              published = quadrant(frame, 1, 1);
  const Image person = maskFromScreen(green, "green");
  int tried = 0;
  for (const auto& entry : fs::directory_iterator(folder)) {
    const fs::path file = entry.path();
    if (file.filename().string().rfind("normal-model", 0) != 0) continue;
    ++tried;
    Image estimated;
    try {
      estimated = LearnedModel(file, david->recipe).rawOutput(rgb);
    } catch (const Error& e) {
      ADD_FAILURE() << file << ": " << e.what();
      continue;
    }
    // The panel's colours are (n + 1) / 2 with axes of its own: the best of the eight flips.
    double best = 180;
    std::string bestFlips;
    for (int flips = 0; flips < 8; ++flips) {
      double sum = 0;
      int n = 0;
      for (int y = 0; y < rgb.height; ++y)
        for (int x = 0; x < rgb.width; ++x) {
          const float* c = &rgb.pixels[rgb.index(x, y)];
          const bool lilac = c[2] > c[1] + 0.05f && c[0] > c[1];  // the shirt's colour
          if (person.at(x, y) < 0.5f || !lilac || y > rgb.height * 3 / 4) continue;
          double a[3], b[3], la = 0, lb = 0, dot = 0;
          for (int k = 0; k < 3; ++k) {
            a[k] = estimated.at(x, y, k);
            b[k] = (2.0 * published.at(x, y, k) - 1) * ((flips >> k) & 1 ? -1 : 1);
            la += a[k] * a[k], lb += b[k] * b[k], dot += a[k] * b[k];
          }
          if (la <= 0 || lb <= 0) continue;
          sum += std::acos(std::clamp(dot / std::sqrt(la * lb), -1.0, 1.0)) * 180 / M_PI;
          ++n;
        }
      ASSERT_GT(n, 1000);
      if (sum / n < best) best = sum / n, bestFlips = std::to_string(flips);
    }
    std::printf("%s: mean angle %.1f degrees over the shirt (panel axes flipped %s)\n",
                file.filename().c_str(), best, bestFlips.c_str());
    EXPECT_LT(best, 10.0) << file;
  }
  EXPECT_GT(tried, 0) << "no normal-model-* file in " << folder;
}
