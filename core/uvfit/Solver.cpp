#include "uvfit/Solver.h"

#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "common/Error.h"
#include "uvfit/FieldSolver.h"
#include "uvfit/LocalGlobalSolver.h"
#include "uvfit/NetworkSolver.h"

namespace weft::uvfit {

std::unique_ptr<Solver> makeSolver(const SolverInputs& inputs) {
  switch (inputs.settings.solver) {
    case SolverKind::Field:
      return std::make_unique<FieldSolver>(inputs);
    case SolverKind::Network:
      return std::make_unique<NetworkSolver>(inputs);
    case SolverKind::LocalGlobal:
      return std::make_unique<LocalGlobalSolver>(inputs);
  }
  throw Error("unknown solver");
}

StepLosses Solver::losses(bool) {
  throw std::logic_error("a direct solver has no losses for an optimiser");
}

FitStep Solver::iterate() {
  throw std::logic_error("a gradient solver is stepped by the trainer's optimiser");
}

double halfSizeOf(const PreparedClip& prepared) {
  return 0.5 * prepared.crop.size;
}

torch::Tensor tensorOf(const Image& image, const torch::Device& device) {
  return torch::from_blob(const_cast<float*>(image.pixels.data()),
                          {image.height, image.width, image.channels}, torch::kFloat32)
      .clone()
      .to(device);
}

Image extendPastMask(const Image& values, const Image& mask, bool linearly) {
  const int w = mask.width, h = mask.height;
  cv::Mat outside(h, w, CV_8U), distance, nearest;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) outside.at<uint8_t>(y, x) = mask.at(x, y) >= 0.5f ? 0 : 255;
  cv::distanceTransform(outside, distance, nearest, cv::DIST_L2, cv::DIST_MASK_5,
                        cv::DIST_LABEL_PIXEL);
  std::vector<int> labelPixel(static_cast<size_t>(w) * h + 1, -1);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (!outside.at<uint8_t>(y, x)) labelPixel[nearest.at<int>(y, x)] = y * w + x;
  Image out = Image::make(w, h, values.channels);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const int from = labelPixel[nearest.at<int>(y, x)];
      if (from < 0) continue;
      const int fx = from % w, fy = from / w;
      auto inside = [&](int px, int py) {
        return px >= 0 && py >= 0 && px < w && py < h && !outside.at<uint8_t>(py, px);
      };
      for (int c = 0; c < values.channels; ++c) {
        auto at = [&](int px, int py) {
          return values.pixels[(static_cast<size_t>(py) * w + px) * values.channels + c];
        };
        float v = at(fx, fy);
        if (linearly && (x != fx || y != fy)) {
          auto slope = [&](int dx, int dy) {
            return inside(fx + dx, fy + dy)   ? at(fx + dx, fy + dy) - at(fx, fy)
                   : inside(fx - dx, fy - dy) ? at(fx, fy) - at(fx - dx, fy - dy)
                                              : 0.0f;
          };
          v += slope(1, 0) * (x - fx) + slope(0, 1) * (y - fy);
        }
        out.pixels[(static_cast<size_t>(y) * w + x) * values.channels + c] = v;
      }
    }
  return out;
}

float geoWeight(const PreparedFrame& f, int x, int y, bool relative) {
  const float trace = 0.5f * (f.metric.at(x, y, 0) + f.metric.at(x, y, 2));
  return f.metric.at(x, y, 3) / (relative ? trace * trace : 1.0f);
}

namespace {

// The frame's proxy in normalised units, extended past the mask.
Image extendedProxy(const PreparedFrame& f, double centreX, double centreY, double halfSize) {
  Image proxy = Image::make(f.mask.width, f.mask.height, 2);
  for (size_t i = 0; i < proxy.pixels.size() / 2; ++i) {
    proxy.pixels[2 * i] = static_cast<float>((f.proxy.pixels[2 * i] - centreX) / halfSize);
    proxy.pixels[2 * i + 1] = static_cast<float>((f.proxy.pixels[2 * i + 1] - centreY) / halfSize);
  }
  return extendPastMask(proxy, f.mask);
}

}  // namespace

torch::Tensor sampleWorkingMap(const Image& values, const Image& mask,
                               const torch::Tensor& positions, const torch::Device& device) {
  const int64_t n = positions.size(0);
  const auto extended = tensorOf(extendPastMask(values, mask, true), device).permute({2, 0, 1});
  namespace F = torch::nn::functional;
  return F::grid_sample(extended.unsqueeze(0), positions.to(device).view({1, 1, n, 2}),
                        F::GridSampleFuncOptions()
                            .mode(torch::kBilinear)
                            .padding_mode(torch::kBorder)
                            .align_corners(false))
      .view({2, n})
      .t();
}

torch::Tensor proxyMap(const SolverInputs& in, int t) {
  const PreparedClip& p = in.prepared;
  return tensorOf(extendedProxy(p.frames[t], p.proxyCentreX, p.proxyCentreY, halfSizeOf(p)),
                  in.device)
      .permute({2, 0, 1})
      .unsqueeze(0)
      .contiguous();
}

}  // namespace weft::uvfit
