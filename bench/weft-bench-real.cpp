// weft-bench-real: the real-photo check. Imports real samples of ../shared/data/real into clips the
// way an artist would with weft-cli (import, mask, normals with the convention the check found),
// fits them, scores them against their own inputs (geometric error against the normals; temporal
// error along DIS flow for the video), re-textures one frame with the bundled stripes and checks,
// writes the stills into docs/images/ and the table into docs/benchmarks.md.
//
// usage: weft-bench-real [--data DIR] [--docs DIR] [--work DIR] [--iters N] [--commit HASH]
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "BenchReport.h"
#include "CommandTable.h"
#include "clip/Clip.h"
#include "color/ColorConfig.h"
#include "common/Error.h"
#include "common/LargeBuffers.h"
#include "eval/Evaluator.h"
#include "ingest/Import.h"
#include "ingest/MaskJob.h"
#include "ingest/MaskMatrix.h"
#include "ingest/Normals.h"
#include "io/ImageIO.h"
#include "prepare/DensePoseProxy.h"
#include "retexture/RenderJob.h"
#include "uvfit/FitJob.h"
#include "uvfit/FitSettings.h"
#include "uvfit/MotionHoldout.h"

namespace fs = std::filesystem;
using namespace weft;

namespace {

struct Sample {
  std::string name, proxyName, notes;
  fs::path clip;
  int stillFrame = 0;
  double cmPerRepeat = 25;
};

void printWarnings(const ImportReport& r) {
  for (const auto& w : r.warnings) std::printf("  warning: %s\n", w.c_str());
}

// HDNet's TikTok photo: image, person mask, DensePose; its results figure's third panel is
// HDNet's normal map, whose x points left (the check says so; see docs/ingest.md).
Sample importHdnet(const fs::path& data, const fs::path& work) {
  const fs::path dir = data / "hdnet_tiktok", clip = work / "hdnet";
  fs::remove_all(clip);
  runImport(dir / "0043_img.png", clip, {}, *ColorConfig::builtIn(), nullptr);
  ImportSettings masks;
  masks.layer = ImportLayer::Masks;
  runImport(dir / "0043_mask.png", clip, masks, *ColorConfig::builtIn(), nullptr);
  ImportSettings dp;
  dp.layer = ImportLayer::DensePose;
  runImport(dir / "0043_dp.png", clip, dp, *ColorConfig::builtIn(), nullptr);
  // The top: the person's torso and arms by DensePose, its edge refined by GrabCut.
  MaskSettings top;
  top.parts = {"torso", "upper-arms", "lower-arms"};
  top.intersect = true;
  top.cleanup.largestOnly = true;
  runMaskEdit(Clip::open(clip), top, nullptr);
  MaskSettings refine;
  refine.grabCut = {0, 0, 256, 256};
  runMaskEdit(Clip::open(clip), refine, nullptr);
  ImportSettings normals;
  normals.layer = ImportLayer::Normals;
  normals.crop = {512, 0, 256, 256};
  std::printf("hdnet normals as stored:\n");
  printWarnings(
      runImport(dir / "0043_results.png", clip, normals, *ColorConfig::builtIn(), nullptr));
  normals.normals.flipX = true;
  std::printf("hdnet normals with --flip-x:\n");
  printWarnings(
      runImport(dir / "0043_results.png", clip, normals, *ColorConfig::builtIn(), nullptr));
  return {
      "hdnet_tiktok/0043 (photo, 256 px)",
      "DensePose proxy",
      "person mask and DensePose torso + arms, GrabCut-refined; HDNet normal panel with x flipped",
      clip,
      0,
      25};
}

// DAViD's results video: a 2x2 grid per frame (RGB, foreground on green, depth, normals).
Sample importDavid(const fs::path& data, const fs::path& work) {
  const fs::path video = data / "david/7774623-hd_720_1280_30fps.mp4", clip = work / "david";
  fs::remove_all(clip);
  ImportSettings s;
  s.start = 0, s.end = 47, s.step = 2;  // 24 frames at 15 fps
  s.crop = {0, 0, 540, 960};
  s.maxSize = 384;
  runImport(video, clip, s, *ColorConfig::builtIn(), nullptr);
  s.layer = ImportLayer::Masks;
  s.maxSize = 0;
  s.crop = {540, 0, 540, 960};
  s.screen = "green";
  runImport(video, clip, s, *ColorConfig::builtIn(), nullptr);
  // The T-shirt: GrabCut below the collar, cut by the person matte.
  MaskSettings shirt;
  shirt.grabCut = {0, 250, 216, 134};
  shirt.intersect = true;
  shirt.cleanup.largestOnly = true;
  shirt.cleanup.fillHoles = true;
  runMaskEdit(Clip::open(clip), shirt, nullptr);
  s.layer = ImportLayer::Normals;
  s.screen.clear();
  s.crop = {540, 960, 540, 960};
  std::printf("david normals as stored:\n");
  printWarnings(runImport(video, clip, s, *ColorConfig::builtIn(), nullptr));
  return {"DAViD 7774623 (video, 24 frames, 216x384)",
          "identity",
          "RGB panel, matte from the green panel, GrabCut below the collar; DAViD normal panel as "
          "stored",
          clip,
          10,
          20};
}

// TemporalUV's dress photo (720x940, background removed): no normals, so flat ones (Weft's
// fallback, docs/ingest.md). The dress: GrabCut in its box, bare skin by DensePose as sure
// background, cut by the photo's alpha matte.
Sample importTemporalUv(const fs::path& data, const fs::path& work) {
  const fs::path dir = data / "temporaluv/1.setup_densepose", clip = work / "temporaluv";
  fs::remove_all(clip);
  runImport(dir / "img.png", clip, {}, *ColorConfig::builtIn(), nullptr);
  ImportSettings layer;
  layer.layer = ImportLayer::Masks;
  runImport(dir / "img.png", clip, layer, *ColorConfig::builtIn(), nullptr);
  layer.layer = ImportLayer::DensePose;
  runImport(dir / "IUV_raw.png", clip, layer, *ColorConfig::builtIn(), nullptr);
  MaskSettings dress;
  dress.grabCut = {260, 150, 215, 450};
  dress.intersect = true;
  dress.excludeParts = {"head", "upper-arms", "lower-arms", "hands", "lower-legs", "feet"};
  dress.cleanup.largestOnly = true;
  dress.cleanup.fillHoles = true;
  runMaskEdit(Clip::open(clip), dress, nullptr);
  writeFlatNormals(Clip::open(clip));
  return {"temporaluv dress (photo, 720x940)",
          "DensePose proxy",
          "alpha matte, GrabCut in the dress's box with DensePose's head, arms, hands, lower legs "
          "and feet as sure "
          "background; flat normals",
          clip,
          0,
          20};
}

// DensePose's street photo: the man in the blue shirt (140x290 px of the 1116x600 frame).
Sample importDensePoseStreet(const fs::path& data, const fs::path& work) {
  const fs::path dir = data / "densepose", clip = work / "densepose";
  fs::remove_all(clip);
  ImportSettings layer;
  layer.crop = {160, 170, 140, 290};
  runImport(dir / "demo_im.jpg", clip, layer, *ColorConfig::builtIn(), nullptr);
  layer.layer = ImportLayer::DensePose;
  runImport(dir / "demo_im_IUV.png", clip, layer, *ColorConfig::builtIn(), nullptr);
  MaskSettings shirt;
  shirt.parts = {"torso", "upper-arms", "lower-arms"};
  shirt.cleanup.largestOnly = true;
  runMaskEdit(Clip::open(clip), shirt, nullptr);
  MaskSettings refine;
  refine.grabCut = {0, 0, 140, 290};
  refine.excludeParts = {"head", "hands"};
  runMaskEdit(Clip::open(clip), refine, nullptr);
  writeFlatNormals(Clip::open(clip));
  return {"densepose street (photo, 140x290 crop)",
          "DensePose proxy",
          "crop around one person, DensePose torso + arms, GrabCut-refined with head and hands as "
          "sure background; "
          "flat normals",
          clip,
          0,
          15};
}

// SCHP's photo (2000x1333, shown at 800 px): the coat from the LIP label map; no DensePose and no
// normals, so the baseline is the identity map, which flat normals call exact.
Sample importSchp(const fs::path& data, const fs::path& work) {
  const fs::path dir = data / "schp", clip = work / "schp";
  fs::remove_all(clip);
  ImportSettings frames;
  frames.maxSize = 800;
  runImport(dir / "demo.jpg", clip, frames, *ColorConfig::builtIn(), nullptr);
  ImportSettings coat;
  coat.layer = ImportLayer::Masks;
  coat.labels = {"coat"};
  coat.cleanup.largestOnly = true;
  runImport(dir / "demo_lip.png", clip, coat, *ColorConfig::builtIn(), nullptr);
  writeFlatNormals(Clip::open(clip));
  return {"schp coat (photo, 800x533)", "identity", "LIP label 'coat'; flat normals", clip, 0, 30};
}

Image still(const fs::path& file) {
  Image image = readImage(file);
  if (image.channels > 3) {
    Image rgb = Image::make(image.width, image.height, 3);
    for (size_t p = 0; p < rgb.pixels.size() / 3; ++p)
      for (int c = 0; c < 3; ++c) rgb.pixels[3 * p + c] = image.pixels[p * image.channels + c];
    image = rgb;
  }
  return image;
}

// Side by side with a 4 px gap.
Image sideBySide(const std::vector<Image>& images) {
  int w = 0;
  for (const Image& i : images) w += i.width + 4;
  Image out = Image::make(w - 4, images[0].height, 3, 1.0f);
  int x0 = 0;
  for (const Image& i : images) {
    for (int y = 0; y < i.height; ++y)
      for (int x = 0; x < i.width; ++x)
        for (int c = 0; c < 3; ++c) out.at(x0 + x, y, c) = i.at(x, y, c);
    x0 += i.width + 4;
  }
  return out;
}

// Frame `frame` of the clip re-textured with a bundled texture through the fit in `result`.
Image retexturedStill(const Clip& clip, const fs::path& result, const std::string& texture,
                      double cmPerRepeat, int frame, const fs::path& work) {
  RenderSettings render;
  render.texture.file = (fs::path(WEFT_RESOURCES) / "textures" / (texture + ".png")).string();
  render.texture.cmPerRepeat = cmPerRepeat;
  render.firstFrame = render.lastFrame = frame;
  const std::string stem = result.filename().string() + "-" + texture;
  render.output = (work / (stem + ".#.png")).string();
  render.sequenceStart = 0;
  runRender(clip, *ColorConfig::builtIn(), result / "uv", render, result / "cache", nullptr);
  return still(work / (stem + ".0.png"));
}

// A fit of a clip with the preset's robust L_tmp or with plain least squares on the flow links (a
// threshold no link reaches), scored against the clip's own inputs.
EvalReport fitWithLinks(const Clip& clip, const std::string& preset, int iters,
                        const fs::path& result, bool robust) {
  FitSettings settings = FitSettings::named(preset);
  settings.threads = 1;
  if (preset == "default") settings.iterations = iters;
  if (!robust) settings.tmpRobustPx = 1e6;
  fs::remove_all(result);
  runFit(clip, settings, result, false, nullptr);
  return evaluateAgainstInputs(readUvMaps(result / "uv", clip), clip, "fit", nullptr);
}

// A forearm with its hand painted over the middle half of the clip's frames, raised from below the
// frame and sweeping across the garment's middle, as a normal estimator would see it too (a
// cylinder's normals); the arm's pixels go to gt/holdout/, the clip's own holdout stays empty.
void paintArm(const fs::path& folder) {
  const Clip clip = Clip::open(folder);
  const int n = clip.frameCount(), first = n / 4, last = n - n / 4 - 1;
  const cv::Rect box = cv::boundingRect(maskMatrix(clip.mask(n / 2)));
  const float radius = 0.07f * box.width, handRadius = 1.4f * radius;
  const cv::Point2f elbow(box.x + 0.35f * box.width, clip.height() + 2 * radius);
  const std::array<float, 3> skin{0.80f, 0.62f, 0.52f}, light{-0.3f, -0.5f, 0.81f};
  const std::array<float, 3> sign = clip.settings().normals.toImageFrame();
  fs::create_directories(folder / "gt/holdout");
  for (int t = 0; t < n; ++t) {
    Image frame = clip.frame(t), normals = clip.normals(t);
    Image holdout = Image::make(clip.width(), clip.height(), 1);
    holdout.storedType = PixelType::UInt8;
    if (t >= first && t <= last) {
      const float s = last > first ? float(t - first) / (last - first) : 0.5f;
      const cv::Point2f hand(box.x + (0.2f + 0.6f * s) * box.width, box.y + 0.5f * box.height);
      for (int y = 0; y < clip.height(); ++y)
        for (int x = 0; x < clip.width(); ++x) {
          // The nearest point of the forearm's axis, or the hand's centre, and the radius there.
          const cv::Point2f p(x + 0.5f, y + 0.5f), axis = hand - elbow;
          const float along = std::clamp((p - elbow).dot(axis) / axis.dot(axis), 0.0f, 1.0f);
          cv::Point2f centre = elbow + along * axis;
          float r = radius;
          if (cv::norm(p - hand) < handRadius) centre = hand, r = handRadius;
          const cv::Point2f offset = (p - centre) / r;
          const float across = offset.dot(offset);
          if (across >= 1) continue;
          const std::array<float, 3> normal{offset.x, offset.y, std::sqrt(1 - across)};
          const float shade =
              0.35f + 0.65f * std::max(0.0f, normal[0] * light[0] + normal[1] * light[1] +
                                                 normal[2] * light[2]);
          for (int c = 0; c < 3; ++c) {
            frame.at(x, y, c) = skin[c] * shade;
            normals.at(x, y, c) = normal[c] * sign[c];
          }
          holdout.at(x, y) = 1;
        }
    }
    writeImage(clip.framePath(t), frame, PixelType::UInt8);
    const fs::path normalFile = clip.layerPath(ClipLayer::Normals, t);
    fs::remove(normalFile);
    writeImage(normalFile.parent_path() / frameFileName(clip.frameNumber(t), ".exr"), normals,
               PixelType::Float);
    writeImage(folder / "gt/holdout" / frameFileName(clip.frameNumber(t), ".png"), holdout);
  }
}

// The frame with the holdout from motion tinted red and the true arm's outline in blue.
Image holdoutStill(const Clip& clip, int t) {
  Image image = still(clip.framePath(t));
  const Image found = clip.holdout(t);
  const cv::Mat truth = maskMatrix(
      readImage(clip.folder() / "gt/holdout" / frameFileName(clip.frameNumber(t), ".png")));
  const cv::Mat edge = cv::abs(signedEdgeDistance(truth)) < 1;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      if (found.at(x, y) >= 0.5f) {
        image.at(x, y, 0) = 0.5f + 0.5f * image.at(x, y, 0);
        image.at(x, y, 1) *= 0.5f, image.at(x, y, 2) *= 0.5f;
      }
      if (edge.at<uint8_t>(y, x))
        image.at(x, y, 0) = 0, image.at(x, y, 1) = 0.3f, image.at(x, y, 2) = 1;
    }
  return image;
}

}  // namespace

int main(int argc, char** argv) {
  reuseLargeBuffers();  // as weft-cli does
  const weft::cli::Arguments args = weft::cli::parseOrExit(
      argc, argv,
      {"weft-bench-real",
       {"weft-bench-real [OPTIONS]"},
       "The fit on the real photos and video in the shared data, scored against their own inputs.",
       {{"data", "DIR", "the real samples (default ../shared/data/real)"},
        {"docs", "DIR", "where benchmarks.md is (default docs)"},
        {"work", "DIR", "clips and results (default /tmp/weft-bench-real)"},
        {"iters", "N", "fit steps (default 600)"},
        {"commit", "ID", "the commit the table is for"}},
       nullptr});
  const fs::path data = args.value("data", "../shared/data/real"),
                 docs = args.value("docs", "docs"),
                 work = args.value("work", "/tmp/weft-bench-real");
  const std::string commit = args.value("commit", "unknown");
  const int iters = static_cast<int>(args.number("iters", 600));
  try {
    fs::create_directories(work);
    const auto colors = ColorConfig::builtIn();
    const std::vector<Sample> samples{importHdnet(data, work), importDavid(data, work),
                                      importTemporalUv(data, work),
                                      importDensePoseStreet(data, work), importSchp(data, work)};
    std::ostringstream table, robustTable;
    char row[600];
    for (const Sample& sample : samples) {
      const Clip clip = Clip::open(sample.clip);
      FitSettings settings = FitSettings::named("default");
      settings.iterations = iters;
      const fs::path result = work / (sample.clip.filename().string() + "-fit");
      fs::remove_all(result);
      const auto start = std::chrono::steady_clock::now();
      runFit(clip, settings, result, false, nullptr);
      const double seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      const EvalReport fit =
          evaluateAgainstInputs(readUvMaps(result / "uv", clip), clip, "fit", nullptr);
      const std::vector<UvMap> baseline = clip.layerCount(ClipLayer::DensePose) >= clip.frameCount()
                                              ? densePoseProxy(clip)
                                              : identityUvMaps(clip);
      const EvalReport proxy = evaluateAgainstInputs(baseline, clip, sample.proxyName, nullptr);
      // Against flat normals the identity map is exact: no ratio to speak of.
      char ratio[32] = "n/a";
      if (proxy.geometric > 1e-4)
        std::snprintf(ratio, sizeof ratio, "%.2fx", fit.geometric / proxy.geometric);
      std::snprintf(row, sizeof row, "| %s | %s | %.0f | %.4f | %.4f | %s | %.3f | %.3f |\n",
                    sample.name.c_str(), sample.proxyName.c_str(), seconds, fit.geometric,
                    proxy.geometric, ratio, fit.temporalPx, proxy.temporalPx);
      table << row;
      std::fputs(row, stdout);
      // The still: the frame, re-textured with stripes, and with checks.
      std::vector<Image> panels{still(clip.framePath(sample.stillFrame))};
      for (const char* texture : {"stripes", "checks"})
        panels.push_back(
            retexturedStill(clip, result, texture, sample.cmPerRepeat, sample.stillFrame, work));
      const fs::path image = docs / "images" / ("real-" + sample.clip.filename().string() + ".png");
      writeImage(image, sideBySide(panels), PixelType::UInt8);
      std::printf("wrote %s\n", image.c_str());
      // The default's robust fit is the one above.
      const fs::path stem = work / sample.clip.filename();
      const EvalReport plain =
          fitWithLinks(clip, "default", iters, stem.string() + "-plain", false);
      const EvalReport lgRobust =
          fitWithLinks(clip, "local-global", iters, stem.string() + "-lg", true);
      const EvalReport lgPlain =
          fitWithLinks(clip, "local-global", iters, stem.string() + "-lg-plain", false);
      for (const auto& [solver, robust, plainFit] :
           {std::tuple{"default", &fit, &plain}, std::tuple{"local-global", &lgRobust, &lgPlain}}) {
        std::snprintf(row, sizeof row, "| %s | %s | %.4f | %.4f | %.3f | %.3f |\n",
                      sample.name.c_str(), solver, robust->geometric, plainFit->geometric,
                      robust->temporalPx, plainFit->temporalPx);
        robustTable << row;
        std::fputs(row, stdout);
      }
    }

    // An arm painted over the real video: the fit without a holdout, the holdout from motion
    // found from it, and the fit with that holdout.
    const fs::path arm = work / "david-arm";
    fs::remove_all(arm);
    fs::copy(samples[1].clip, arm, fs::copy_options::recursive);
    paintArm(arm);
    const int armStill = Clip::open(arm).frameCount() / 2;
    fitWithLinks(Clip::open(arm), "local-global", iters, work / "david-arm-fit", true);
    const Image withoutHoldout = retexturedStill(Clip::open(arm), work / "david-arm-fit", "checks",
                                                 samples[1].cmPerRepeat, armStill, work);
    runHoldoutFromMotion(Clip::open(arm), work / "david-arm-fit", MotionHoldoutSettings{}, nullptr);
    const Clip armClip = Clip::open(arm);
    fitWithLinks(armClip, "local-global", iters, work / "david-arm-motion-fit", true);
    const double armIou = bench::scoreHoldout(armClip).iou;
    {
      const std::vector<Image> panels{
          holdoutStill(armClip, armStill), withoutHoldout,
          retexturedStill(armClip, work / "david-arm-motion-fit", "checks", samples[1].cmPerRepeat,
                          armStill, work)};
      const fs::path image = docs / "images/real-david-arm.png";
      writeImage(image, sideBySide(panels), PixelType::UInt8);
      std::printf("wrote %s (holdout from motion: IoU %.2f)\n", image.c_str(), armIou);
    }
    std::ostringstream section;
    section << "## Real photos: geometric and temporal error\n\n"
            << "Written by `weft-bench-real` (`scripts/benchmark.sh real`) at commit `" << commit
            << "` on " << bench::machineDescription() << ", one thread, " << iters
            << " steps of the default preset. Real samples have no true UV, so the scores are "
               "those the inputs "
               "allow: L_geo against the sample's own normals and the temporal error (UV pixels) "
               "along DIS flow "
               "with a forward-backward occlusion check; the baseline is the DensePose proxy where "
               "the sample has "
               "DensePose, else the identity map. How each clip was made: ";
    for (const Sample& s : samples) section << s.name << ": " << s.notes << ". ";
    section << "Stills (frame, stripes, checks):";
    for (const Sample& s : samples)
      section << " [" << s.clip.filename().string() << "](images/real-"
              << s.clip.filename().string() << ".png)";
    section << ". Flat normals (the fallback where a sample has none) make L_geo a check of "
               "flatness only: "
               "it says nothing of the cloth's folds.\n\n"
            << "| sample | baseline | fit s | L_geo fit | L_geo baseline | ratio | temporal px fit "
               "| temporal px baseline |\n"
            << "|---|---|---|---|---|---|---|---|\n"
            << table.str()
            << "\nEach solver with its robust `L_tmp` (a truncated quadratic: a link that misses "
               "its map by more than `tmp_robust_px` lets go; the default's "
            << FitSettings{}.tmpRobustPx << " px, local-global's "
            << FitSettings::named("local-global").tmpRobustPx
            << " px) and with plain least squares on the flow links (`tmp_robust_px` 1e6), one "
               "thread, scored the same way; the default at "
            << iters
            << " steps, local-global until it converges. Only the video has flow links, so the "
               "photos' rows are the same fit twice.\n\n"
            << "| sample | solver | L_geo robust | L_geo plain | temporal px robust | temporal px "
               "plain |\n|---|---|---|---|---|---|\n"
            << robustTable.str()
            << "\nAn arm painted over the DAViD video (a forearm and hand with a cylinder's "
               "normals, in "
               "the middle half of the frames, sweeping across the shirt; its pixels in "
               "gt/holdout/, none in the clip's holdout/): fitted by the local/global solver "
               "without a holdout, then `weft-cli mask --holdout-from-motion` from that fit "
               "(mean IoU with the arm within the mask over the arm's frames: "
            << (std::isnan(armIou) ? std::string("-") : std::to_string(armIou).substr(0, 4))
            << "), and fitted again with it. [Still](images/real-david-arm.png), frame " << armStill
            << ": the holdout found (red) and the arm's outline (blue); checks through the fit "
               "without a holdout; checks through the fit with the holdout from motion.\n";
    bench::writeSection(docs / "benchmarks.md", "real", section.str());
    std::printf("wrote %s\n", (docs / "benchmarks.md").c_str());
  } catch (const Error& e) {
    std::fprintf(stderr, "weft-bench-real: %s\n", e.what());
    return 1;
  }
  return 0;
}
