#include <gtest/gtest.h>

#include <cmath>

#include "clip/ClipSettings.h"
#include "prepare/SurfaceMetric.h"
#include "uvfit/Losses.h"

using namespace weft;

namespace {

// A fold along the diagonal, z = a sin(k s) with s = (x + y) / sqrt 2, in the image frame.
// Its exact isometric map is (arc length along s, t = (y - x) / sqrt 2).
struct DiagonalFold {
  double a = 6, k = 0.15;
  double slope(double x, double y) const { return a * k * std::cos(k * (x + y) / std::sqrt(2.0)); }
  // Camera-space normal (y up), as a normal map would store it.
  void normal(double x, double y, float n[3]) const {
    const double zx = slope(x, y) / std::sqrt(2.0), zy = zx;  // image frame, y down
    const double len = std::sqrt(zx * zx + zy * zy + 1);
    n[0] = static_cast<float>(-zx / len);
    n[1] = static_cast<float>(zy / len);  // camera y = - image y
    n[2] = static_cast<float>(1 / len);
  }
  // J of the isometric map: d sigma / dx = d sigma / dy = sqrt(1 + h'^2) / sqrt 2; t_x = -t_y.
  void jacobian(double x, double y, float J[4]) const {
    const double h = slope(x, y), r = std::sqrt(1 + h * h) / std::sqrt(2.0), q = 1 / std::sqrt(2.0);
    J[0] = static_cast<float>(r), J[1] = static_cast<float>(r);   // u_x, u_y
    J[2] = static_cast<float>(-q), J[3] = static_cast<float>(q);  // v_x, v_y
  }
};

// L_geo of the fold's isometric map against its normals read with a given convention.
double foldGeo(const NormalConvention& convention) {
  const DiagonalFold fold;
  const int size = 48;
  Image normals = Image::make(size, size, 3), mask = Image::make(size, size, 1, 1.0f);
  std::vector<float> jac;
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      float n[3], J[4];
      fold.normal(x, y, n);
      for (int c = 0; c < 3; ++c) normals.at(x, y, c) = n[c];
      fold.jacobian(x, y, J);
      jac.insert(jac.end(), J, J + 4);
    }
  const Image metric = surfaceMetric(normals, convention, mask);
  std::vector<float> E, F, G, w;
  for (int i = 0; i < size * size; ++i) {
    E.push_back(metric.pixels[4 * i]), F.push_back(metric.pixels[4 * i + 1]);
    G.push_back(metric.pixels[4 * i + 2]), w.push_back(1.0f);
  }
  const int64_t n = size * size;
  auto t = [&](std::vector<float>& v) {
    return torch::from_blob(v.data(), {n}, torch::kFloat32).clone();
  };
  const auto J = torch::from_blob(jac.data(), {n, 2, 2}, torch::kFloat32).clone();
  return uvfit::geometricLoss(uvfit::Jacobian::of(J), t(E), t(F), t(G), t(w)).item<double>();
}

}  // namespace

TEST(Losses, GeoIsZeroForTheIsometryOfAKnownSurfaceAndCatchesTheWrongYConvention) {
  NormalConvention right;  // camera space, y up: what the fold's normals are written in
  NormalConvention wrong = right;
  wrong.yUp = false;
  const double good = foldGeo(right), bad = foldGeo(wrong);
  EXPECT_LT(good, 1e-8);
  EXPECT_GT(bad, 10 * good + 1e-3);  // the sign of F flips: diagonal folds read as shear
}

TEST(Losses, OrientationIsZeroWhenKeptAndPositiveWhenMirrored) {
  const auto keep = torch::tensor({1.0f, 0.2f, -0.1f, 0.9f}).view({1, 2, 2});
  const auto mirror = torch::tensor({-1.0f, 0.2f, 0.1f, 0.9f}).view({1, 2, 2});
  EXPECT_DOUBLE_EQ(uvfit::orientationLoss(uvfit::Jacobian::of(keep), 1.0).item<double>(), 0.0);
  EXPECT_GT(uvfit::orientationLoss(uvfit::Jacobian::of(mirror), 1.0).item<double>(), 0.5);
  EXPECT_DOUBLE_EQ(uvfit::orientationLoss(uvfit::Jacobian::of(mirror), -1.0).item<double>(), 0.0);
}

TEST(Losses, ProximityAndTemporalAreMeanSquaredDistances) {
  const auto a = torch::tensor({0.0f, 0.0f, 1.0f, 1.0f}).view({2, 2});
  const auto b = torch::tensor({3.0f, 4.0f, 1.0f, 1.0f}).view({2, 2});
  const auto ua = uvfit::UvBatch::of(a), ub = uvfit::UvBatch::of(b);
  EXPECT_NEAR(uvfit::proximityLoss(ua, ub).item<double>(), 12.5, 1e-6);
  EXPECT_NEAR(uvfit::temporalLoss(ua, ub, torch::tensor({1.0f, 0.0f})).item<double>(), 25.0, 1e-6);
}

// A link that misses by more than the threshold counts as the threshold and pulls with no force;
// one within it counts and pulls in full.
TEST(Losses, TemporalLinksBeyondTheThresholdLetGo) {
  const auto leaf = torch::zeros({4}, torch::requires_grad());
  const auto now = leaf.view({2, 2});
  const auto next = torch::tensor({3.0f, 4.0f, 0.3f, 0.4f}).view({2, 2});
  const auto loss = uvfit::temporalLoss(uvfit::UvBatch::of(now), uvfit::UvBatch::of(next),
                                        torch::tensor({1.0f, 1.0f}), 1.0);
  EXPECT_NEAR(loss.item<double>(), (1.0 + 0.25) / 2, 1e-6);  // min(25, 1) and 0.25, averaged
  loss.backward();
  const auto grad = leaf.grad();
  EXPECT_EQ(grad[0].item<double>(), 0.0);  // the far link
  EXPECT_EQ(grad[1].item<double>(), 0.0);
  EXPECT_NEAR(grad[2].item<double>(), -0.3, 1e-6);  // d/dnow of |now - next|^2 / 2
  EXPECT_NEAR(grad[3].item<double>(), -0.4, 1e-6);
}
