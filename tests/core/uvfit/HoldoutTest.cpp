#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "TempDir.h"
#include "clip/Clip.h"
#include "common/Error.h"
#include "eval/Evaluator.h"
#include "io/FlowIO.h"
#include "io/ImageIO.h"
#include "synth/Developable.h"
#include "uvfit/FitJob.h"
#include "uvfit/MotionHoldout.h"

using namespace weft;
namespace fs = std::filesystem;

namespace {

constexpr int kSize = 96, kFrames = 4;
constexpr float kHandX = 44, kHandY = 50, kHandRadius = 13;

bool onHand(int x, int y) {
  return std::hypot(x + 0.5f - kHandX, y + 0.5f - kHandY) < kHandRadius;
}
bool handFrame(int t) {
  return t == 1 || t == 2;
}
std::string name(int t, const char* extension) {
  char text[32];
  std::snprintf(text, sizeof text, "%06d%s", t, extension);
  return text;
}

// The analytic folds of `clean` with a hand in front of them in frames 1 and 2 in `out`: skin
// coloured, with its motion (6 px to the right) in the flow inside the garment's mask, and as a
// normal estimator would see it (its own normals, tilted 50 degrees) when `handNormals`. gt/holdout
// has the hand and gt/uv leaves it out.
void paintHand(const fs::path& clean, const fs::path& out, bool handNormals) {
  fs::copy(clean, out, fs::copy_options::recursive);
  for (int t = 0; t < kFrames; ++t) {
    Image holdout = Image::make(kSize, kSize, 1);
    holdout.storedType = PixelType::UInt8;
    if (handFrame(t)) {
      Image frame = readImage(out / "frames" / name(t, ".png"));
      Image normals = readImage(out / "normals" / name(t, ".exr"));
      Image uv = readImage(out / "gt/uv" / name(t, ".exr"));
      Image forward = readFlow(out / "flow/fwd" / name(t, ".flo"));
      Image backward = readFlow(out / "flow/bwd" / name(t, ".flo"));
      for (int y = 0; y < kSize; ++y)
        for (int x = 0; x < kSize; ++x) {
          if (!onHand(x, y)) continue;
          holdout.at(x, y) = 1;
          frame.at(x, y, 0) = 0.8f, frame.at(x, y, 1) = 0.6f, frame.at(x, y, 2) = 0.5f;
          if (handNormals)
            normals.at(x, y, 0) = 0.766f, normals.at(x, y, 1) = 0, normals.at(x, y, 2) = 0.643f;
          for (int c = 0; c < uv.channels; ++c) uv.at(x, y, c) = 0;
          forward.at(x, y, 0) = 6, forward.at(x, y, 1) = 0;
          backward.at(x, y, 0) = -6, backward.at(x, y, 1) = 0;
        }
      writeImage(out / "frames" / name(t, ".png"), frame, PixelType::UInt8);
      writeImage(out / "normals" / name(t, ".exr"), normals, PixelType::Float);
      writeImage(out / "gt/uv" / name(t, ".exr"), uv, PixelType::Float);
      writeFlow(out / "flow/fwd" / name(t, ".flo"), forward);
      writeFlow(out / "flow/bwd" / name(t, ".flo"), backward);
    }
    writeImage(out / "gt/holdout" / name(t, ".png"), holdout);
  }
}

// clean: the folds; hand: with the hand; held: with the hand and its holdout in holdout/.
void writeClips(const fs::path& dir) {
  writeDevelopableClip("folds", kFrames, kSize, dir / "clean");
  paintHand(dir / "clean", dir / "hand", true);
  fs::copy(dir / "hand", dir / "held", fs::copy_options::recursive);
  fs::copy(dir / "held/gt/holdout", dir / "held/holdout", fs::copy_options::recursive);
}

FitSettings localGlobal() {
  FitSettings s = FitSettings::named("local-global");
  s.workingSize = kSize;
  return s;
}

double fitError(const fs::path& clipPath, const fs::path& result,
                const FitSettings& settings = localGlobal()) {
  const Clip clip = Clip::open(clipPath);
  runFit(clip, settings, result, false, nullptr);
  return evaluate(readUvMaps(result / "uv", clip), clip, "fit", nullptr).uvErrorCm;
}

}  // namespace

// Under a holdout the metric is the cloth's around it, not the hand's, and no flow link starts
// or ends on it or just beside it.
TEST(HoldoutTest, PreparationCarriesTheClothUnderTheHoldout) {
  test::TempDir dir;
  writeClips(dir.path());
  const PrepareSettings settings = localGlobal().preparation();
  const PreparedClip clean =
      PreparedClip::prepare(Clip::open(dir / "clean"), settings, dir / "cache-clean", nullptr);
  const PreparedClip hand =
      PreparedClip::prepare(Clip::open(dir / "hand"), settings, dir / "cache-hand", nullptr);
  const PreparedClip held =
      PreparedClip::prepare(Clip::open(dir / "held"), settings, dir / "cache-held", nullptr);
  EXPECT_EQ(hand.report.heldOutPixels, 0u);
  EXPECT_GT(held.report.heldOutPixels,
            2 * 0.6 * M_PI * kHandRadius * kHandRadius * clean.crop.scale * clean.crop.scale);
  // Working-grid pixels well inside the hand in frame 1.
  const CropTransform& crop = held.crop;
  double handMetricError = 0, heldMetricError = 0;
  int inside = 0, landing = 0, landingValid = 0, besides = 0, besideValid = 0;
  for (int y = 0; y < crop.size; ++y)
    for (int x = 0; x < crop.size; ++x) {
      const float fx = x / crop.scale + crop.x0, fy = y / crop.scale + crop.y0;
      if (std::hypot(fx - kHandX, fy - kHandY) < kHandRadius - 3) {
        ++inside;
        EXPECT_EQ(held.frames[1].flowValid.at(x, y), 0) << x << "," << y;
        for (int c = 0; c < 3; ++c) {
          const float truth = clean.frames[1].metric.at(x, y, c);
          handMetricError += std::abs(hand.frames[1].metric.at(x, y, c) - truth);
          heldMetricError += std::abs(held.frames[1].metric.at(x, y, c) - truth);
        }
      }
      // The cloth just beside the hand: DIS's flow there is bent by the hand's motion.
      const float beside = std::hypot(fx - kHandX, fy - kHandY) - kHandRadius;
      if (beside > 0.5f / crop.scale && beside < 2 / crop.scale &&
          held.frames[1].mask.at(x, y) > 0) {
        ++besides;
        besideValid += held.frames[1].flowValid.at(x, y) > 0;
      }
      // Frame 0's cloth whose flow lands on the hand in frame 1.
      const int tx = static_cast<int>(std::lround(x + held.frames[0].flow.at(x, y, 0))),
                ty = static_cast<int>(std::lround(y + held.frames[0].flow.at(x, y, 1)));
      if (held.frames[0].mask.at(x, y) > 0 && tx >= 0 && ty >= 0 && tx < crop.size &&
          ty < crop.size && held.frames[1].holdout.at(tx, ty) > 0) {
        ++landing;
        landingValid += held.frames[0].flowValid.at(x, y) > 0;
      }
    }
  ASSERT_GT(inside, 100);
  EXPECT_LT(heldMetricError, 0.25 * handMetricError);
  EXPECT_GT(landing, 100);
  EXPECT_EQ(landingValid, 0);
  EXPECT_GT(besides, 30);
  EXPECT_EQ(besideValid, 0);
}

// The fit: with the holdout, the map of the cloth that shows is as good as without the hand;
// without it, the hand's normals and motion bend the map around it.
TEST(HoldoutTest, TheFitWithTheHoldoutIsTheFitWithoutTheHand) {
  test::TempDir dir;
  writeClips(dir.path());
  const double clean = fitError(dir / "clean", dir / "fit-clean");
  const double hand = fitError(dir / "hand", dir / "fit-hand");
  const double held = fitError(dir / "held", dir / "fit-held");
  EXPECT_LT(held, 1.3 * clean + 0.02) << "clean " << clean << ", hand " << hand;
  EXPECT_GT(hand, 2 * held) << "clean " << clean << ", held " << held;
}

// A hand that only moves (its normals the cloth's) and has no holdout: the links on it miss the
// cloth's map by its 6 px a frame and let go, so its flow drags the cloth far less than plain
// least squares on every link would let it.
TEST(HoldoutTest, LinksThatMissByFarLetGo) {
  test::TempDir dir;
  writeDevelopableClip("folds", kFrames, kSize, dir / "clean");
  paintHand(dir / "clean", dir / "moving", false);
  FitSettings plain = localGlobal();
  plain.tmpRobustPx = 1e6;
  const double robust = fitError(dir / "moving", dir / "fit-robust");
  const double dragged = fitError(dir / "moving", dir / "fit-plain", plain);
  EXPECT_LT(robust, 0.8 * dragged) << "robust " << robust << ", plain " << dragged;
}

// The hand moves unlike the fitted cloth and has its own colour, so the holdout from motion finds
// it from the fit of the clip without one, and little else; a folder that is not a fit result is
// refused by name.
TEST(HoldoutTest, TheHoldoutFromMotionFindsTheHand) {
  test::TempDir dir;
  writeClips(dir.path());
  const Clip clip = Clip::open(dir / "hand");
  runFit(clip, localGlobal(), dir / "fit-hand", false, nullptr);
  runHoldoutFromMotion(clip, dir / "fit-hand", MotionHoldoutSettings{}, nullptr);
  const Clip found = Clip::open(dir / "hand");
  ASSERT_EQ(found.layerCount(ClipLayer::Holdout), kFrames);
  for (int t = 0; t < kFrames; ++t) {
    const Image holdout = found.holdout(t);
    int both = 0, either = 0, elsewhere = 0;
    for (int y = 0; y < kSize; ++y)
      for (int x = 0; x < kSize; ++x) {
        const bool truth = handFrame(t) && onHand(x, y), held = holdout.at(x, y) >= 0.5f;
        // The hand's rim mixes its colour with the cloth's: farther out is a mistake.
        const bool beyondRim =
            !handFrame(t) || std::hypot(x + 0.5f - kHandX, y + 0.5f - kHandY) > kHandRadius + 3;
        both += truth && held, either += truth || held, elsewhere += held && beyondRim;
      }
    if (handFrame(t)) {
      EXPECT_GT(double(both) / either, 0.6) << "frame " << t;
    }
    EXPECT_LT(elsewhere, 0.1 * M_PI * kHandRadius * kHandRadius) << "frame " << t;
  }
  try {
    runHoldoutFromMotion(clip, dir / "clean", MotionHoldoutSettings{}, nullptr);
    FAIL() << "a clip folder was taken for a fit result";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("not a fit result"), std::string::npos) << e.what();
  }
}
