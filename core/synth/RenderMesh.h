#pragma once

#include <array>
#include <vector>

#include "synth/Cloth.h"

namespace weft::synth {

//! The cloth as rendered: each simulated triangle split into four, the new edge-midpoint vertices
//! placed on the curved surface that the vertex normals describe (the PN-triangle edge curve), so
//! that shading, normals and ground-truth UV follow smooth cloth instead of flat 2 cm facets.
//! Texture coordinates of a midpoint are the mean of its edge's, as on the flat pattern.
class RenderMesh {
 public:
  //! Subdivides the cloth's triangles `levels` times.
  RenderMesh(const Cloth& cloth, int levels);

  //! The rendered vertex positions for one frame's simulated positions.
  std::vector<Vec3> positions(const std::vector<Vec3>& simulated) const;

  const std::vector<std::array<int, 3>>& triangles() const { return levels_.back().triangles; }
  const std::vector<std::array<float, 2>>& pattern() const { return pattern_; }
  const std::vector<int>& panels() const { return panels_; }

 private:
  struct Level {
    std::vector<std::array<int, 3>> triangles;  // of this level's vertices
    std::vector<std::array<int, 2>> midpoints;  // new vertex k + previous count: edge it splits
  };
  std::vector<Level> levels_;  // levels_[0] is the simulated mesh
  std::vector<std::array<float, 2>> pattern_;
  std::vector<int> panels_;
};

}  // namespace weft::synth
