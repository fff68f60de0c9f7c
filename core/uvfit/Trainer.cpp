#include "uvfit/Trainer.h"

#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "clip/Clip.h"
#include "common/AtomicFile.h"
#include "common/Device.h"
#include "common/Error.h"
#include "uvfit/Losses.h"
#include "uvfit/UvField.h"
#include "uvfit/UvNetwork.h"

namespace fs = std::filesystem;

// OpenBLAS's own switch, when LibTorch's BLAS is OpenBLAS (Debian's alternatives decide).
extern "C" void openblas_set_num_threads(int) __attribute__((weak));

namespace weft {

namespace {

torch::Tensor tensorOf(const Image& image, const torch::Device& device) {
  return torch::from_blob(const_cast<float*>(image.pixels.data()),
                          {image.height, image.width, image.channels}, torch::kFloat32)
      .clone()
      .to(device);
}

// The settings a checkpoint must share with the run that resumes it: all but how long to train,
// how often to checkpoint, and where and on how many threads to run.
std::string fingerprint(const FitSettings& settings) {
  nlohmann::json j = settings;
  for (const char* free : {"iterations", "checkpoint_every", "device", "threads", "preset"})
    j.erase(free);
  return j.dump();
}

torch::Tensor textTensor(const std::string& text) {
  return torch::tensor(std::vector<int64_t>(text.begin(), text.end()), torch::kLong);
}

std::string tensorText(const torch::Tensor& t) {
  std::string text;
  const auto c = t.contiguous();
  for (int64_t i = 0; i < c.numel(); ++i)
    text.push_back(static_cast<char>(c.data_ptr<int64_t>()[i]));
  return text;
}

// Each pixel outside the mask takes the values of the nearest garment pixel (with `linearly`, plus
// that pixel's differences times the offset: the map's first-order continuation): bilinear samples
// at the mask's edge (and at full-resolution pixels just outside the working grid's mask) then read
// the garment rather than zeros or values no loss has seen.
Image extendPastMask(const Image& values, const Image& mask, bool linearly = false) {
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

// A pixel's weight in L_geo: the preparation's, over ((E + G) / 2)^2 with relative weights.
float geoWeight(const PreparedFrame& f, int x, int y, bool relative) {
  const float trace = 0.5f * (f.metric.at(x, y, 0) + f.metric.at(x, y, 2));
  return f.metric.at(x, y, 3) / (relative ? trace * trace : 1.0f);
}

// The frame's proxy in the network's units, extended past the mask.
Image extendedProxy(const PreparedFrame& f, double centreX, double centreY, double halfSize) {
  Image proxy = Image::make(f.mask.width, f.mask.height, 2);
  for (size_t i = 0; i < proxy.pixels.size() / 2; ++i) {
    proxy.pixels[2 * i] = static_cast<float>((f.proxy.pixels[2 * i] - centreX) / halfSize);
    proxy.pixels[2 * i + 1] = static_cast<float>((f.proxy.pixels[2 * i + 1] - centreY) / halfSize);
  }
  return extendPastMask(proxy, f.mask);
}

double secondsNow() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

// Per frame, on the device: the garment pixels and everything the losses read at them.
struct FrameData {
  torch::Tensor positions;  // (P, 2) normalised pixel centres
  torch::Tensor metric;     // (P, 4) E, F, G, weight
  torch::Tensor proxy;      // (P, 2) normalised, centred
  torch::Tensor target;     // (P, 2) normalised position after the forward flow
  torch::Tensor valid;      // (P) 1 where the flow is usable
  torch::Tensor colour;     // (1, kEncoderInputs, H, W): the encoder's input
  torch::Tensor proxyMap;   // (1, 2, H, W) normalised proxy, extended past the mask
};

// The field solver's view of one frame: indices of its working pixels (y * W + x) and what the
// losses compare there.
struct FieldPixels {
  torch::Tensor xFrom, xTo, yFrom, yTo;  // (N) each pixel's horizontal and vertical neighbour pair:
                                         // forward differences, backward ones at the garment's edge
  torch::Tensor metric;                  // (N, 4) E, F, G, weight
  torch::Tensor garment;                 // (M) every garment pixel
  torch::Tensor proxyU, proxyV;          // (M) normalised proxy there
  torch::Tensor tmpFrom;                 // (K) garment pixels with usable flow to the next frame
  torch::Tensor tmpCorner[4];            // (K) the next frame's pixels around x + flow
  torch::Tensor tmpWeight[4];            // (K) their bilinear weights
  torch::Tensor tmpValid;                // (K)
};

// A step's losses before the optimiser sees them.
struct StepLosses {
  torch::Tensor total;
  FitStep values;
  int64_t pixels = 0;
};

struct Trainer::State {
  FitSettings settings;
  PreparedClip prepared;
  torch::Device device{torch::kCPU};
  torch::Generator generator;
  std::vector<FrameData> frames;
  uvfit::UvNetwork net{nullptr};         // the network solver's map
  uvfit::UvField field{nullptr};         // or the field solver's
  std::vector<FieldPixels> fieldPixels;  // per frame
  std::unique_ptr<torch::optim::Adam> optimizer;
  std::vector<FitStep> trace;
  int iteration = 0;
  double halfSize = 128;
  // The best state by the training loss (an average over steps, never the ground truth).
  double bestLoss = 1e30, smoothedLoss = -1;
  std::vector<torch::Tensor> best;
  uvfit::GeoTerms geoTerms = uvfit::GeoTerms::All;

  bool fieldSolver() const { return settings.solver == "field"; }
  torch::nn::Module& model() {
    return fieldSolver() ? static_cast<torch::nn::Module&>(*field) : *net;
  }
  const torch::nn::Module& model() const { return const_cast<State*>(this)->model(); }
  StepLosses networkLosses(bool warmup);
  StepLosses fieldLosses(bool warmup);
  void buildField();
};

void Trainer::State::buildField() {
  const int w = prepared.crop.size, frameCount = static_cast<int>(frames.size());
  std::vector<torch::Tensor> proxies;
  for (const FrameData& f : frames) proxies.push_back(f.proxyMap);
  field = uvfit::UvField(torch::cat(proxies), settings.fieldLevels);
  field->to(device);
  auto longs = [&](std::vector<int64_t>& v) {
    return torch::from_blob(v.data(), {int64_t(v.size())}, torch::kLong).clone().to(device);
  };
  auto floats = [&](std::vector<float>& v, int64_t columns) {
    return torch::from_blob(v.data(), {int64_t(v.size()) / columns, columns}, torch::kFloat32)
        .clone()
        .to(device);
  };
  for (int t = 0; t < frameCount; ++t) {
    const PreparedFrame& f = prepared.frames[t];
    auto inside = [&](int x, int y) {
      return x >= 0 && y >= 0 && x < w && y < w && f.mask.at(x, y) >= 0.5f;
    };
    std::vector<int64_t> xFrom, xTo, yFrom, yTo, garment, tmpFrom, corners[4];
    std::vector<float> metric, proxyU, proxyV, weights[4], valid;
    for (int y = 0; y < w; ++y)
      for (int x = 0; x < w; ++x) {
        if (!inside(x, y)) continue;
        const int64_t i = int64_t(y) * w + x;
        garment.push_back(i);
        proxyU.push_back(
            static_cast<float>((f.proxy.at(x, y, 0) - prepared.proxyCentreX) / halfSize));
        proxyV.push_back(
            static_cast<float>((f.proxy.at(x, y, 1) - prepared.proxyCentreY) / halfSize));
        // Every garment pixel with a neighbour each way has a Jacobian, so none is left free.
        const bool right = inside(x + 1, y), below = inside(x, y + 1);
        if ((right || inside(x - 1, y)) && (below || inside(x, y - 1))) {
          xFrom.push_back(right ? i : i - 1), xTo.push_back(right ? i + 1 : i);
          yFrom.push_back(below ? i : i - w), yTo.push_back(below ? i + w : i);
          for (int c = 0; c < 3; ++c) metric.push_back(f.metric.at(x, y, c));
          metric.push_back(geoWeight(f, x, y, settings.geoRelative));
        }
        if (t + 1 < frameCount && !f.flow.empty() && f.flowValid.at(x, y) > 0) {
          // Pixel centres sit at the integer positions of the grid's index space.
          const float px = std::clamp(x + f.flow.at(x, y, 0), 0.0f, w - 1.0f);
          const float py = std::clamp(y + f.flow.at(x, y, 1), 0.0f, w - 1.0f);
          const int x0 = std::min(int(px), w - 2), y0 = std::min(int(py), w - 2);
          const float ax = px - x0, ay = py - y0;
          const int64_t next = int64_t(y0) * w + x0;
          tmpFrom.push_back(i);
          const int64_t corner[4] = {next, next + 1, next + w, next + w + 1};
          const float weight[4] = {(1 - ax) * (1 - ay), ax * (1 - ay), (1 - ax) * ay, ax * ay};
          for (int k = 0; k < 4; ++k) {
            corners[k].push_back(corner[k]);
            weights[k].push_back(weight[k]);
          }
          valid.push_back(f.flowValid.at(x, y));
        }
      }
    FieldPixels p;
    p.xFrom = longs(xFrom), p.xTo = longs(xTo), p.yFrom = longs(yFrom), p.yTo = longs(yTo);
    p.metric = floats(metric, 4);
    p.garment = longs(garment);
    p.proxyU = floats(proxyU, 1).view({-1}), p.proxyV = floats(proxyV, 1).view({-1});
    p.tmpFrom = longs(tmpFrom);
    for (int k = 0; k < 4; ++k) {
      p.tmpCorner[k] = longs(corners[k]);
      p.tmpWeight[k] = floats(weights[k], 1).view({-1});
    }
    p.tmpValid = floats(valid, 1).view({-1});
    fieldPixels.push_back(std::move(p));
  }
}

Trainer::Trainer(PreparedClip prepared, FitSettings settings) : state_(std::make_unique<State>()) {
  State& s = *state_;
  s.settings = std::move(settings);
  s.settings.validate();
  s.settings.iterations = s.settings.stepsFor(static_cast<int>(prepared.frames.size()));
  s.prepared = std::move(prepared);
  s.device = torch::Device(resolveDevice(s.settings.device));
  // Measured on 2 cores (200 steps of the default clip): everything on one thread
  // (OMP_NUM_THREADS=1 from the start, as preferSingleThreadedMath arranges), 14.9 s; one LibTorch
  // thread over two OpenBLAS threads, 18.4 s; two of each, 27.8 s. The batches are too small for
  // threads to pay for themselves.
  torch::set_num_threads(std::max(1, s.settings.threads));
  if (openblas_set_num_threads) openblas_set_num_threads(std::max(1, s.settings.threads));
  torch::manual_seed(s.settings.seed);
  s.generator = at::make_generator<at::CPUGeneratorImpl>(s.settings.seed);
  const int w = s.prepared.crop.size;
  s.halfSize = 0.5 * w;
  for (const PreparedFrame& f : s.prepared.frames) {
    FrameData d;
    d.proxyMap =
        tensorOf(extendedProxy(f, s.prepared.proxyCentreX, s.prepared.proxyCentreY, s.halfSize),
                 s.device)
            .permute({2, 0, 1})
            .unsqueeze(0)
            .contiguous();
    if (s.fieldSolver()) {  // the field reads the proxy maps alone (buildField has its own pixels)
      s.frames.push_back(std::move(d));
      continue;
    }
    std::vector<float> pos, metric, proxy, target, valid;
    for (int y = 0; y < w; ++y)
      for (int x = 0; x < w; ++x) {
        if (f.mask.at(x, y) < 0.5f) continue;
        pos.push_back((x + 0.5f) / s.halfSize - 1), pos.push_back((y + 0.5f) / s.halfSize - 1);
        for (int c = 0; c < 3; ++c) metric.push_back(f.metric.at(x, y, c));
        metric.push_back(geoWeight(f, x, y, s.settings.geoRelative));
        proxy.push_back(
            static_cast<float>((f.proxy.at(x, y, 0) - s.prepared.proxyCentreX) / s.halfSize));
        proxy.push_back(
            static_cast<float>((f.proxy.at(x, y, 1) - s.prepared.proxyCentreY) / s.halfSize));
        const bool hasFlow = !f.flow.empty();
        target.push_back(hasFlow ? (x + 0.5f + f.flow.at(x, y, 0)) / s.halfSize - 1 : 0);
        target.push_back(hasFlow ? (y + 0.5f + f.flow.at(x, y, 1)) / s.halfSize - 1 : 0);
        valid.push_back(hasFlow ? f.flowValid.at(x, y) : 0.0f);
      }
    const int64_t n = static_cast<int64_t>(valid.size());
    auto make = [&](std::vector<float>& v, std::vector<int64_t> shape) {
      return torch::from_blob(v.data(), shape, torch::kFloat32).clone().to(s.device);
    };
    d.positions = make(pos, {n, 2});
    d.metric = make(metric, {n, 4});
    d.proxy = make(proxy, {n, 2});
    d.target = make(target, {n, 2});
    d.valid = make(valid, {n});
    // The encoder's input: RGB normalised, the proxy in the network's units, and the mask.
    Image input = Image::make(w, w, uvfit::kEncoderInputs);
    for (int i = 0; i < w * w; ++i) {
      const float inside = f.mask.pixels[i] >= 0.5f ? 1.0f : 0.0f;
      for (int ch = 0; ch < 3; ++ch)
        input.pixels[6 * i + ch] = (f.colour.pixels[3 * i + ch] - 0.5f) / 0.25f;
      input.pixels[6 * i + 3] =
          inside *
          static_cast<float>((f.proxy.pixels[2 * i] - s.prepared.proxyCentreX) / s.halfSize);
      input.pixels[6 * i + 4] =
          inside *
          static_cast<float>((f.proxy.pixels[2 * i + 1] - s.prepared.proxyCentreY) / s.halfSize);
      input.pixels[6 * i + 5] = inside;
    }
    d.colour = tensorOf(input, s.device).permute({2, 0, 1}).unsqueeze(0).contiguous();
    s.frames.push_back(std::move(d));
  }
  s.geoTerms = s.settings.geoTerms == "distance" ? uvfit::GeoTerms::Distance
               : s.settings.geoTerms == "angle"  ? uvfit::GeoTerms::Angle
                                                 : uvfit::GeoTerms::All;
  if (s.fieldSolver()) {
    s.buildField();
  } else {
    s.net = uvfit::UvNetwork(s.settings, static_cast<int>(s.frames.size()), s.generator);
    s.net->to(s.device);
  }
  s.optimizer = std::make_unique<torch::optim::Adam>(
      s.model().parameters(), torch::optim::AdamOptions(s.settings.learningRate));
}

Trainer::~Trainer() = default;

int Trainer::iteration() const {
  return state_->iteration;
}
bool Trainer::done() const {
  return state_->iteration >= state_->settings.iterations;
}
const FitSettings& Trainer::settings() const {
  return state_->settings;
}
const PreparedClip& Trainer::prepared() const {
  return state_->prepared;
}
const std::vector<FitStep>& Trainer::trace() const {
  return state_->trace;
}

StepLosses Trainer::State::networkLosses(bool warmup) {
  const FitSettings& c = settings;
  const int frameCount = static_cast<int>(frames.size());
  const int t = static_cast<int>(torch::randint(0, frameCount, {1}, generator).item<int64_t>());
  const FrameData& f = frames[t];
  const auto pick =
      torch::randint(0, f.positions.size(0), {c.batch}, generator, torch::kLong).to(device);
  const auto positions =
      f.positions.index_select(0, pick).detach().requires_grad_(c.jacobian == "autograd");
  const auto metric = f.metric.index_select(0, pick);
  const uvfit::FrameMaps now = net->frameMaps(f.colour, f.proxyMap, t);
  const auto uv = net->forward(positions, now);
  const auto prox = uvfit::proximityLoss(uvfit::UvBatch::of(uv),
                                         uvfit::UvBatch::of(f.proxy.index_select(0, pick)));
  StepLosses out{(warmup ? 1.0 : c.weightProx) * prox, {}, c.batch};
  out.values.prox = prox.item<double>();
  if (warmup) return out;
  const auto J = uvfit::Jacobian::of(
      uvfit::uvJacobian(net, positions, uv, now, c.jacobian == "autograd", 1.0 / halfSize));
  const auto geo = uvfit::geometricLoss(J, metric.select(1, 0), metric.select(1, 1),
                                        metric.select(1, 2), metric.select(1, 3), geoTerms);
  const auto z = uvfit::orientationLoss(J, prepared.orientation);
  out.total = out.total + c.weightGeo * geo + c.weightZ * z;
  out.values.geo = geo.item<double>();
  out.values.z = z.item<double>();
  if (c.weightTmp > 0 && t + 1 < frameCount) {
    const auto valid = f.valid.index_select(0, pick);
    const auto next =
        net->forward(f.target.index_select(0, pick),
                     net->frameMaps(frames[t + 1].colour, frames[t + 1].proxyMap, t + 1));
    const auto tmp = uvfit::temporalLoss(uvfit::UvBatch::of(uv), uvfit::UvBatch::of(next), valid);
    out.total = out.total + c.weightTmp * tmp;
    out.values.tmp = tmp.item<double>();
  }
  return out;
}

StepLosses Trainer::State::fieldLosses(bool warmup) {
  const FitSettings& c = settings;
  // A window of consecutive frames, all of their garment pixels: L_tmp pairs each frame with the
  // next.
  const int64_t frameCount = field->frameCount(),
                count = std::min<int64_t>(frameCount, c.fieldFrames);
  const int64_t first = torch::randint(0, frameCount - count + 1, {1}, generator).item<int64_t>();
  const int64_t plane = int64_t(prepared.crop.size) * prepared.crop.size;
  // Every pixel the losses read, in one gather per coordinate: each gather's backward fills the
  // window's whole maps, so one of each is much cheaper than one per use. The parts, in order:
  enum Part { Garment, XTo, XFrom, YTo, YFrom, TmpFrom, Corner0, Parts = Corner0 + 4 };
  std::vector<torch::Tensor> pieces[Parts], metric, proxyU, proxyV, tmpWeight[4], tmpValid;
  const bool temporal = !warmup && c.weightTmp > 0;
  for (int64_t k = 0; k < count; ++k) {
    const FieldPixels& p = fieldPixels[first + k];
    const int64_t u = 2 * k * plane;  // frame k's u plane in the window's maps; v follows it
    pieces[Garment].push_back(p.garment + u);
    pieces[XTo].push_back(p.xTo + u);
    pieces[XFrom].push_back(p.xFrom + u);
    pieces[YTo].push_back(p.yTo + u);
    pieces[YFrom].push_back(p.yFrom + u);
    proxyU.push_back(p.proxyU);
    proxyV.push_back(p.proxyV);
    metric.push_back(p.metric);
    if (temporal && k + 1 < count) {
      pieces[TmpFrom].push_back(p.tmpFrom + u);
      for (int j = 0; j < 4; ++j) {
        pieces[Corner0 + j].push_back(p.tmpCorner[j] + u + 2 * plane);  // in frame k + 1
        tmpWeight[j].push_back(p.tmpWeight[j]);
      }
      tmpValid.push_back(p.tmpValid);
    }
  }
  std::vector<torch::Tensor> all;
  std::vector<int64_t> sizes;
  for (const auto& part : pieces) {
    int64_t size = 0;
    for (const auto& piece : part) all.push_back(piece), size += piece.size(0);
    sizes.push_back(size);
  }
  const auto index = torch::cat(all);
  const auto flat = field->maps(first, count).reshape({-1});
  const auto us = flat.index_select(0, index).split_with_sizes(sizes);
  const auto vs = flat.index_select(0, index + plane).split_with_sizes(sizes);
  auto at = [&](int part) { return uvfit::UvBatch{us[part], vs[part]}; };

  const auto prox = uvfit::proximityLoss(at(Garment), {torch::cat(proxyU), torch::cat(proxyV)});
  StepLosses out{(warmup ? 1.0 : c.weightProx) * prox, {}, sizes[Garment]};
  out.values.prox = prox.item<double>();
  if (warmup) return out;
  // J by differences of one working pixel, as the network's finite-difference Jacobian.
  const uvfit::Jacobian J{(us[XTo] - us[XFrom]) * halfSize, (us[YTo] - us[YFrom]) * halfSize,
                          (vs[XTo] - vs[XFrom]) * halfSize, (vs[YTo] - vs[YFrom]) * halfSize};
  const auto m = torch::cat(metric);
  const auto geoLoss = uvfit::geometricLoss(J, m.select(1, 0), m.select(1, 1), m.select(1, 2),
                                            m.select(1, 3), geoTerms);
  const auto z = uvfit::orientationLoss(J, prepared.orientation);
  out.total = out.total + c.weightGeo * geoLoss + c.weightZ * z;
  out.values.geo = geoLoss.item<double>();
  out.values.z = z.item<double>();
  if (temporal && sizes[TmpFrom] > 0) {
    uvfit::UvBatch next;  // bilinear between the next frame's four pixels around x + flow
    for (int j = 0; j < 4; ++j) {
      const auto w = torch::cat(tmpWeight[j]);
      const uvfit::UvBatch corner = at(Corner0 + j);
      next.u = j ? next.u + corner.u * w : corner.u * w;
      next.v = j ? next.v + corner.v * w : corner.v * w;
    }
    const auto tmp = uvfit::temporalLoss(at(TmpFrom), next, torch::cat(tmpValid));
    out.total = out.total + c.weightTmp * tmp;
    out.values.tmp = tmp.item<double>();
  }
  return out;
}

FitStep Trainer::step() {
  State& s = *state_;
  const FitSettings& c = s.settings;
  const double start = secondsNow();
  // Learning rate: constant, or a cosine down to 5% after the proxy warm-up.
  double lr = c.learningRate;
  if (c.schedule == "cosine" && s.iteration >= c.proxWarmup) {
    const double progress =
        double(s.iteration - c.proxWarmup) / std::max(1, c.iterations - c.proxWarmup);
    lr = c.learningRate * (0.05 + 0.95 * 0.5 * (1 + std::cos(M_PI * std::min(1.0, progress))));
  }
  for (auto& group : s.optimizer->param_groups())
    static_cast<torch::optim::AdamOptions&>(group.options()).lr(lr);

  const bool warmup = s.iteration < c.proxWarmup;
  StepLosses losses = s.fieldSolver() ? s.fieldLosses(warmup) : s.networkLosses(warmup);
  FitStep result = losses.values;
  result.iteration = s.iteration;
  if (!std::isfinite(losses.total.item<double>()))
    throw Error("the fit diverged at step " + std::to_string(s.iteration) +
                " (its loss is not a number); the settings or the clip's normals are unusable");
  // Gradients set to none, not zero: Adam then leaves the parameters a step did not reach (the
  // field's frames outside its window) and their moments as they are.
  for (auto& p : s.model().parameters()) p.mutable_grad().reset();
  losses.total.backward();
  s.optimizer->step();
  result.total = losses.total.item<double>();
  result.pixelsPerSecond = losses.pixels / std::max(1e-9, secondsNow() - start);
  ++s.iteration;
  s.trace.push_back(result);

  if (!warmup) {
    s.smoothedLoss =
        s.smoothedLoss < 0 ? result.total : 0.95 * s.smoothedLoss + 0.05 * result.total;
    if (s.iteration % 25 == 0 && s.smoothedLoss < s.bestLoss) {
      s.bestLoss = s.smoothedLoss;
      s.best.clear();
      for (const auto& p : s.model().parameters()) s.best.push_back(p.detach().clone());
    }
  }
  return result;
}

void Trainer::run(const fs::path& checkpoint, const ProgressSink& progress,
                  const FitObserver& observer, const FitPeek& peek) {
  State& s = *state_;
  const int first = s.iteration;
  const double start = secondsNow();
  double lastPeek = start;
  while (!done()) {
    const FitStep r = step();
    if (peek.look && secondsNow() - lastPeek >= peek.seconds) {
      peek.look(*this);
      lastPeek = secondsNow();
    }
    if (s.iteration % s.settings.checkpointEvery == 0 && !checkpoint.empty())
      saveCheckpoint(checkpoint);
    if (s.iteration % 10 == 0 || done()) {
      if (observer) observer(r);
      const double fraction = double(s.iteration) / s.settings.iterations;
      const double rate = (s.iteration - first) / std::max(1e-9, secondsNow() - start);  // steps/s
      char line[240];
      std::snprintf(
          line, sizeof line,
          "step %d/%d  loss %.4g (geo %.3g prox %.3g z %.2g tmp %.3g)  %.1f steps/s, %.0f px/s",
          s.iteration, s.settings.iterations, r.total, r.geo, r.prox, r.z, r.tmp, rate,
          r.pixelsPerSecond);
      try {
        reportProgress(progress, fraction, line);
      } catch (const Cancelled&) {
        if (!checkpoint.empty()) saveCheckpoint(checkpoint);
        throw;
      }
    }
  }
  if (!s.best.empty()) {
    torch::NoGradGuard guard;
    auto params = s.model().parameters();
    for (size_t i = 0; i < params.size(); ++i) params[i].copy_(s.best[i]);
  }
  if (!checkpoint.empty()) saveCheckpoint(checkpoint);
}

void Trainer::saveCheckpoint(const fs::path& path) const {
  const State& s = *state_;
  torch::serialize::OutputArchive archive;
  s.model().save(archive);
  torch::serialize::OutputArchive optimizer;
  s.optimizer->save(optimizer);
  archive.write("optimizer", optimizer);
  archive.write("iteration", torch::tensor(static_cast<int64_t>(s.iteration)));
  archive.write("rng", s.generator.get_state());
  archive.write("best_loss", torch::tensor(s.bestLoss, torch::kFloat64));
  archive.write("smoothed_loss", torch::tensor(s.smoothedLoss, torch::kFloat64));
  std::vector<double> trace;
  for (const auto& r : s.trace)
    trace.insert(trace.end(),
                 {double(r.iteration), r.total, r.geo, r.prox, r.z, r.tmp, r.pixelsPerSecond});
  archive.write("trace", torch::tensor(trace, torch::kFloat64));
  for (size_t i = 0; i < s.best.size(); ++i) archive.write("best_" + std::to_string(i), s.best[i]);
  archive.write("settings", textTensor(fingerprint(s.settings)));
  writeAtomically(path, [&](const fs::path& temporary) { archive.save_to(temporary.string()); });
}

void Trainer::loadCheckpoint(const fs::path& path) {
  State& s = *state_;
  std::error_code ec;
  if (!fs::exists(path, ec)) throw Error(path.string() + ": no checkpoint to resume from");
  try {
    torch::serialize::InputArchive archive;
    archive.load_from(path.string(), s.device);
    torch::Tensor stamp;
    archive.read("settings", stamp);
    if (tensorText(stamp) != fingerprint(s.settings))
      throw Error(path.string() +
                  ": the checkpoint was made with other fit settings (only the number "
                  "of steps, the device and the threads may change on resuming)");
    s.model().load(archive);
    torch::serialize::InputArchive optimizer;
    archive.read("optimizer", optimizer);
    s.optimizer->load(optimizer);
    torch::Tensor iteration, rng, best, smoothed, trace;
    archive.read("iteration", iteration);
    archive.read("rng", rng);
    archive.read("best_loss", best);
    archive.read("smoothed_loss", smoothed);
    archive.read("trace", trace);
    s.iteration = static_cast<int>(iteration.item<int64_t>());
    s.generator.set_state(rng);
    s.bestLoss = best.item<double>();
    s.smoothedLoss = smoothed.item<double>();
    s.trace.clear();
    const auto values = trace.contiguous();
    const double* v = values.data_ptr<double>();
    for (int64_t k = 0; k + 6 < values.numel(); k += 7)
      s.trace.push_back(
          {static_cast<int>(v[k]), v[k + 1], v[k + 2], v[k + 3], v[k + 4], v[k + 5], v[k + 6]});
    s.best.clear();
    for (size_t i = 0; i < s.model().parameters().size(); ++i) {
      torch::Tensor p;
      if (!archive.try_read("best_" + std::to_string(i), p)) break;
      s.best.push_back(p);
    }
  } catch (const c10::Error& e) {
    throw Error(path.string() + ": not a readable Weft checkpoint (" + e.what_without_backtrace() +
                ")");
  }
}

std::vector<UvMap> Trainer::uvMaps(const Clip& clip) const {
  std::vector<UvMap> maps;
  for (int t = 0; t < clip.frameCount(); ++t) maps.push_back(uvMap(clip, t));
  return maps;
}

UvMap Trainer::uvMap(const Clip& clip, int t) const {
  const State& s = *state_;
  torch::NoGradGuard guard;
  const CropTransform& crop = s.prepared.crop;
  const Image mask = clip.mask(t);
  std::vector<float> pos;
  std::vector<int> where;
  for (int y = 0; y < mask.height; ++y)
    for (int x = 0; x < mask.width; ++x) {
      if (mask.at(x, y) < 0.5f) continue;
      pos.push_back(static_cast<float>(((x + 0.5) - crop.x0) * crop.scale / s.halfSize - 1));
      pos.push_back(static_cast<float>(((y + 0.5) - crop.y0) * crop.scale / s.halfSize - 1));
      where.push_back(y * mask.width + x);
    }
  UvMap map = Image::make(mask.width, mask.height, 4);
  const int64_t n = static_cast<int64_t>(where.size());
  if (n > 0) {
    const auto all = torch::from_blob(pos.data(), {n, 2}, torch::kFloat32).to(s.device);
    torch::Tensor uv;
    if (s.fieldSolver()) {
      // The working grid's field, extended past its mask, sampled bilinearly at the pixel centres.
      const auto field = s.field->maps(t, 1)[0].permute({1, 2, 0}).to(torch::kCPU).contiguous();
      Image values = Image::make(crop.size, crop.size, 2);
      std::memcpy(values.pixels.data(), field.data_ptr<float>(),
                  values.pixels.size() * sizeof(float));
      const auto extended =
          tensorOf(extendPastMask(values, s.prepared.frames[t].mask, true), s.device)
              .permute({2, 0, 1});
      namespace F = torch::nn::functional;
      uv = F::grid_sample(extended.unsqueeze(0), all.view({1, 1, n, 2}),
                          F::GridSampleFuncOptions()
                              .mode(torch::kBilinear)
                              .padding_mode(torch::kBorder)
                              .align_corners(false))
               .view({2, n})
               .t();
    } else {
      auto& net = const_cast<uvfit::UvNetwork&>(s.net);
      const uvfit::FrameMaps frame = net->frameMaps(s.frames[t].colour, s.frames[t].proxyMap, t);
      std::vector<torch::Tensor> parts;
      for (int64_t b = 0; b < n; b += 65536)
        parts.push_back(net->forward(all.slice(0, b, std::min(n, b + 65536)), frame));
      uv = torch::cat(parts);
    }
    uv = uv.to(torch::kCPU).contiguous();
    const float* g = uv.data_ptr<float>();
    for (int64_t i = 0; i < n; ++i) {
      // Normalised -> working pixels -> full-resolution pixels of arc length.
      map.pixels[4 * where[i]] =
          static_cast<float>((g[2 * i] * s.halfSize + s.prepared.proxyCentreX) / crop.scale);
      map.pixels[4 * where[i] + 1] =
          static_cast<float>((g[2 * i + 1] * s.halfSize + s.prepared.proxyCentreY) / crop.scale);
      map.pixels[4 * where[i] + 3] = 1;
    }
  }
  return map;
}

}  // namespace weft
