#include "synth/RenderMesh.h"

#include <map>

namespace weft::synth {

RenderMesh::RenderMesh(const Cloth& cloth, int levels)
    : pattern_(cloth.pattern()), panels_(cloth.panels()) {
  levels_.push_back({cloth.triangles(), {}});
  for (int l = 0; l < levels; ++l) {
    const Level& previous = levels_.back();
    Level next;
    std::map<std::pair<int, int>, int> index;
    auto midpoint = [&](int a, int b) {
      const auto key = std::make_pair(std::min(a, b), std::max(a, b));
      const auto it = index.find(key);
      if (it != index.end()) return it->second;
      const int id = static_cast<int>(pattern_.size());
      pattern_.push_back(
          {0.5f * (pattern_[a][0] + pattern_[b][0]), 0.5f * (pattern_[a][1] + pattern_[b][1])});
      panels_.push_back(panels_[a]);
      next.midpoints.push_back({a, b});
      index[key] = id;
      return id;
    };
    for (const auto& t : previous.triangles) {
      const int ab = midpoint(t[0], t[1]), bc = midpoint(t[1], t[2]), ca = midpoint(t[2], t[0]);
      next.triangles.push_back({t[0], ab, ca});
      next.triangles.push_back({ab, t[1], bc});
      next.triangles.push_back({ca, bc, t[2]});
      next.triangles.push_back({ab, bc, ca});
    }
    levels_.push_back(std::move(next));
  }
}

std::vector<Vec3> RenderMesh::positions(const std::vector<Vec3>& simulated) const {
  std::vector<Vec3> p = simulated;
  for (size_t l = 1; l < levels_.size(); ++l) {
    const std::vector<Vec3> n = vertexNormals(p, levels_[l - 1].triangles);
    for (const auto& [a, b] : levels_[l].midpoints) {
      // Midpoint of the cubic edge curve whose tangents lie in the end points' tangent planes.
      const Vec3 d = p[b] - p[a];
      p.push_back((p[a] + p[b]) * 0.5f - (n[a] * d.dot(n[a]) - n[b] * d.dot(n[b])) * 0.125f);
    }
  }
  return p;
}

}  // namespace weft::synth
