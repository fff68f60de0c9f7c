#include "synth/Cloth.h"

#include <algorithm>
#include <cmath>
#include <map>

namespace weft::synth {

int Cloth::addParticle(const Vec3& position, float u, float v, int panel) {
  position_.push_back(position);
  velocity_.push_back({});
  inverseMass_.push_back(1.0f);
  pattern_.push_back({u, v});
  panel_.push_back(panel);
  pinTarget_.push_back(position);
  return static_cast<int>(position_.size()) - 1;
}

void Cloth::addTriangle(int a, int b, int c) {
  triangles_.push_back({a, b, c});
}

void Cloth::addSeam(int a, int b) {
  seams_.push_back({a, b, (position_[a] - position_[b]).length()});
}

void Cloth::pin(int particle) {
  inverseMass_[particle] = 0.0f;
  pins_.push_back(particle);
}

void Cloth::setPinTarget(int particle, const Vec3& position) {
  pinTarget_[particle] = position;
}

void Cloth::finish() {
  auto patternDistance = [&](int i, int j) {
    return std::hypot(pattern_[i][0] - pattern_[j][0], pattern_[i][1] - pattern_[j][1]);
  };
  // Each edge once; the two triangles on an edge give its bending pair (the opposite corners).
  std::map<std::pair<int, int>, std::vector<int>> opposite;
  for (const auto& t : triangles_) {
    for (int k = 0; k < 3; ++k) {
      const int i = t[k], j = t[(k + 1) % 3], o = t[(k + 2) % 3];
      opposite[{std::min(i, j), std::max(i, j)}].push_back(o);
    }
  }
  if (!pins_.empty()) {
    for (size_t i = 0; i < position_.size(); ++i) {
      if (inverseMass_[i] == 0) continue;
      int nearest = -1;
      float best = 0;
      for (int p : pins_) {
        const float d = patternDistance(static_cast<int>(i), p);
        if (panel_[p] == panel_[i] && (nearest < 0 || d < best)) nearest = p, best = d;
      }
      if (nearest >= 0) tethers_.push_back({static_cast<int>(i), nearest, best});
    }
  }
  for (const auto& [edge, corners] : opposite) {
    stretch_.push_back({edge.first, edge.second, patternDistance(edge.first, edge.second)});
    if (corners.size() == 2)
      bend_.push_back({corners[0], corners[1], patternDistance(corners[0], corners[1])});
  }
}

void Cloth::project(const Distance& c, float stiffness) {
  const float wi = inverseMass_[c.i], wj = inverseMass_[c.j];
  if (wi + wj == 0) return;
  const Vec3 d = position_[c.j] - position_[c.i];
  const float len = d.length();
  if (len < 1e-7f) return;
  const Vec3 correction = d * (stiffness * (len - c.rest) / (len * (wi + wj)));
  position_[c.i] += correction * wi;
  position_[c.j] -= correction * wj;
}

void Cloth::step(float dt, const Body& body, const Settings& s) {
  const std::vector<Vec3> start = position_;
  const float keep = std::max(0.0f, 1.0f - s.damping * dt);
  for (size_t i = 0; i < position_.size(); ++i) {
    if (inverseMass_[i] == 0) continue;
    velocity_[i].y -= s.gravity * dt;
    velocity_[i] = velocity_[i] * keep;
    position_[i] += velocity_[i] * dt;
  }
  for (int p : pins_) position_[p] = pinTarget_[p];
  std::vector<char> touching(position_.size(), 0);
  for (int it = 0; it < s.iterations; ++it) {
    for (const auto& c : stretch_) project(c, 1.0f);
    for (const auto& c : bend_) project(c, s.bendStiffness);
    for (const auto& c : seams_) project({c.i, c.j, c.rest * s.seamOpen}, 1.0f);
    for (const auto& c : tethers_) {
      const Vec3 d = position_[c.i] - position_[c.j];
      const float len = d.length();
      if (len > c.rest) position_[c.i] = position_[c.j] + d * (c.rest / len);
    }
    for (size_t i = 0; i < position_.size(); ++i)
      if (inverseMass_[i] > 0 && pushOutOfBody(body, s.collisionMargin, position_[i]))
        touching[i] = 1;
  }
  for (size_t i = 0; i < position_.size(); ++i) {
    velocity_[i] = (position_[i] - start[i]) * (1.0f / dt);
    if (touching[i]) velocity_[i] = velocity_[i] * (1.0f - s.friction);
  }
}

double Cloth::meanStrain() const {
  double sum = 0, area = 0;
  for (const auto& t : triangles_) {
    // Pattern edge matrix D (2x2) and its inverse.
    const float d00 = pattern_[t[1]][0] - pattern_[t[0]][0],
                d10 = pattern_[t[1]][1] - pattern_[t[0]][1];
    const float d01 = pattern_[t[2]][0] - pattern_[t[0]][0],
                d11 = pattern_[t[2]][1] - pattern_[t[0]][1];
    const float det = d00 * d11 - d01 * d10;
    if (std::abs(det) < 1e-9f) continue;
    const float i00 = d11 / det, i01 = -d01 / det, i10 = -d10 / det, i11 = d00 / det;
    const Vec3 e1 = position_[t[1]] - position_[t[0]], e2 = position_[t[2]] - position_[t[0]];
    // F = [e1 e2] D^-1 (3x2); singular values from the eigenvalues of F^T F.
    const Vec3 f1 = e1 * i00 + e2 * i10, f2 = e1 * i01 + e2 * i11;
    const double a = f1.dot(f1), b = f1.dot(f2), c = f2.dot(f2);
    const double mean = 0.5 * (a + c), diff = std::sqrt(0.25 * (a - c) * (a - c) + b * b);
    const double s1 = std::sqrt(std::max(0.0, mean + diff)),
                 s2 = std::sqrt(std::max(0.0, mean - diff));
    const double w = 0.5 * std::abs(det);
    sum += w * 0.5 * (std::abs(s1 - 1) + std::abs(s2 - 1));
    area += w;
  }
  return area > 0 ? sum / area : 0.0;
}

void Cloth::orientOutwards(const Vec3& inside, bool awayFromAxisY) {
  std::map<int, double> votes;
  for (const auto& t : triangles_) {
    const Vec3 n = (position_[t[1]] - position_[t[0]]).cross(position_[t[2]] - position_[t[0]]);
    Vec3 out = (position_[t[0]] + position_[t[1]] + position_[t[2]]) * (1.0f / 3) - inside;
    if (awayFromAxisY) out.y = 0;  // outwards from a vertical axis (tubes round a body)
    votes[panel_[t[0]]] += n.dot(out) >= 0 ? 1 : -1;
  }
  for (auto& t : triangles_)
    if (votes[panel_[t[0]]] < 0) std::swap(t[1], t[2]);
}

std::vector<Vec3> vertexNormals(const std::vector<Vec3>& positions,
                                const std::vector<std::array<int, 3>>& triangles) {
  std::vector<Vec3> normals(positions.size());
  for (const auto& t : triangles) {
    const Vec3 n = (positions[t[1]] - positions[t[0]]).cross(positions[t[2]] - positions[t[0]]);
    for (int k : t) normals[k] += n;
  }
  for (auto& n : normals) n = n.normalized();
  return normals;
}

}  // namespace weft::synth
