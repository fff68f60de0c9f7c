#include "uvfit/LocalGlobalSystem.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "common/Error.h"

namespace weft::uvfit {

// A 2x2 block of working pixels: corners (x, y), (x+1, y), (x, y+1), (x+1, y+1) as unknowns of
// the clip (-1 where the corner is not garment). An edge on a fold line is cut out of its quad
// and becomes a quad of its own, of corners 0 and 1 only, whose root takes a unit step to
// (length, 0): its local step turns that onto the edge's step, so the edge keeps its length
// (what is seen plus what the fold hides) in whatever direction the map takes across the fold.
struct LocalGlobalSystem::Quad {
  int corner[4];
  Matrix2 root;  // A at the quad's centre
  double weight;
  unsigned char cut = 0;  // bit k: edge kEdges[k] is left out (a fold line's own quad has it)
};

// A flow link: unknown `from` of frame t should equal the bilinear mix of frame t+1's unknowns.
struct LocalGlobalSystem::Link {
  int from;
  int to[4];
  double mix[4];
  double prior;  // flow validity times the agreement of the flow vector with its neighbours
};

namespace {

using Quad = LocalGlobalSystem::Quad;
using Triplets = std::vector<Eigen::Triplet<double>>;

// A fold line's edge counts this much of a seen edge: its length is a guess from the normal's
// turn, and held less firmly the map follows the flow better. On the tuning clips (seed 7) 0.3
// against 1 left the UV error about the same and lowered the temporal error (dress 2.43 px
// against 2.64, T-shirt 1.74 against 1.82; docs/method.md).
constexpr double kFoldWeight = 0.3;

// The quad's edges: two corners and the direction of the step between them (0: x, 1: y).
constexpr int kEdges[4][3] = {{0, 1, 0}, {2, 3, 0}, {0, 2, 1}, {1, 3, 1}};

// Calls f(i, j, direction) for each edge of the quad whose two corners are garment and that is
// not cut out of it (a fold line's edge, which has a quad of its own).
template <typename F>
void forEachEdge(const Quad& quad, F&& f) {
  for (int k = 0; k < 4; ++k) {
    const auto& e = kEdges[k];
    if (quad.corner[e[0]] >= 0 && quad.corner[e[1]] >= 0 && !(quad.cut >> k & 1))
      f(quad.corner[e[0]], quad.corner[e[1]], e[2]);
  }
}

// Column `direction` of A: where the quad's metric takes a unit step along x (0) or y (1).
Eigen::RowVector2d rootColumn(const Quad& quad, int direction) {
  return {quad.root[direction], quad.root[2 + direction]};
}

// R A e_direction: the step along an edge that the isometry asks for.
Eigen::RowVector2d targetStep(const Quad& quad, const Matrix2& R, int direction) {
  const Eigen::RowVector2d a = rootColumn(quad, direction);
  return {R[0] * a[0] + R[1] * a[1], R[2] * a[0] + R[3] * a[1]};
}

// factor.solve(x) for both of x's columns in one pass over the factor: Eigen substitutes one
// right-hand side after the other, reading a frame's factor (megabytes, larger than the cache)
// twice per triangle. The same operations in the same order, so the same result to the bit.
void solveInPlace(const Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>>& factor, UvValues& x) {
  const Eigen::SparseMatrix<double>& L = factor.matrixL().nestedExpression();
  if (!L.isCompressed()) {  // the loops below read a compressed matrix's arrays
    x = factor.solve(x).eval();
    return;
  }
  const Eigen::VectorXd& D = factor.vectorD();
  const auto& P = factor.permutationP().indices();
  const auto& Pinv = factor.permutationPinv().indices();
  const int n = static_cast<int>(x.rows());
  const double* value = L.valuePtr();
  const int* row = L.innerIndexPtr();
  const int* start = L.outerIndexPtr();
  UvValues y(n, 2);
  if (P.size())
    for (int i = 0; i < n; ++i) y.row(P[i]) = x.row(i);
  else
    y = x;
  if (L.nonZeros()) {
    for (int j = 0; j < n; ++j) {  // L y = b, the unit diagonal skipped
      const double a = y(j, 0), b = y(j, 1);
      int k = start[j];
      while (k < start[j + 1] && row[k] <= j) ++k;
      for (int e = k; a != 0 && e < start[j + 1]; ++e) y(row[e], 0) -= a * value[e];
      for (int e = k; b != 0 && e < start[j + 1]; ++e) y(row[e], 1) -= b * value[e];
    }
  }
  for (int j = 0; j < D.size(); ++j) {
    const double inverse = 1 / D[j];
    y(j, 0) = inverse * y(j, 0), y(j, 1) = inverse * y(j, 1);
  }
  if (L.nonZeros()) {
    for (int j = n - 1; j >= 0; --j) {  // L^T x = y
      double a = y(j, 0), b = y(j, 1);
      int k = start[j];
      while (k < start[j + 1] && row[k] <= j) ++k;
      for (; k < start[j + 1]; ++k) a -= value[k] * y(row[k], 0), b -= value[k] * y(row[k], 1);
      y(j, 0) = a, y(j, 1) = b;
    }
  }
  if (Pinv.size())
    for (int i = 0; i < n; ++i) x.row(Pinv[i]) = y.row(i);
  else
    x = y;
}

// Weight of a residual r in the iteratively reweighted least squares of the Huber loss.
double huberWeight(double r, double sigma) {
  return r <= sigma ? 1 : sigma / r;
}

}  // namespace

Matrix2 closestRotation(const Matrix2& S) {
  // The angle maximising tr(R^T S) = cos(a) (S00 + S11) + sin(a) (S10 - S01): along (c, s).
  const double c = S[0] + S[3], s = S[2] - S[1], length = std::hypot(c, s);
  if (!(length > 0)) return {1, 0, 0, 1};
  return {c / length, -s / length, s / length, c / length};
}

Matrix2 metricRoot(double E, double F, double G) {
  const double root = std::sqrt(std::max(0.0, E * G - F * F));
  const double scale = std::sqrt(std::max(1e-300, E + G + 2 * root));
  return {(E + root) / scale, F / scale, F / scale, (G + root) / scale};
}

LocalGlobalSystem::LocalGlobalSystem(const FitSettings& settings, const PreparedClip& prepared,
                                     double half, int threads, const FrameWindow& window)
    : settings_(settings),
      prepared_(prepared),
      window_(window),
      threads_(std::max(1, threads)),
      half_(half) {
  if (window_.count == 0) window_.count = static_cast<int>(prepared.frames.size()) - window_.first;
  flip_ = prepared.orientation < 0 ? -1 : 1;
  proxWeight_ = settings.weightProx / (half_ * half_);
  tmpWeight_ = settings.weightTmp / (half_ * half_);
  buildTerms();
  factorFrames();
}

LocalGlobalSystem::~LocalGlobalSystem() = default;

// The energy's terms, frame by frame in parallel: the quads with their metric roots, the proxy,
// the flow links to the next frame.
void LocalGlobalSystem::buildTerms() {
  const FitSettings& c = settings_;
  const PreparedClip& p = prepared_;
  const int w = p.crop.size, count = window_.count;
  // Unknowns: every garment pixel of every frame; index[t] holds them by working pixel.
  std::vector<std::vector<int>> index(count);
  pixel_.assign(count, {});
#pragma omp parallel for num_threads(threads_) schedule(dynamic, 1)
  for (int t = 0; t < count; ++t) {
    pixel_[t] = garmentPixels(frame(t));
    index[t].assign(size_t(w) * w, -1);
    for (size_t k = 0; k < pixel_[t].size(); ++k) index[t][size_t(pixel_[t][k])] = int(k);
  }
  offset_.assign(1, 0);
  for (int t = 0; t < count; ++t)
    offset_.push_back(offset_.back() + static_cast<int>(pixel_[t].size()));
  // The factors hold the window's frames at once: refuse what would not fit.
  const double needed = localGlobalBytes(unknowns()), memory = machineMemoryBytes();
  if (memory > 0 && needed > 0.7 * memory)
    throw Error("the local/global solver would need about " +
                std::to_string(int(std::ceil(needed / (1 << 30)))) + " GiB for these " +
                std::to_string(count) + " frames (this machine has " +
                std::to_string(int(memory / (1 << 30))) +
                " GiB): set window_frames lower, or use the field solver (preset default)");

  proxy_.resize(unknowns(), 2);
  std::vector<std::vector<Quad>> frameQuads(count);
  std::vector<std::vector<Link>> frameLinks(count);
  prolongation_.resize(count);
#pragma omp parallel for num_threads(threads_) schedule(dynamic, 1)
  for (int t = 0; t < count; ++t) {
    const PreparedFrame& f = frame(t);
    const int first = offset_[t], n = static_cast<int>(pixel_[t].size());
    // The held frame has no proxy term (and may have let its proxy layer go).
    if (held(t))
      proxy_.middleRows(first, n).setZero();
    else {
      UvValues placed = proxyValues(f, pixel_[t], flip_);
      window_.proxyPlacement.apply(placed);
      proxy_.middleRows(first, n) = placed;
    }
    prolongation_[t] = prolongation(t);
    auto at = [&](int x, int y) {
      const int k = x < w && y < w ? index[t][size_t(y) * w + x] : -1;
      return k < 0 ? -1 : first + k;
    };
    for (int y = 0; y + 1 < w && !held(t); ++y)
      for (int x = 0; x + 1 < w; ++x) {
        Quad q{{at(x, y), at(x + 1, y), at(x, y + 1), at(x + 1, y + 1)}, {}, 0, 0};
        bool across = false, down = false;
        forEachEdge(q, [&](int, int, int direction) { (direction ? down : across) = true; });
        if (!across || !down) continue;  // no Jacobian here
        double E = 0, F = 0, G = 0, weight = 0;
        int corners = 0;
        const int cx[4] = {x, x + 1, x, x + 1}, cy[4] = {y, y, y + 1, y + 1};
        for (int k = 0; k < 4; ++k) {
          if (q.corner[k] < 0) continue;
          E += f.metric.at(cx[k], cy[k], 0), F += f.metric.at(cx[k], cy[k], 1);
          G += f.metric.at(cx[k], cy[k], 2), weight += f.metric.at(cx[k], cy[k], 3);
          ++corners;
        }
        q.root = metricRoot(E / corners, F / corners, G / corners);
        // A floor, so that pixels without a usable normal are carried by their neighbours as a
        // membrane rather than left to the weak proxy alone.
        q.weight = c.weightGeo * std::max(weight / corners, 1e-3);
        if (c.foldHiddenPx > 0 && !f.folds.empty()) {
          // Each edge's turn of the normal, in kEdges order (0 where it is not a fold line).
          const float turn[4] = {f.folds.at(x, y, 0), f.folds.at(x, y + 1, 0), f.folds.at(x, y, 1),
                                 f.folds.at(x + 1, y, 1)};
          for (int k = 0; k < 4; ++k) {
            const auto& e = kEdges[k];
            if (!(turn[k] > 0) || q.corner[e[0]] < 0 || q.corner[e[1]] < 0) continue;
            q.cut |= 1 << k;
            const double seen = std::hypot(q.root[e[2]], q.root[2 + e[2]]);
            frameQuads[t].push_back({{q.corner[e[0]], q.corner[e[1]], -1, -1},
                                     {seen + c.foldHiddenPx * turn[k], 0, 0, 0},
                                     kFoldWeight * q.weight});
          }
        }
        frameQuads[t].push_back(q);
      }

    // Flow links to the next frame, with occluded and unreliable vectors left out.
    if (t + 1 >= count || f.flow.empty() || c.weightTmp <= 0) continue;
    std::vector<double> nx, ny;
    for (int k = 0; k < n; ++k) {
      const int x = pixel_[t][k] % w, y = pixel_[t][k] / w;
      const float valid = f.flowValid.at(x, y);
      if (!(valid > 0)) continue;
      const double fx = f.flow.at(x, y, 0), fy = f.flow.at(x, y, 1);
      // Agreement with the neighbours' median vector: a vector unlike the cloth around it
      // (a hand's, or an error of the flow) counts less from the start.
      nx.clear(), ny.clear();
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int ax = x + dx, ay = y + dy;
          if ((dx || dy) && ax >= 0 && ay >= 0 && ax < w && ay < w &&
              index[t][size_t(ay) * w + ax] >= 0 && f.flowValid.at(ax, ay) > 0)
            nx.push_back(f.flow.at(ax, ay, 0)), ny.push_back(f.flow.at(ax, ay, 1));
        }
      double agreement = 1;
      if (nx.size() >= 3) {
        std::nth_element(nx.begin(), nx.begin() + nx.size() / 2, nx.end());
        std::nth_element(ny.begin(), ny.begin() + ny.size() / 2, ny.end());
        agreement =
            huberWeight(std::hypot(fx - nx[nx.size() / 2], fy - ny[ny.size() / 2]), c.tmpRobustPx);
      }
      Link link{first + k, {-1, -1, -1, -1}, {}, valid * agreement};
      if (!landOnGarment(index[t + 1], w, x + fx, y + fy, link.to, link.mix)) continue;
      for (int& to : link.to)
        if (to >= 0) to += offset_[t + 1];
      frameLinks[t].push_back(link);
    }
  }
  size_t quadCount = 0, linkCount = 0;
  for (int t = 0; t < count; ++t)
    quadCount += frameQuads[t].size(), linkCount += frameLinks[t].size();
  quads_.reserve(quadCount);
  links_.reserve(linkCount);
  for (int t = 0; t < count; ++t) {
    quadStart_.push_back(static_cast<int>(quads_.size()));
    linkStart_.push_back(static_cast<int>(links_.size()));
    quads_.insert(quads_.end(), frameQuads[t].begin(), frameQuads[t].end());
    links_.insert(links_.end(), frameLinks[t].begin(), frameLinks[t].end());
    std::vector<Quad>().swap(frameQuads[t]);
    std::vector<Link>().swap(frameLinks[t]);
  }
  quadStart_.push_back(static_cast<int>(quads_.size()));
  linkStart_.push_back(static_cast<int>(links_.size()));
}

// Frame t's coarse hats at its unknowns: bilinear weights of the kCoarseSide x kCoarseSide nodes
// spread over the working grid.
LocalGlobalSystem::SparseMatrix LocalGlobalSystem::prolongation(int t) const {
  const int w = prepared_.crop.size;
  Triplets weights;
  for (size_t k = 0; k < pixel_[t].size() && !held(t); ++k) {
    const double gx = (pixel_[t][k] % w) * (kCoarseSide - 1.0) / (w - 1),
                 gy = (pixel_[t][k] / w) * (kCoarseSide - 1.0) / (w - 1);
    const int x0 = std::min(static_cast<int>(gx), kCoarseSide - 2),
              y0 = std::min(static_cast<int>(gy), kCoarseSide - 2);
    const double ax = gx - x0, ay = gy - y0;
    for (int j = 0; j < 4; ++j) {
      const double weight = ((j & 1) ? ax : 1 - ax) * ((j >> 1) ? ay : 1 - ay);
      if (weight != 0)
        weights.push_back(
            {static_cast<int>(k), (y0 + (j >> 1)) * kCoarseSide + x0 + (j & 1), weight});
    }
  }
  SparseMatrix P(static_cast<int>(pixel_[t].size()), kCoarseNodes);
  P.setFromTriplets(weights.begin(), weights.end());
  return P;
}

// Each frame's block of the clip's matrix (its quads, its proxy, its links' sources and the
// previous frame's links' targets), factored; and the coarse system P^T K P, block tridiagonal
// since frames couple only to their neighbours, factored once.
//
// A link's target is a bilinear mix of four pixels, whose exact block m m^T joins them all: on
// the 82-frame dress that took the factors from 0.43 to 0.74 million entries a frame. The block
// holds the lumped diag(m) instead, which is larger (diag(m) - m m^T is a weighted Laplacian),
// so each frame's solve minimises a majoriser of the energy (solveFrame): the energy still
// falls, and the factors took half the time with the iterations as many.
void LocalGlobalSystem::factorFrames() {
  const int count = frames();
  factors_.resize(count);
  std::vector<Eigen::MatrixXd> diagonal(count), next(count);
#pragma omp parallel for num_threads(threads_) schedule(dynamic, 1)
  for (int t = 0; t < count; ++t) {
    if (held(t)) {  // no unknowns of its own to solve: it reaches the coarse system nowhere
      diagonal[t] = Eigen::MatrixXd::Zero(kCoarseNodes, kCoarseNodes);
      next[t] = Eigen::MatrixXd::Zero(kCoarseNodes, kCoarseNodes);
      continue;
    }
    const int first = offset_[t], n = offset_[t + 1] - first;
    Triplets own, cross;
    for (int q = quadStart_[t]; q < quadStart_[t + 1]; ++q) {
      const double s = quads_[q].weight;
      forEachEdge(quads_[q], [&](int i, int j, int) {
        i -= first, j -= first;
        own.insert(own.end(), {{i, i, s}, {j, j, s}, {i, j, -s}, {j, i, -s}});
      });
    }
    for (int k = 0; k < n; ++k) own.push_back({k, k, proxWeight_});
    for (int l = linkStart_[t]; l < linkStart_[t + 1]; ++l) {
      const Link& link = links_[l];
      const double s = tmpWeight_ * link.prior;
      own.push_back({link.from - first, link.from - first, s});
      for (int a = 0; a < 4; ++a)
        if (link.to[a] >= 0)
          cross.push_back({link.from - first, link.to[a] - offset_[t + 1], -s * link.mix[a]});
    }
    if (t > 0)
      for (int l = linkStart_[t - 1]; l < linkStart_[t]; ++l) {
        const Link& link = links_[l];
        const double s = tmpWeight_ * link.prior;
        for (int a = 0; a < 4; ++a)
          if (link.to[a] >= 0)
            own.push_back({link.to[a] - first, link.to[a] - first, s * link.mix[a]});
      }
    SparseMatrix block(n, n);
    block.setFromTriplets(own.begin(), own.end());
    factors_[t] = std::make_unique<Factor>(block);
    if (count == 1) continue;
    const SparseMatrix& P = prolongation_[t];
    diagonal[t] = Eigen::MatrixXd(P.transpose() * block * P);
    if (t + 1 < count) {
      SparseMatrix coupling(n, offset_[t + 2] - offset_[t + 1]);
      coupling.setFromTriplets(cross.begin(), cross.end());
      next[t] = Eigen::MatrixXd(P.transpose() * coupling * prolongation_[t + 1]);
    }
  }
  for (int t = 0; t < count; ++t)
    if (factors_[t] && factors_[t]->info() != Eigen::Success)
      throw Error("the local/global system of frame " + std::to_string(window_.first + t) +
                  " could not be factored (its garment has no usable pixels)");
  factorizations_ += count - (window_.held ? 1 : 0);
  if (count == 1) return;

  Triplets triplets;
  for (int t = 0; t < count; ++t) {
    // A node no pixel reaches gets a unit diagonal, and one that a few pixels barely reach a
    // ridge, so that round-off cannot make the matrix indefinite (a ridge only damps the
    // correction: the energy still falls).
    const double ridge = 1e-6 * diagonal[t].diagonal().maxCoeff();
    for (int a = 0; a < kCoarseNodes; ++a)
      for (int b = 0; b < kCoarseNodes; ++b) {
        const int ta = t * kCoarseNodes + a, tb = t * kCoarseNodes + b;
        const double d = diagonal[t](a, b) + (a == b ? (diagonal[t](a, a) == 0 ? 1 : ridge) : 0);
        triplets.push_back({ta, tb, d});
        if (t + 1 < count && next[t](a, b) != 0) {
          triplets.push_back({ta, tb + kCoarseNodes, next[t](a, b)});
          triplets.push_back({tb + kCoarseNodes, ta, next[t](a, b)});
        }
      }
  }
  SparseMatrix matrix(count * kCoarseNodes, count * kCoarseNodes);
  matrix.setFromTriplets(triplets.begin(), triplets.end());
  coarse_ = std::make_unique<Factor>(matrix);
  ++factorizations_;
  if (coarse_->info() != Eigen::Success)
    throw Error("the local/global solver's coarse system could not be factored");
}

Eigen::RowVector2d LocalGlobalSystem::miss(const Link& link, const UvValues& x) const {
  Eigen::RowVector2d d = x.row(link.from);
  for (int j = 0; j < 4; ++j)
    if (link.to[j] >= 0) d -= link.mix[j] * x.row(link.to[j]);
  return d;
}

// Minus half the gradient of the energy at x with the local step's rotations and offsets fixed,
// frame by frame: each frame's rows from its quads, its proxy, its links to the next frame and
// those from the previous one.
UvValues LocalGlobalSystem::residual(const UvValues& x, const std::vector<Matrix2>& rotation,
                                     const UvValues& offsets) const {
  UvValues r = proxWeight_ * (proxy_ - x);
#pragma omp parallel for num_threads(threads_) schedule(dynamic, 1)
  for (int t = 0; t < frames(); ++t) {
    for (int q = quadStart_[t]; q < quadStart_[t + 1]; ++q) {
      const Quad& quad = quads_[q];
      forEachEdge(quad, [&](int i, int j, int direction) {
        const Eigen::RowVector2d m =
            quad.weight * (x.row(j) - x.row(i) - targetStep(quad, rotation[q], direction));
        r.row(j) -= m;
        r.row(i) += m;
      });
    }
    for (int l = linkStart_[t]; l < linkStart_[t + 1]; ++l)
      r.row(links_[l].from) -= tmpWeight_ * links_[l].prior * (miss(links_[l], x) - offsets.row(l));
    if (t > 0)
      for (int l = linkStart_[t - 1]; l < linkStart_[t]; ++l) {
        const Link& link = links_[l];
        const Eigen::RowVector2d d = tmpWeight_ * link.prior * (miss(link, x) - offsets.row(l));
        for (int j = 0; j < 4; ++j)
          if (link.to[j] >= 0) r.row(link.to[j]) += link.mix[j] * d;
      }
  }
  return r;
}

void LocalGlobalSystem::coarseCorrection(const std::vector<Matrix2>& rotation,
                                         const UvValues& offsets, UvValues& x) const {
  const UvValues r = residual(x, rotation, offsets);
  UvValues rc(frames() * kCoarseNodes, 2);
#pragma omp parallel for num_threads(threads_) schedule(dynamic, 1)
  for (int t = 0; t < frames(); ++t)
    rc.middleRows(t * kCoarseNodes, kCoarseNodes) =
        prolongation_[t].transpose() * r.middleRows(offset_[t], offset_[t + 1] - offset_[t]);
  const UvValues step = coarse_->solve(rc);
#pragma omp parallel for num_threads(threads_) schedule(dynamic, 1)
  for (int t = 0; t < frames(); ++t)
    x.middleRows(offset_[t], offset_[t + 1] - offset_[t]) +=
        prolongation_[t] * step.middleRows(t * kCoarseNodes, kCoarseNodes);
}

void LocalGlobalSystem::rotations(const UvValues& x, std::vector<Matrix2>& rotation) const {
  rotation.resize(quads_.size());
  const int64_t count = static_cast<int64_t>(quads_.size());
#pragma omp parallel for num_threads(threads_) schedule(static)
  for (int64_t q = 0; q < count; ++q) {
    const Quad& quad = quads_[q];
    Matrix2 S{0, 0, 0, 0};  // sum over edges of (x_j - x_i) (A e_dir)^T
    forEachEdge(quad, [&](int i, int j, int direction) {
      const double du = x(j, 0) - x(i, 0), dv = x(j, 1) - x(i, 1);
      const Eigen::RowVector2d a = rootColumn(quad, direction);
      S[0] += du * a[0], S[1] += du * a[1], S[2] += dv * a[0], S[3] += dv * a[1];
    });
    rotation[q] = closestRotation(S);
  }
}

// A link's loss is the truncated quadratic min(|d|^2, tau^2) of its miss d: the least of
// |d - s|^2 + tau^2 [s != 0] over an offset s, which is 0 while |d| <= tau and d beyond, where the
// link lets go. With the offsets fixed the links are plain least squares, so the clip's matrix
// never changes while a link that misses by far (a hand's flow) pulls with no force at all; a
// Huber loss, tried first, still pulled with a force of tau and, made small enough for an arm
// across the T-shirt, weakened every link of the clip (docs/method.md).
UvValues LocalGlobalSystem::linkOffsets(const UvValues& x) const {
  const double tau = settings_.tmpRobustPx;
  UvValues offsets(links_.size(), 2);
  const int64_t count = static_cast<int64_t>(links_.size());
#pragma omp parallel for num_threads(threads_) schedule(static)
  for (int64_t l = 0; l < count; ++l) {
    const Eigen::RowVector2d d = miss(links_[l], x);
    offsets.row(l) = d.norm() > tau ? d : Eigen::RowVector2d::Zero();
  }
  return offsets;
}

// Frame t's block of the global step with its neighbours as they are: the geometric targets R A,
// the proxy, and the flow links to t+1 and from t-1 with their offsets. The block's matrix lumps
// the links' targets (factorFrames), so the right-hand side adds (diag(m) - m m^T) x: the solve
// is then the exact minimum of a quadratic that touches the energy at x and lies above it.
void LocalGlobalSystem::solveFrame(int t, const std::vector<Matrix2>& rotation,
                                   const UvValues& offsets, UvValues& x) const {
  const int first = offset_[t], n = offset_[t + 1] - offset_[t];
  UvValues b = proxWeight_ * proxy_.middleRows(first, n);
  for (int q = quadStart_[t]; q < quadStart_[t + 1]; ++q) {
    const Quad& quad = quads_[q];
    forEachEdge(quad, [&](int i, int j, int direction) {
      const Eigen::RowVector2d g = quad.weight * targetStep(quad, rotation[q], direction);
      b.row(j - first) += g;
      b.row(i - first) -= g;
    });
  }
  for (int l = linkStart_[t]; l < linkStart_[t + 1]; ++l) {  // to frame t+1
    const Link& link = links_[l];
    Eigen::RowVector2d target = offsets.row(l);
    for (int j = 0; j < 4; ++j)
      if (link.to[j] >= 0) target += link.mix[j] * x.row(link.to[j]);
    b.row(link.from - first) += tmpWeight_ * link.prior * target;
  }
  if (t > 0)
    for (int l = linkStart_[t - 1]; l < linkStart_[t]; ++l) {  // from frame t-1
      const Link& link = links_[l];
      // The miss (source minus where the link lands in frame t now) less its offset, plus each
      // target's own value: the exact block's pull on it and the lumping's correction together.
      const Eigen::RowVector2d d = miss(link, x) - offsets.row(l);
      for (int j = 0; j < 4; ++j)
        if (link.to[j] >= 0)
          b.row(link.to[j] - first) +=
              tmpWeight_ * link.prior * link.mix[j] * (d + x.row(link.to[j]));
    }
  solveInPlace(*factors_[t], b);
  x.middleRows(first, n) = b;
}

void LocalGlobalSystem::globalStep(const std::vector<Matrix2>& rotation, const UvValues& offsets,
                                   UvValues& x) const {
  // Red-black block Gauss-Seidel: the same result on any number of threads; for one frame, the
  // exact solve.
  for (int colour = 0; colour < 2; ++colour) {
    const int half = (frames() - colour + 1) / 2;
#pragma omp parallel for num_threads(threads_) schedule(dynamic, 1)
    for (int k = 0; k < half; ++k)
      if (!held(2 * k + colour)) solveFrame(2 * k + colour, rotation, offsets, x);
  }
  if (coarse_) coarseCorrection(rotation, offsets, x);
}

FitStep LocalGlobalSystem::losses(const UvValues& x, const std::vector<Matrix2>& rotation) const {
  // Per frame, then summed in frame order: the same sums on any number of threads.
  std::vector<std::array<double, 3>> sums(frames(), {0, 0, 0});
  const double tau = settings_.tmpRobustPx;
#pragma omp parallel for num_threads(threads_) schedule(dynamic, 1)
  for (int t = 0; t < frames(); ++t) {
    double geo = 0, tmp = 0;
    for (int q = quadStart_[t]; q < quadStart_[t + 1]; ++q) {
      const Quad& quad = quads_[q];
      forEachEdge(quad, [&](int i, int j, int direction) {
        geo += quad.weight *
               (x.row(j) - x.row(i) - targetStep(quad, rotation[q], direction)).squaredNorm();
      });
    }
    for (int l = linkStart_[t]; l < linkStart_[t + 1]; ++l)
      tmp += links_[l].prior * std::min(miss(links_[l], x).squaredNorm(), tau * tau);
    const int first = offset_[t], n = offset_[t + 1] - first;
    const double prox =
        held(t) ? 0 : (x.middleRows(first, n) - proxy_.middleRows(first, n)).squaredNorm();
    sums[t] = {geo, prox, tmp};
  }
  double geo = 0, prox = 0, tmp = 0;
  for (const auto& s : sums) geo += s[0], prox += s[1], tmp += s[2];
  // Means over the window's garment pixels but the held frame's; L_prox and L_tmp in normalised
  // units, as elsewhere.
  const double n = std::max(1, unknowns() - (window_.held ? offset_[1] : 0)), h2 = half_ * half_;
  FitStep out;
  out.geo = geo / n;
  out.prox = prox / (n * h2);
  out.tmp = tmp / (n * h2);
  out.total = out.geo + settings_.weightProx * out.prox + settings_.weightTmp * out.tmp;
  return out;
}

}  // namespace weft::uvfit
