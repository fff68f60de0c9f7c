#include "prepare/Lighting.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <opencv2/core.hpp>

#include "common/Error.h"
#include "common/Parallel.h"

namespace weft::lighting {

namespace {
constexpr size_t kFitSamples = 40000;  // garment pixels per frame the lighting fit reads at most

// The nine real spherical harmonics up to order 2 (constants folded into the fitted weights), of
// the side of the surface the camera sees.
bool harmonics(const Image& normals, int x, int y, std::array<double, 9>& b) {
  double nx = normals.at(x, y, 0), ny = normals.at(x, y, 1), nz = normals.at(x, y, 2);
  const double len = std::sqrt(nx * nx + ny * ny + nz * nz);
  if (!(len > 1e-3)) return false;  // zero or NaN: no normal here
  nx /= len, ny /= len, nz /= len;
  if (nz < 0) nx = -nx, ny = -ny, nz = -nz;
  b = {1, nx, ny, nz, nx * ny, nx * nz, ny * nz, nx * nx - ny * ny, 3 * nz * nz - 1};
  return true;
}

}  // namespace

Image fitLighting(const ShadingFrame& f, int channel, Image storage) {
  const int w = f.linear.width, h = f.linear.height;
  // The samples' harmonics side by side, then those with a normal kept, in the samples' order.
  const std::vector<size_t> taken = garmentSample(f.mask, kFitSamples);
  std::vector<std::array<double, 9>> takenBasis(taken.size());
  std::vector<char> lit(taken.size());
  parallelRows(int(taken.size()), [&](int first, int last) {
    for (int i = first; i < last; ++i)
      lit[size_t(i)] = harmonics(*f.normals, int(taken[size_t(i)] % size_t(w)),
                                 int(taken[size_t(i)] / size_t(w)), takenBasis[size_t(i)]);
  });
  std::vector<std::array<double, 9>> basis;
  std::vector<double> target;
  for (size_t i = 0; i < taken.size(); ++i) {
    if (!lit[i]) continue;
    const int x = int(taken[i] % size_t(w)), y = int(taken[i] / size_t(w));
    basis.push_back(takenBasis[i]);
    target.push_back(channel < 0 ? luminance(f.linear, x, y) : f.linear.at(x, y, channel));
  }
  Image s = Image::reusing(std::move(storage), w, h, 1);
  if (basis.size() < 9) {
    std::fill(s.pixels.begin(), s.pixels.end(), 0.0f);
    return s;
  }
  std::vector<double> weights(basis.size(), 1.0);
  cv::Mat coefficients = cv::Mat::zeros(9, 1, CV_64F);
  std::vector<float> residuals(basis.size()), sorted;
  const int samples = int(basis.size());
  for (int iteration = 0; iteration < 5; ++iteration) {
    // Row a of the normal equations in one pass over the samples, its ten sums in registers:
    // each sum adds the same products in the same order as a pass over all 90 at once would.
    // The nine rows on every core, each summed by one of them.
    double n[81], r[9];
    parallelFor(9, [&](int a) {
      double row[9] = {}, rhs = 0;
      for (size_t i = 0; i < basis.size(); ++i) {
        const std::array<double, 9>& b = basis[i];
        const double wa = weights[i] * b[a];
        rhs += wa * target[i];
        for (int c = 0; c < 9; ++c) row[c] += wa * b[c];
      }
      std::copy_n(row, 9, &n[9 * a]);
      r[a] = rhs;
    });
    const cv::Mat normal(9, 9, CV_64F, n), rhs(9, 1, CV_64F, r);
    cv::solve(normal, rhs, coefficients, cv::DECOMP_SVD);
    const double* fitted = coefficients.ptr<double>();
    parallelRows(samples, [&](int first, int last) {
      for (int i = first; i < last; ++i) {
        double fit = 0;
        for (int a = 0; a < 9; ++a) fit += fitted[a] * basis[size_t(i)][a];
        residuals[size_t(i)] = static_cast<float>(std::abs(target[size_t(i)] - fit));
      }
    });
    sorted = residuals;
    const double spread = std::max(1e-6, 1.4826 * median(sorted));
    parallelRows(samples, [&](int first, int last) {
      for (int i = first; i < last; ++i)
        weights[size_t(i)] = 1 / (1 + std::pow(residuals[size_t(i)] / (2 * spread), 2));
    });
  }
  // Pixels without a usable normal are marked -1 (the fit's own values are at least 0).
  const double* c = coefficients.ptr<double>();
  std::atomic<bool> unlit{false};
  parallelRows(h, [&](int first, int last) {
    for (int y = first; y < last; ++y)
      for (int x = 0; x < w; ++x) {
        if (!inGarment(f.mask, x, y)) {
          s.at(x, y) = 0;
          continue;
        }
        std::array<double, 9> b;
        if (!harmonics(*f.normals, x, y, b)) {
          s.at(x, y) = -1;
          unlit = true;
          continue;
        }
        double v = 0;
        for (int a = 0; a < 9; ++a) v += c[a] * b[a];
        s.at(x, y) = static_cast<float>(std::max(0.0, v));
      }
  });
  if (!unlit) return s;
  // Garment pixels without a usable normal get the frame's mean shading rather than black (summed
  // in scan order, so that the mean does not depend on how the rows were shared out).
  double sum = 0;
  size_t count = 0;
  for (size_t p = 0; p < s.pixels.size(); ++p)
    if (f.mask.pixels[p] >= 0.5f && s.pixels[p] >= 0) sum += s.pixels[p], ++count;
  const float mean = count ? static_cast<float>(sum / count) : 0;
  for (float& v : s.pixels)
    if (v < 0) v = mean;
  return s;
}

std::vector<size_t> garmentSample(const Image& mask, size_t most) {
  const int w = mask.width, h = mask.height;
  const std::vector<size_t> before = countsBeforeRows(h, [&](int y) {
    size_t garment = 0;
    for (int x = 0; x < w; ++x) garment += inGarment(mask, x, y);
    return garment;
  });
  const size_t stride = std::max<size_t>(1, before[size_t(h)] / most);
  std::vector<std::vector<size_t>> rows(static_cast<size_t>(h));
  parallelRows(h, [&](int first, int last) {
    for (int y = first; y < last; ++y) {
      size_t phase = before[size_t(y)] % stride;
      for (int x = 0; x < w; ++x) {
        if (!inGarment(mask, x, y)) continue;
        if (phase == 0) rows[size_t(y)].push_back(size_t(y) * w + x);
        phase = phase + 1 == stride ? 0 : phase + 1;
      }
    }
  });
  std::vector<size_t> sample;
  for (const std::vector<size_t>& row : rows) sample.insert(sample.end(), row.begin(), row.end());
  return sample;
}

size_t garmentPixels(const Image& mask) {
  size_t n = 0;
  for (float v : mask.pixels) n += v >= 0.5f;
  return n;
}

float median(std::vector<float>& values) {
  const size_t k = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + k, values.end());
  return values[k];
}

LightColor::LightColor(ShadingColor mode, const std::array<double, 3>& garment)
    : mode_(mode), garment_(garment) {
  for (double v : garment)
    if (!(v > 0 && v <= 1e3))
      throw Error("the garment's colour must be three positive linear values, not " +
                  std::to_string(garment[0]) + ", " + std::to_string(garment[1]) + ", " +
                  std::to_string(garment[2]));
}

void LightColor::observe(const ShadingFrame& f) {
  if (mode_ == ShadingColor::Grey) return;
  // The rest of the plate without the garment, whose own colour is what is not known.
  std::array<double, 3> plate{}, cloth{};
  size_t clothPixels = 0;
  for (int y = 0; y < f.linear.height; ++y)
    for (int x = 0; x < f.linear.width; ++x) {
      const bool in = inGarment(f.mask, x, y);
      clothPixels += in;
      for (int c = 0; c < 3; ++c) (in ? cloth : plate)[c] += f.linear.at(x, y, c);
    }
  // Each frame counts once, whatever its garment's size.
  const size_t platePixels = size_t(f.linear.width) * f.linear.height - clothPixels;
  for (int c = 0; c < 3; ++c) {
    if (platePixels) plateSum_[c] += plate[c] / platePixels;
    if (clothPixels) garmentSum_[c] += cloth[c] / clothPixels;
  }
}

void LightColor::finish() {
  if (mode_ == ShadingColor::Grey) return;
  std::array<double, 3> colour{};
  for (int c = 0; c < 3; ++c)
    colour[c] = mode_ == ShadingColor::Plate ? plateSum_[c] : garmentSum_[c] / garment_[c];
  const double y = rec709Luminance(colour[0], colour[1], colour[2]);
  if (!(y > 1e-9)) return;  // a black plate says nothing of the light: grey
  for (int c = 0; c < 3; ++c) mean_[c] = std::max(0.0, colour[c] / y);
}

Image LightColor::apply(Image grey, const ShadingFrame& f) const {
  if (mode_ == ShadingColor::Grey) return grey;
  const int w = grey.width, h = grey.height;
  Image out = Image::make(w, h, 3);
  // Where the light's colour varies over the garment: each channel's lighting against the
  // luminance's, its mean over the garment taken out (that part is the garment's own colour).
  std::array<Image, 3> share;
  std::array<double, 3> shareMean{1, 1, 1};
  if (f.normals) {
    std::array<Image, 3> fits;
    for (int c = 0; c < 3; ++c) fits[c] = fitLighting(f, c);
    for (int c = 0; c < 3; ++c) share[c] = Image::make(w, h, 1);
    std::array<double, 3> sum{};
    size_t n = 0;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const double l =
            rec709Luminance<double>(fits[0].at(x, y), fits[1].at(x, y), fits[2].at(x, y));
        if (!inGarment(f.mask, x, y) || !(l > 1e-6)) continue;
        for (int c = 0; c < 3; ++c) sum[c] += share[c].at(x, y) = float(fits[c].at(x, y) / l);
        ++n;
      }
    for (int c = 0; c < 3; ++c) shareMean[c] = n && sum[c] > 0 ? sum[c] / n : 0;
  }
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) {
        double chroma = mean_[c];
        if (f.normals && shareMean[c] > 0 && share[c].at(x, y) > 0)
          chroma *= share[c].at(x, y) / shareMean[c];
        out.at(x, y, c) = float(grey.at(x, y) * chroma);
      }
  return out;
}

}  // namespace weft::lighting
