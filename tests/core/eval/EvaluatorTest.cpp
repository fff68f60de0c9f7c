#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "SynthClip.h"
#include "TempDir.h"
#include "clip/Clip.h"
#include "common/Error.h"
#include "eval/Evaluator.h"
#include "eval/Procrustes.h"
#include "prepare/DensePoseProxy.h"
#include "prepare/SurfaceMetric.h"

using namespace weft;

namespace {

// One small skirt clip for all tests of this file.
class EvaluatorTest : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::TempDir;
    test::makeSynthClip(dir_->path(), "skirt", 3, 128, 5);
    clip_ = new Clip(Clip::open(dir_->path()));
    truth_ = new std::vector<UvMap>(readUvMaps(dir_->path() / "gt/uv", *clip_));
  }
  static void TearDownTestSuite() {
    delete truth_;
    delete clip_;
    delete dir_;
  }

  // Applies q = s R p + t (R a rotation by `angle`, reflected when asked) to every map.
  static std::vector<UvMap> transformed(std::vector<UvMap> maps, double s, double angle,
                                        bool reflect, double tx, double ty) {
    for (auto& m : maps)
      for (size_t p = 0; p < static_cast<size_t>(m.width) * m.height; ++p) {
        const double u = m.pixels[4 * p], v = reflect ? -m.pixels[4 * p + 1] : m.pixels[4 * p + 1];
        m.pixels[4 * p] = static_cast<float>(s * (std::cos(angle) * u - std::sin(angle) * v) + tx);
        m.pixels[4 * p + 1] =
            static_cast<float>(s * (std::sin(angle) * u + std::cos(angle) * v) + ty);
      }
    return maps;
  }

  static EvalReport score(const std::vector<UvMap>& maps) {
    return evaluate(maps, *clip_, "test", nullptr);
  }

  static test::TempDir* dir_;
  static Clip* clip_;
  static std::vector<UvMap>* truth_;
};

test::TempDir* EvaluatorTest::dir_ = nullptr;
Clip* EvaluatorTest::clip_ = nullptr;
std::vector<UvMap>* EvaluatorTest::truth_ = nullptr;

}  // namespace

TEST(Procrustes, RecoversASimilarityWithReflection) {
  for (bool reflect : {false, true}) {
    ProcrustesFit fit;
    std::mt19937 random(1);
    std::uniform_real_distribution<double> d(-50, 50);
    const double s = 1.7, a = 0.6;
    for (int k = 0; k < 100; ++k) {
      const double px = d(random), py = d(random), ry = reflect ? -py : py;
      fit.add(px, py, s * (std::cos(a) * px - std::sin(a) * ry) + 3,
              s * (std::sin(a) * px + std::cos(a) * ry) - 8);
    }
    const Similarity t = fit.solve();
    EXPECT_NEAR(t.scale, s, 1e-9);
    EXPECT_NEAR(t.tx, 3, 1e-9);
    EXPECT_NEAR(t.ty, -8, 1e-9);
    EXPECT_NEAR(t.r00 * t.r11 - t.r01 * t.r10, reflect ? -1 : 1, 1e-9);
  }
}

TEST_F(EvaluatorTest, GroundTruthScoresPerfectlyAndSimilaritiesDoNotMatter) {
  const EvalReport gt = score(*truth_);
  EXPECT_LT(gt.uvErrorCm, 1e-4);
  EXPECT_LT(gt.uvErrorFrameCm, 1e-4);
  for (double a : gt.ap) EXPECT_DOUBLE_EQ(a, 1.0);
  const EvalReport moved = score(transformed(*truth_, 2.5, 0.7, true, 40, -15));
  EXPECT_LT(moved.uvErrorCm, 1e-3);
  for (double a : moved.ap) EXPECT_DOUBLE_EQ(a, 1.0);

  const auto identity = identityUvMaps(*clip_);
  const EvalReport plain = score(identity);
  const EvalReport similar = score(transformed(identity, 0.4, -1.1, true, 7, 9));
  EXPECT_GT(plain.uvErrorCm, 1.0);
  EXPECT_NEAR(similar.uvErrorCm, plain.uvErrorCm, 1e-3 * plain.uvErrorCm);
  EXPECT_NEAR(similar.uvErrorFrameCm, plain.uvErrorFrameCm, 1e-3 * plain.uvErrorFrameCm);
}

TEST_F(EvaluatorTest, GeometricAndTemporalErrorsIgnoreRigidMotionsButNotScale) {
  const EvalReport gt = score(*truth_);
  const EvalReport rigid = score(transformed(*truth_, 1.0, 2.0, true, -30, 12));
  EXPECT_NEAR(rigid.geometric, gt.geometric, 1e-3 + 1e-3 * gt.geometric);
  EXPECT_NEAR(rigid.temporalPx, gt.temporalPx, 1e-3);
  const EvalReport scaled = score(transformed(*truth_, 2.0, 0.0, false, 0, 0));
  EXPECT_GT(scaled.geometric, 10 * gt.geometric + 0.1);
  EXPECT_NEAR(scaled.temporalPx, 2 * gt.temporalPx, 0.05);
}

TEST_F(EvaluatorTest, KnownPerturbationsGiveKnownScores) {
  // Every pixel moved 2 cm in a random direction: Procrustes cannot undo noise, so the UV error is
  // 2 cm (to the alignment's small gain), none under 1 cm and all under 3 cm.
  const double cm = *clip_->settings().cmPerPixel;
  std::vector<UvMap> noisy = *truth_;
  std::mt19937 random(2);
  std::uniform_real_distribution<double> angle(0, 2 * M_PI);
  for (auto& m : noisy)
    for (size_t p = 0; p < static_cast<size_t>(m.width) * m.height; ++p) {
      const double a = angle(random);
      m.pixels[4 * p] += static_cast<float>(2.0 / cm * std::cos(a));
      m.pixels[4 * p + 1] += static_cast<float>(2.0 / cm * std::sin(a));
    }
  const EvalReport n = score(noisy);
  EXPECT_NEAR(n.uvErrorCm, 2.0, 0.05);
  EXPECT_DOUBLE_EQ(n.ap[0], 0.0);
  EXPECT_DOUBLE_EQ(n.ap[2], 1.0);

  // The next frame's map shifted by (3, 4) px: the temporal error becomes about 5 px.
  std::vector<UvMap> shifted = *truth_;
  for (size_t f = 1; f < shifted.size(); ++f)
    for (size_t p = 0; p < static_cast<size_t>(shifted[f].width) * shifted[f].height; ++p) {
      shifted[f].pixels[4 * p] += 3.0f * f;
      shifted[f].pixels[4 * p + 1] += 4.0f * f;
    }
  EXPECT_NEAR(score(shifted).temporalPx, 5.0, 0.3);

  // Scaling the true map by s multiplies each residual of the isometry equations by s^2 - 1,
  // so L_geo becomes (s^2 - 1)^2 times the mean of E^2 + G^2 + 2 F^2 -- with E,F,G matched
  // by the (exact) ground truth. Compare against that prediction from the metric itself.
  const double s = 1.5;
  double expected = 0;
  int count = 0;
  for (int f = 0; f < clip_->frameCount(); ++f) {
    const Image mask = clip_->mask(f);
    const Image metric = surfaceMetric(clip_->normals(f), clip_->settings().normals, mask);
    double sum = 0;
    int k = 0;
    for (int y = 0; y < metric.height; ++y)
      for (int x = 0; x < metric.width; ++x) {
        float J[4];
        if (metric.at(x, y, 3) == 0 || !uvJacobian((*truth_)[f], x, y, seamStep((*truth_)[f]), J))
          continue;
        const double e = J[0] * J[0] + J[2] * J[2], g = J[1] * J[1] + J[3] * J[3],
                     fx = J[0] * J[1] + J[2] * J[3];
        const double r1 = s * s * e - metric.at(x, y, 0), r2 = s * s * g - metric.at(x, y, 2),
                     r3 = s * s * fx - metric.at(x, y, 1);
        sum += r1 * r1 + r2 * r2 + r3 * r3;
        ++k;
      }
    expected += sum / k;
    ++count;
  }
  EXPECT_NEAR(score(transformed(*truth_, s, 0, false, 0, 0)).geometric, expected / count,
              1e-3 * expected / count);
}

// The error on the cloth the camera sees from behind (normals pointing away) is scored apart:
// noise on those pixels alone shows there and not on the rest.
TEST_F(EvaluatorTest, TheClothFacingAwayIsScoredApart) {
  const double cm = *clip_->settings().cmPerPixel;
  std::vector<UvMap> noisy = *truth_;
  std::mt19937 random(3);
  std::uniform_real_distribution<double> angle(0, 2 * M_PI);
  size_t away = 0, scored = 0;
  for (int f = 0; f < clip_->frameCount(); ++f) {
    const Image normals = clip_->normals(f);
    UvMap& m = noisy[f];
    for (int y = 0; y < m.height; ++y)
      for (int x = 0; x < m.width; ++x) {
        if (m.at(x, y, 3) <= 0.5f) continue;
        ++scored;
        if (!clip_->settings().normals.facesAway(normals.at(x, y, 2))) continue;
        ++away;
        const double a = angle(random);
        m.at(x, y, 0) += static_cast<float>(2.0 / cm * std::cos(a));
        m.at(x, y, 1) += static_cast<float>(2.0 / cm * std::sin(a));
      }
  }
  ASSERT_GT(away, 50u) << "this clip shows none of its back";
  ASSERT_LT(away, scored / 2);
  const EvalReport r = score(noisy);
  EXPECT_NEAR(r.facingAwayShare, double(away) / scored, 1e-9);
  EXPECT_NEAR(r.uvErrorFacingAwayCm, 2.0, 0.1);
  EXPECT_LT(r.uvErrorFacingCm, 0.1);
  const EvalReport exact = score(*truth_);
  EXPECT_LT(exact.uvErrorFacingAwayCm, 1e-3);
  EXPECT_LT(exact.uvErrorFacingCm, 1e-3);
}

TEST_F(EvaluatorTest, TheDensePoseProxyIsAUsableChart) {
  ProxyReport report;
  const auto proxy = densePoseProxy(*clip_, &report);
  EXPECT_FALSE(report.parts.empty());
  EXPECT_GT(report.coveredFraction, 0.3);
  // The trainer's issue asks for fewer than 2% folded pixels and no jumps where parts meet.
  EXPECT_LT(report.flippedFraction, 0.02);
  for (const UvMap& map : proxy) {
    const float jump = seamStep(map);
    int jumps = 0;
    for (int y = 0; y + 1 < map.height; ++y)
      for (int x = 0; x + 1 < map.width; ++x) {
        if (map.at(x, y, 3) < 0.5f) continue;
        for (const auto& [nx, ny] : {std::pair{x + 1, y}, std::pair{x, y + 1}})
          if (map.at(nx, ny, 3) > 0.5f && std::hypot(map.at(nx, ny, 0) - map.at(x, y, 0),
                                                     map.at(nx, ny, 1) - map.at(x, y, 1)) > jump)
            ++jumps;
      }
    EXPECT_EQ(jumps, 0);
  }
  const EvalReport scored = score(proxy);
  EXPECT_TRUE(std::isfinite(scored.uvErrorCm));
  EXPECT_LT(scored.uvErrorCm, 20.0);
}

// The chart a frame at a time (as the fit reads it) is the whole proxy before its one scale.
TEST_F(EvaluatorTest, TheChartFrameByFrameIsTheProxyUnscaled) {
  ProxyReport report;
  const auto proxy = densePoseProxy(*clip_, &report);
  const DensePoseChart chart(*clip_);
  EXPECT_EQ(chart.parts(), report.parts);
  for (int f = 0; f < clip_->frameCount(); ++f) {
    const DensePoseChart::Frame frame = chart.frame(f);
    ASSERT_EQ(frame.map.pixels.size(), proxy[f].pixels.size());
    EXPECT_GT(frame.covered, 0u);
    EXPECT_LE(frame.covered, frame.garment);
    double worst = 0;
    for (size_t i = 0; i < frame.map.pixels.size(); i += 4) {
      EXPECT_EQ(frame.map.pixels[i + 3], proxy[f].pixels[i + 3]);
      for (int c = 0; c < 2; ++c)
        worst = std::max(worst,
                         std::abs(frame.map.pixels[i + c] * report.scale - proxy[f].pixels[i + c]));
    }
    EXPECT_LT(worst, 1e-3) << "frame " << f;
  }
}

TEST_F(EvaluatorTest, AMismatchedResultIsRefused) {
  std::vector<UvMap> fewer(truth_->begin(), truth_->begin() + 2);
  EXPECT_THROW(score(fewer), Error);
}
