#include "uvfit/FieldSolver.h"

#include <algorithm>
#include <cstring>

#include "uvfit/Losses.h"

namespace weft::uvfit {

FieldSolver::FieldSolver(const SolverInputs& inputs)
    : in_(inputs), halfSize_(halfSizeOf(inputs.prepared)) {
  const PreparedClip& prepared = in_.prepared;
  const torch::Device device = in_.device;
  const int w = prepared.crop.size, frameCount = static_cast<int>(prepared.frames.size());
  {
    torch::Tensor proxies = torch::empty({frameCount, 2, w, w});
    for (int t = 0; t < frameCount; ++t) proxies[t].copy_(proxyMap(in_, t)[0]);
    field_ = UvField(proxies.to(device), in_.settings.fieldLevels);
  }
  // 32-bit indices, as a long clip keeps these for every frame (FitSettings::validate keeps a
  // window's map values below 2^31).
  auto indices = [&](std::vector<int32_t>& v) {
    return torch::from_blob(v.data(), {int64_t(v.size())}, torch::kInt).clone().to(device);
  };
  auto floats = [&](std::vector<float>& v, int64_t columns) {
    return torch::from_blob(v.data(), {int64_t(v.size()) / columns, columns}, torch::kFloat32)
        .clone()
        .to(device);
  };
  for (int t = 0; t < frameCount; ++t) {
    PreparedFrame& f = in_.prepared.frames[t];
    auto inside = [&](int x, int y) {
      return x >= 0 && y >= 0 && x < w && y < w && f.mask.at(x, y) >= 0.5f;
    };
    std::vector<int32_t> xFrom, yFrom, garment, tmpFrom, corner;
    std::vector<float> metric, proxyU, proxyV, weights[4], valid;
    for (int y = 0; y < w; ++y)
      for (int x = 0; x < w; ++x) {
        if (!inside(x, y)) continue;
        const int32_t i = y * w + x;
        garment.push_back(i);
        proxyU.push_back(
            static_cast<float>((f.proxy.at(x, y, 0) - prepared.proxyCentreX) / halfSize_));
        proxyV.push_back(
            static_cast<float>((f.proxy.at(x, y, 1) - prepared.proxyCentreY) / halfSize_));
        // Every garment pixel with a neighbour each way has a Jacobian, so none is left free.
        const bool right = inside(x + 1, y), below = inside(x, y + 1);
        if ((right || inside(x - 1, y)) && (below || inside(x, y - 1))) {
          xFrom.push_back(right ? i : i - 1), yFrom.push_back(below ? i : i - w);
          for (int c = 0; c < 3; ++c) metric.push_back(f.metric.at(x, y, c));
          metric.push_back(geoWeight(f, x, y, in_.settings.geoRelative));
        }
        if (t + 1 < frameCount && !f.flow.empty() && f.flowValid.at(x, y) > 0) {
          // Pixel centres sit at the integer positions of the grid's index space.
          const float px = std::clamp(x + f.flow.at(x, y, 0), 0.0f, w - 1.0f);
          const float py = std::clamp(y + f.flow.at(x, y, 1), 0.0f, w - 1.0f);
          const int x0 = std::min(int(px), w - 2), y0 = std::min(int(py), w - 2);
          const float ax = px - x0, ay = py - y0;
          tmpFrom.push_back(i);
          corner.push_back(y0 * w + x0);
          const float weight[4] = {(1 - ax) * (1 - ay), ax * (1 - ay), (1 - ax) * ay, ax * ay};
          for (int k = 0; k < 4; ++k) weights[k].push_back(weight[k]);
          valid.push_back(f.flowValid.at(x, y));
        }
      }
    FramePixels p;
    p.xFrom = indices(xFrom), p.yFrom = indices(yFrom);
    p.metric = floats(metric, 4);
    p.garment = indices(garment);
    p.proxyU = floats(proxyU, 1).view({-1}), p.proxyV = floats(proxyV, 1).view({-1});
    p.tmpFrom = indices(tmpFrom), p.tmpCorner = indices(corner);
    for (int k = 0; k < 4; ++k) p.tmpWeight[k] = floats(weights[k], 1).view({-1});
    p.tmpValid = floats(valid, 1).view({-1});
    frames_.push_back(std::move(p));
    f.releaseSolverLayers();  // the frame's pixels above are this solver's copy
  }
}

StepLosses FieldSolver::losses(bool warmup) {
  const FitSettings& c = in_.settings;
  const PreparedClip& prepared = in_.prepared;
  // A window of consecutive frames, all of their garment pixels: L_tmp pairs each frame with the
  // next.
  const int64_t frameCount = field_->frameCount(),
                count = std::min<int64_t>(frameCount, c.fieldFrames);
  const int64_t first =
      torch::randint(0, frameCount - count + 1, {1}, in_.generator).item<int64_t>();
  const int64_t w = prepared.crop.size, plane = w * w;
  // Every pixel the losses read, in one gather per coordinate: each gather's backward fills the
  // window's whole maps, so one of each is much cheaper than one per use. The parts, in order:
  enum Part { Garment, XTo, XFrom, YTo, YFrom, TmpFrom, Corner0, Parts = Corner0 + 4 };
  std::vector<torch::Tensor> pieces[Parts], metric, proxyU, proxyV, tmpWeight[4], tmpValid;
  const bool temporal = !warmup && c.weightTmp > 0;
  for (int64_t k = 0; k < count; ++k) {
    const FramePixels& p = frames_[first + k];
    const int64_t u = 2 * k * plane;  // frame k's u plane in the window's maps; v follows it
    pieces[Garment].push_back(p.garment + u);
    pieces[XTo].push_back(p.xFrom + (u + 1));
    pieces[XFrom].push_back(p.xFrom + u);
    pieces[YTo].push_back(p.yFrom + (u + w));
    pieces[YFrom].push_back(p.yFrom + u);
    proxyU.push_back(p.proxyU);
    proxyV.push_back(p.proxyV);
    metric.push_back(p.metric);
    if (temporal && k + 1 < count) {
      pieces[TmpFrom].push_back(p.tmpFrom + u);
      const int64_t next = u + 2 * plane;  // frame k + 1's u plane
      const int64_t offsets[4] = {0, 1, w, w + 1};
      for (int j = 0; j < 4; ++j) {
        pieces[Corner0 + j].push_back(p.tmpCorner + (next + offsets[j]));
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
  const auto flat = field_->maps(first, count).reshape({-1});
  const auto us = flat.index_select(0, index).split_with_sizes(sizes);
  const auto vs = flat.index_select(0, index + plane).split_with_sizes(sizes);
  auto at = [&](int part) { return UvBatch{us[part], vs[part]}; };

  const auto prox = proximityLoss(at(Garment), {torch::cat(proxyU), torch::cat(proxyV)});
  StepLosses out{(warmup ? 1.0 : c.weightProx) * prox, {}, sizes[Garment]};
  out.values.prox = prox.item<double>();
  if (warmup) return out;
  // J by differences of one working pixel, as the network's finite-difference Jacobian.
  const Jacobian J{(us[XTo] - us[XFrom]) * halfSize_, (us[YTo] - us[YFrom]) * halfSize_,
                   (vs[XTo] - vs[XFrom]) * halfSize_, (vs[YTo] - vs[YFrom]) * halfSize_};
  const auto m = torch::cat(metric);
  const auto geoLoss =
      geometricLoss(J, m.select(1, 0), m.select(1, 1), m.select(1, 2), m.select(1, 3), c.geoTerms);
  const auto z = orientationLoss(J, prepared.orientation);
  out.total = out.total + c.weightGeo * geoLoss + c.weightZ * z;
  out.values.geo = geoLoss.item<double>();
  out.values.z = z.item<double>();
  if (temporal && sizes[TmpFrom] > 0) {
    UvBatch next;  // bilinear between the next frame's four pixels around x + flow
    for (int j = 0; j < 4; ++j) {
      const auto w = torch::cat(tmpWeight[j]);
      const UvBatch corner = at(Corner0 + j);
      next.u = j ? next.u + corner.u * w : corner.u * w;
      next.v = j ? next.v + corner.v * w : corner.v * w;
    }
    const auto tmp =
        temporalLoss(at(TmpFrom), next, torch::cat(tmpValid), c.tmpRobustPx / halfSize_);
    out.total = out.total + c.weightTmp * tmp;
    out.values.tmp = tmp.item<double>();
  }
  return out;
}

torch::Tensor FieldSolver::query(int t, const torch::Tensor& positions) {
  const PreparedClip& prepared = in_.prepared;
  const int64_t size = prepared.crop.size;
  const auto field = field_->maps(t, 1)[0].permute({1, 2, 0}).to(torch::kCPU).contiguous();
  Image values = Image::make(size, size, 2);
  std::memcpy(values.pixels.data(), field.data_ptr<float>(), values.pixels.size() * sizeof(float));
  return sampleWorkingMap(values, prepared.frames[t].mask, positions, in_.device);
}

}  // namespace weft::uvfit
