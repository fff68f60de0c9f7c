#include "uvfit/LocalGlobalSolver.h"

#include <ATen/Parallel.h>
#include <unistd.h>

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>

#include "common/Error.h"

namespace weft::uvfit {

namespace {

using SparseMatrix = Eigen::SparseMatrix<double>;
using Factor = Eigen::SimplicialLDLT<SparseMatrix>;
using Values = Eigen::Matrix<double, Eigen::Dynamic, 2>;  // (u, v') per unknown
using Pair = Eigen::Array<double, 1, 2>;                  // one value per column of Values

// A 2x2 block of working pixels: corners (x, y), (x+1, y), (x, y+1), (x+1, y+1) as unknowns of
// the clip (-1 where the corner is not garment).
struct Quad {
  int corner[4];
  Matrix2 root;  // A at the quad's centre
  double weight;
};
// The quad's edges: two corners and the direction of the step between them (0: x, 1: y).
constexpr int kEdges[4][3] = {{0, 1, 0}, {2, 3, 0}, {0, 2, 1}, {1, 3, 1}};

// Calls f(i, j, direction) for each edge of the quad whose two corners are garment.
template <typename F>
void forEachEdge(const Quad& quad, F&& f) {
  for (const auto& e : kEdges)
    if (quad.corner[e[0]] >= 0 && quad.corner[e[1]] >= 0)
      f(quad.corner[e[0]], quad.corner[e[1]], e[2]);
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

// A flow link: unknown `from` of frame t should equal the bilinear mix of frame t+1's unknowns.
struct Link {
  int from;
  int to[4];
  double mix[4];
  double prior;  // flow validity times the agreement of the flow vector with its neighbours
};

// What checkpoints save: the unknowns (the trainer's trace holds the losses).
struct State : torch::nn::Module {
  explicit State(int64_t unknowns) {
    uv = register_buffer("uv", torch::zeros({unknowns, 2}, torch::kFloat64));
  }
  torch::Tensor uv;
};

double huber(double r, double sigma) {
  return r <= sigma ? r * r : 2 * sigma * r - sigma * sigma;
}

// Weight of a residual r in the iteratively reweighted least squares of the Huber loss.
double huberWeight(double r, double sigma) {
  return r <= sigma ? 1 : sigma / r;
}

}  // namespace

Matrix2 closestRotation(const Matrix2& S) {
  const double angle = std::atan2(S[2] - S[1], S[0] + S[3]);
  const double c = std::cos(angle), s = std::sin(angle);
  return {c, -s, s, c};
}

Matrix2 metricRoot(double E, double F, double G) {
  const double root = std::sqrt(std::max(0.0, E * G - F * F));
  const double scale = std::sqrt(std::max(1e-300, E + G + 2 * root));
  return {(E + root) / scale, F / scale, F / scale, (G + root) / scale};
}

struct LocalGlobalSolver::System {
  explicit System(const SolverInputs& in) : inputs(in) {}

  SolverInputs inputs;
  double half = 128;  // working pixels per normalised unit
  double flip = 1;    // v' = flip * v keeps every target a rotation (the proxy's orientation)
  double proxWeight = 0, tmpWeight = 0;
  std::vector<int> offset;              // frame t's unknowns start here; offset.back() = all
  std::vector<std::vector<int>> pixel;  // frame t's unknowns: their working index y * W + x
  Values proxy;
  std::vector<Quad> quads;     // in the order of their frames
  std::vector<int> quadStart;  // frame t's quads: quadStart[t] to quadStart[t+1]
  std::vector<Link> links;     // in the order of their frames
  std::vector<int> linkStart;  // frame t's links to t+1: linkStart[t] to linkStart[t+1]
  std::vector<std::unique_ptr<Factor>> factors;  // per frame: its block of the clip's matrix
  // The coarse space: per frame, bilinear hats on kCoarseSide x kCoarseSide nodes over the
  // working grid. Its exact solve moves what the frame-by-frame solve moves slowly: a stretch
  // or turn that every frame needs alike, which the flow links resist one frame at a time.
  static constexpr int kCoarseSide = 8, kCoarseNodes = kCoarseSide * kCoarseSide;
  std::unique_ptr<Factor> coarse;
  int factorizations = 0;
  std::shared_ptr<State> state;

  int frames() const { return static_cast<int>(pixel.size()); }
  int unknowns() const { return offset.back(); }

  Values current() const {
    const torch::Tensor uv = state->uv.to(torch::kCPU).contiguous();
    Values x(unknowns(), 2);
    const double* p = uv.data_ptr<double>();
    for (int i = 0; i < unknowns(); ++i) x(i, 0) = p[2 * i], x(i, 1) = p[2 * i + 1];
    return x;
  }
  void store(const Values& x) {
    torch::Tensor uv = torch::empty({unknowns(), 2}, torch::kFloat64);
    double* p = uv.data_ptr<double>();
    for (int i = 0; i < unknowns(); ++i) p[2 * i] = x(i, 0), p[2 * i + 1] = x(i, 1);
    state->uv.set_data(uv);
  }
  Eigen::RowVector2d miss(const Link& link, const Values& x) const {
    Eigen::RowVector2d d = x.row(link.from);
    for (int j = 0; j < 4; ++j)
      if (link.to[j] >= 0) d -= link.mix[j] * x.row(link.to[j]);
    return d;
  }

  // Frame-local coarse nodes and weights of working pixel `at` (y * W + x).
  void coarseOf(int at, int node[4], double weight[4]) const {
    const int w = inputs.prepared.crop.size;
    const double gx = (at % w) * (kCoarseSide - 1.0) / (w - 1),
                 gy = (at / w) * (kCoarseSide - 1.0) / (w - 1);
    const int x0 = std::min(static_cast<int>(gx), kCoarseSide - 2),
              y0 = std::min(static_cast<int>(gy), kCoarseSide - 2);
    const double ax = gx - x0, ay = gy - y0;
    for (int k = 0; k < 4; ++k) {
      node[k] = (y0 + (k >> 1)) * kCoarseSide + x0 + (k & 1);
      weight[k] = ((k & 1) ? ax : 1 - ax) * ((k >> 1) ? ay : 1 - ay);
    }
  }
  int frameOf(int unknown) const {
    return static_cast<int>(std::upper_bound(offset.begin(), offset.end(), unknown) -
                            offset.begin()) -
           1;
  }

  void build();
  void buildCoarse();
  Values residual(const Values& x, const std::vector<Matrix2>& rotation,
                  const Values& shrunk) const;
  void coarseCorrection(const std::vector<Matrix2>& rotation, const Values& shrunk,
                        Values& x) const;
  std::vector<Matrix2> rotations(const Values& x) const;
  Values shrunkMisses(const Values& x) const;
  void solveFrame(int t, const std::vector<Matrix2>& rotation, const Values& shrunk,
                  Values& x) const;
  FitStep losses(const Values& x, const std::vector<Matrix2>& rotation) const;
};

void LocalGlobalSolver::System::build() {
  const FitSettings& c = inputs.settings;
  const PreparedClip& p = inputs.prepared;
  const int w = p.crop.size, count = static_cast<int>(p.frames.size());
  half = halfSizeOf(p);
  flip = p.orientation < 0 ? -1 : 1;
  proxWeight = c.weightProx / (half * half);
  tmpWeight = c.weightTmp / (half * half);
  // Unknowns: every garment pixel of every frame.
  std::vector<std::vector<int>> index(count, std::vector<int>(size_t(w) * w, -1));
  offset.assign(1, 0);
  pixel.resize(count);
  for (int t = 0; t < count; ++t) {
    for (int y = 0; y < w; ++y)
      for (int x = 0; x < w; ++x)
        if (p.frames[t].mask.at(x, y) >= 0.5f) {
          index[t][size_t(y) * w + x] = offset.back() + static_cast<int>(pixel[t].size());
          pixel[t].push_back(y * w + x);
        }
    offset.push_back(offset.back() + static_cast<int>(pixel[t].size()));
  }
  // The factors hold the whole clip at once: about 1.1 kB per garment pixel (measured on the
  // 82-frame dress: 1.9 GB at its peak for 1.67 million pixels). Refuse what would not fit.
  const double needed = 1100.0 * unknowns(),
               memory = double(sysconf(_SC_PHYS_PAGES)) * double(sysconf(_SC_PAGE_SIZE));
  if (memory > 0 && needed > 0.7 * memory)
    throw Error("the local/global solver would need about " +
                std::to_string(int(std::ceil(needed / (1 << 30)))) + " GiB for these " +
                std::to_string(count) + " frames (this machine has " +
                std::to_string(int(memory / (1 << 30))) +
                " GiB): fit a shorter range of frames, or use the field solver (preset default)");
  proxy.resize(unknowns(), 2);
  for (int t = 0; t < count; ++t)
    for (size_t k = 0; k < pixel[t].size(); ++k) {
      const int x = pixel[t][k] % w, y = pixel[t][k] / w;
      proxy(offset[t] + k, 0) = p.frames[t].proxy.at(x, y, 0);
      proxy(offset[t] + k, 1) = flip * p.frames[t].proxy.at(x, y, 1);
    }

  // Frame t's matrices are complete once its own flow links are made (those of frame t-1 into
  // it came before): each is factored then and its triplets freed, so memory holds one frame's.
  std::vector<Eigen::Triplet<double>> geometric, flowShare, nextShare;
  std::vector<SparseMatrix> blocks;
  auto factorFrame = [&](int t) {
    const int n = static_cast<int>(pixel[t].size());
    flowShare.insert(flowShare.end(), geometric.begin(), geometric.end());
    blocks.emplace_back(n, n);
    blocks.back().setFromTriplets(flowShare.begin(), flowShare.end());
    geometric.clear();
    flowShare.swap(nextShare);
    nextShare.clear();
  };
  for (int t = 0; t < count; ++t) {
    const PreparedFrame& f = p.frames[t];
    linkStart.push_back(static_cast<int>(links.size()));
    quadStart.push_back(static_cast<int>(quads.size()));
    auto at = [&](int x, int y) { return x < w && y < w ? index[t][size_t(y) * w + x] : -1; };
    for (int y = 0; y + 1 < w; ++y)
      for (int x = 0; x + 1 < w; ++x) {
        Quad q{{at(x, y), at(x + 1, y), at(x, y + 1), at(x + 1, y + 1)}, {}, 0};
        bool across = false, down = false;
        forEachEdge(q, [&](int, int, int direction) { (direction ? down : across) = true; });
        if (!across || !down) continue;  // no Jacobian here
        double E = 0, F = 0, G = 0, weight = 0;
        int n = 0;
        const int cx[4] = {x, x + 1, x, x + 1}, cy[4] = {y, y, y + 1, y + 1};
        for (int k = 0; k < 4; ++k) {
          if (q.corner[k] < 0) continue;
          E += f.metric.at(cx[k], cy[k], 0), F += f.metric.at(cx[k], cy[k], 1);
          G += f.metric.at(cx[k], cy[k], 2), weight += f.metric.at(cx[k], cy[k], 3);
          ++n;
        }
        q.root = metricRoot(E / n, F / n, G / n);
        // A floor, so that pixels without a usable normal are carried by their neighbours as a
        // membrane rather than left to the weak proxy alone.
        q.weight = c.weightGeo * std::max(weight / n, 1e-3);
        forEachEdge(q, [&](int i, int j, int) {
          const int li = i - offset[t], lj = j - offset[t];
          geometric.insert(
              geometric.end(),
              {{li, li, q.weight}, {lj, lj, q.weight}, {li, lj, -q.weight}, {lj, li, -q.weight}});
        });
        quads.push_back(q);
      }
    for (int k = 0; k < static_cast<int>(pixel[t].size()); ++k)
      geometric.push_back({k, k, proxWeight});

    // Flow links to the next frame, with occluded and unreliable vectors left out.
    if (t + 1 >= count || f.flow.empty() || c.weightTmp <= 0) {
      factorFrame(t);
      continue;
    }
    for (size_t k = 0; k < pixel[t].size(); ++k) {
      const int x = pixel[t][k] % w, y = pixel[t][k] / w;
      const float valid = f.flowValid.at(x, y);
      if (!(valid > 0)) continue;
      const double fx = f.flow.at(x, y, 0), fy = f.flow.at(x, y, 1);
      // Agreement with the neighbours' median vector: a vector unlike the cloth around it
      // (a hand's, or an error of the flow) counts less from the start.
      std::vector<double> nx, ny;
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
      const double px = x + fx, py = y + fy;
      const int x0 = static_cast<int>(std::floor(px)), y0 = static_cast<int>(std::floor(py));
      const double ax = px - x0, ay = py - y0;
      Link link{offset[t] + static_cast<int>(k), {-1, -1, -1, -1}, {}, valid * agreement};
      const double mix[4] = {(1 - ax) * (1 - ay), ax * (1 - ay), (1 - ax) * ay, ax * ay};
      double total = 0;
      for (int j = 0; j < 4; ++j) {
        const int cx = x0 + (j & 1), cy = y0 + (j >> 1);
        if (cx < 0 || cy < 0 || cx >= w || cy >= w) continue;
        link.to[j] = index[t + 1][size_t(cy) * w + cx];
        if (link.to[j] >= 0) link.mix[j] = mix[j], total += mix[j];
      }
      if (total < 0.5) continue;  // lands off the next frame's garment
      for (double& m : link.mix) m /= total;
      links.push_back(link);
      const double s = tmpWeight * link.prior;
      const int from = link.from - offset[t];
      flowShare.push_back({from, from, s});
      for (int a = 0; a < 4; ++a)
        for (int b = 0; b < 4; ++b)
          if (link.to[a] >= 0 && link.to[b] >= 0)
            nextShare.push_back({link.to[a] - offset[t + 1], link.to[b] - offset[t + 1],
                                 s * link.mix[a] * link.mix[b]});
    }
    factorFrame(t);
  }
  linkStart.push_back(static_cast<int>(links.size()));
  quadStart.push_back(static_cast<int>(quads.size()));
  // The frames' factorisations are independent: on the settings' threads.
  factors.resize(count);
  at::parallel_for(0, count, 1, [&](int64_t begin, int64_t end) {
    for (int64_t t = begin; t < end; ++t) {
      factors[t] = std::make_unique<Factor>(blocks[t]);
      blocks[t] = SparseMatrix();
    }
  });
  for (int t = 0; t < count; ++t)
    if (factors[t]->info() != Eigen::Success)
      throw Error("the local/global system of frame " + std::to_string(t) +
                  " could not be factored (its garment has no usable pixels)");
  factorizations += count;
  if (count > 1) buildCoarse();
  state = std::make_shared<State>(unknowns());
  store(proxy);
}

// The clip's matrix seen through the coarse hats: the sum, over the energy's terms, of each
// term's weight times its row's coarse image squared. Frames couple only to their neighbours, so
// the coarse matrix is block tridiagonal and is held as blocks until it is factored.
void LocalGlobalSolver::System::buildCoarse() {
  const int count = frames();
  std::vector<Eigen::MatrixXd> diagonal(count, Eigen::MatrixXd::Zero(kCoarseNodes, kCoarseNodes)),
      next(count, Eigen::MatrixXd::Zero(kCoarseNodes, kCoarseNodes));
  struct Entry {
    int frame, node;
    double value;
  };
  std::vector<Entry> row;
  auto add = [&](int unknown, double value) {
    const int t = frameOf(unknown);
    int node[4];
    double weight[4];
    coarseOf(pixel[t][unknown - offset[t]], node, weight);
    for (int k = 0; k < 4; ++k)
      if (weight[k] != 0) row.push_back({t, node[k], value * weight[k]});
  };
  auto accumulate = [&](double weight) {
    for (const Entry& a : row)
      for (const Entry& b : row) {
        if (a.frame == b.frame)
          diagonal[a.frame](a.node, b.node) += weight * a.value * b.value;
        else if (b.frame == a.frame + 1)
          next[a.frame](a.node, b.node) += weight * a.value * b.value;
      }
    row.clear();
  };
  for (const Quad& quad : quads)
    forEachEdge(quad, [&](int i, int j, int) {
      add(j, 1), add(i, -1);
      accumulate(quad.weight);
    });
  for (int i = 0; i < unknowns(); ++i) {
    add(i, 1);
    accumulate(proxWeight);
  }
  for (const Link& link : links) {
    add(link.from, 1);
    for (int j = 0; j < 4; ++j)
      if (link.to[j] >= 0) add(link.to[j], -link.mix[j]);
    accumulate(tmpWeight * link.prior);
  }
  std::vector<Eigen::Triplet<double>> triplets;
  for (int t = 0; t < count; ++t)
    for (int a = 0; a < kCoarseNodes; ++a)
      for (int b = 0; b < kCoarseNodes; ++b) {
        const int ta = t * kCoarseNodes + a, tb = t * kCoarseNodes + b;
        // A node no pixel reaches gets a unit diagonal, so that the matrix stays definite.
        const double d = diagonal[t](a, b) + (a == b && diagonal[t](a, a) == 0 ? 1 : 0);
        triplets.push_back({ta, tb, d});
        if (t + 1 < count && next[t](a, b) != 0) {
          triplets.push_back({ta, tb + kCoarseNodes, next[t](a, b)});
          triplets.push_back({tb + kCoarseNodes, ta, next[t](a, b)});
        }
      }
  SparseMatrix matrix(count * kCoarseNodes, count * kCoarseNodes);
  matrix.setFromTriplets(triplets.begin(), triplets.end());
  coarse = std::make_unique<Factor>(matrix);
  ++factorizations;
  if (coarse->info() != Eigen::Success)
    throw Error("the local/global solver's coarse system could not be factored");
}

// Minus half the gradient of the energy at x with the local step's rotations and offsets fixed.
Values LocalGlobalSolver::System::residual(const Values& x, const std::vector<Matrix2>& rotation,
                                           const Values& shrunk) const {
  Values r = proxWeight * (proxy - x);
  for (size_t q = 0; q < quads.size(); ++q) {
    const Quad& quad = quads[q];
    forEachEdge(quad, [&](int i, int j, int direction) {
      const Eigen::RowVector2d m =
          quad.weight * (x.row(j) - x.row(i) - targetStep(quad, rotation[q], direction));
      r.row(j) -= m;
      r.row(i) += m;
    });
  }
  for (size_t l = 0; l < links.size(); ++l) {
    const Link& link = links[l];
    const Eigen::RowVector2d d = tmpWeight * link.prior * (miss(link, x) - shrunk.row(l));
    r.row(link.from) -= d;
    for (int j = 0; j < 4; ++j)
      if (link.to[j] >= 0) r.row(link.to[j]) += link.mix[j] * d;
  }
  return r;
}

void LocalGlobalSolver::System::coarseCorrection(const std::vector<Matrix2>& rotation,
                                                 const Values& shrunk, Values& x) const {
  const Values r = residual(x, rotation, shrunk);
  Values rc = Values::Zero(frames() * kCoarseNodes, 2);
  int node[4];
  double weight[4];
  for (int t = 0; t < frames(); ++t)
    for (size_t k = 0; k < pixel[t].size(); ++k) {
      coarseOf(pixel[t][k], node, weight);
      for (int j = 0; j < 4; ++j)
        rc.row(t * kCoarseNodes + node[j]) += weight[j] * r.row(offset[t] + k);
    }
  const Values step = coarse->solve(rc);
  for (int t = 0; t < frames(); ++t)
    for (size_t k = 0; k < pixel[t].size(); ++k) {
      coarseOf(pixel[t][k], node, weight);
      for (int j = 0; j < 4; ++j)
        x.row(offset[t] + k) += weight[j] * step.row(t * kCoarseNodes + node[j]);
    }
}

std::vector<Matrix2> LocalGlobalSolver::System::rotations(const Values& x) const {
  std::vector<Matrix2> rotation(quads.size());
  for (size_t q = 0; q < quads.size(); ++q) {
    const Quad& quad = quads[q];
    Matrix2 S{0, 0, 0, 0};  // sum over edges of (x_j - x_i) (A e_dir)^T
    forEachEdge(quad, [&](int i, int j, int direction) {
      const double du = x(j, 0) - x(i, 0), dv = x(j, 1) - x(i, 1);
      const Eigen::RowVector2d a = rootColumn(quad, direction);
      S[0] += du * a[0], S[1] += du * a[1], S[2] += dv * a[0], S[3] += dv * a[1];
    });
    rotation[q] = closestRotation(S);
  }
  return rotation;
}

// The other half of the local step, for the flow links: the Huber loss of a link's miss d is
// the least of |d - s|^2 + 2 sigma |s| over an offset s, reached at d shrunk by sigma. With the
// offsets fixed the links are plain least squares, so the clip's matrix never changes while a
// link that misses by far (a wrong flow vector) pulls with a force of at most sigma.
Values LocalGlobalSolver::System::shrunkMisses(const Values& x) const {
  const double sigma = inputs.settings.tmpRobustPx;
  Values shrunk(links.size(), 2);
  for (size_t l = 0; l < links.size(); ++l) {
    const Eigen::RowVector2d d = miss(links[l], x);
    const double length = d.norm();
    shrunk.row(l) =
        length > sigma ? Eigen::RowVector2d(d * (1 - sigma / length)) : Eigen::RowVector2d::Zero();
  }
  return shrunk;
}

// Frame t's block of the global step, solved exactly with its neighbours as they are: the
// geometric targets R A, the proxy, and the flow links to t+1 and from t-1 with their offsets.
void LocalGlobalSolver::System::solveFrame(int t, const std::vector<Matrix2>& rotation,
                                           const Values& shrunk, Values& x) const {
  const int first = offset[t], n = offset[t + 1] - offset[t];
  Values b = proxWeight * proxy.middleRows(first, n);
  for (int q = quadStart[t]; q < quadStart[t + 1]; ++q) {
    const Quad& quad = quads[q];
    forEachEdge(quad, [&](int i, int j, int direction) {
      const Eigen::RowVector2d g = quad.weight * targetStep(quad, rotation[q], direction);
      b.row(j - first) += g;
      b.row(i - first) -= g;
    });
  }
  for (int l = linkStart[t]; l < linkStart[t + 1]; ++l) {  // to frame t+1
    const Link& link = links[l];
    Eigen::RowVector2d target = shrunk.row(l);
    for (int j = 0; j < 4; ++j)
      if (link.to[j] >= 0) target += link.mix[j] * x.row(link.to[j]);
    b.row(link.from - first) += tmpWeight * link.prior * target;
  }
  if (t > 0)
    for (int l = linkStart[t - 1]; l < linkStart[t]; ++l) {  // from frame t-1
      const Link& link = links[l];
      const Eigen::RowVector2d source = x.row(link.from) - shrunk.row(l);
      for (int j = 0; j < 4; ++j)
        if (link.to[j] >= 0)
          b.row(link.to[j] - first) += tmpWeight * link.prior * link.mix[j] * source;
    }
  x.middleRows(first, n) = factors[t]->solve(b);
}

FitStep LocalGlobalSolver::System::losses(const Values& x,
                                          const std::vector<Matrix2>& rotation) const {
  double geo = 0, prox = 0, tmp = 0;
  for (size_t q = 0; q < quads.size(); ++q) {
    const Quad& quad = quads[q];
    forEachEdge(quad, [&](int i, int j, int direction) {
      geo += quad.weight *
             (x.row(j) - x.row(i) - targetStep(quad, rotation[q], direction)).squaredNorm();
    });
  }
  prox = (x - proxy).squaredNorm();
  for (const Link& link : links)
    tmp += link.prior * huber(miss(link, x).norm(), inputs.settings.tmpRobustPx);
  // Means over the clip's garment pixels; L_prox and L_tmp in normalised units, as elsewhere.
  const double n = std::max(1, unknowns()), h2 = half * half;
  FitStep step;
  step.geo = geo / n;
  step.prox = prox / (n * h2);
  step.tmp = tmp / (n * h2);
  const FitSettings& c = inputs.settings;
  step.total = step.geo + c.weightProx * step.prox + c.weightTmp * step.tmp;
  return step;
}

LocalGlobalSolver::LocalGlobalSolver(const SolverInputs& inputs)
    : system_(std::make_unique<System>(inputs)) {
  system_->build();
}

LocalGlobalSolver::~LocalGlobalSolver() = default;

torch::nn::Module& LocalGlobalSolver::model() {
  return *system_->state;
}

int LocalGlobalSolver::factorizations() const {
  return system_->factorizations;
}

FitStep LocalGlobalSolver::iterate() {
  System& s = *system_;
  Values x = s.current();
  // Local step: the closest rotations and the links' shrunk misses, for the map as it is.
  const std::vector<Matrix2> rotation = s.rotations(x);
  const Values shrunk = s.shrunkMisses(x);
  // Global step: each frame's block solved exactly given its neighbours, the even frames and
  // then the odd ones, each half on the settings' threads (red-black block Gauss-Seidel, the
  // same result on any number of threads; for one frame, the exact solve); then the coarse
  // correction.
  for (int colour = 0; colour < 2; ++colour) {
    const int half = (s.frames() - colour + 1) / 2;
    at::parallel_for(0, half, 1, [&](int64_t begin, int64_t end) {
      for (int64_t k = begin; k < end; ++k) s.solveFrame(2 * k + colour, rotation, shrunk, x);
    });
  }
  if (s.coarse) s.coarseCorrection(rotation, shrunk, x);
  s.store(x);
  return s.losses(x, s.rotations(x));
}

torch::Tensor LocalGlobalSolver::query(int t, const torch::Tensor& positions) {
  const System& s = *system_;
  const PreparedClip& p = s.inputs.prepared;
  const int w = p.crop.size;
  const torch::Tensor uv = s.state->uv.to(torch::kCPU).contiguous();
  const double* values = uv.data_ptr<double>();
  Image map = Image::make(w, w, 2);
  for (size_t k = 0; k < s.pixel[t].size(); ++k) {
    const size_t i = s.offset[t] + k, at = static_cast<size_t>(s.pixel[t][k]);
    map.pixels[2 * at] = static_cast<float>((values[2 * i] - p.proxyCentreX) / s.half);
    map.pixels[2 * at + 1] =
        static_cast<float>((s.flip * values[2 * i + 1] - p.proxyCentreY) / s.half);
  }
  return sampleWorkingMap(map, p.frames[t].mask, positions, s.inputs.device);
}

}  // namespace weft::uvfit
