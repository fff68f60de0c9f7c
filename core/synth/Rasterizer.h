#pragma once

#include <array>
#include <vector>

#include "synth/Body.h"
#include "synth/Vec3.h"

namespace weft::synth {

//! An orthographic camera looking down -z: image x is world x, image y is world -y, and depth is
//! world z (larger is nearer). One pixel is `cmPerPixel` on a side.
struct OrthoCamera {
  float left = 0;  //!< world x of the image's left edge
  float top = 0;   //!< world y of the image's top edge
  float cmPerPixel = 1;
  int width = 0;
  int height = 0;

  float column(const Vec3& p) const { return (p.x - left) / cmPerPixel; }
  float row(const Vec3& p) const { return (top - p.y) / cmPerPixel; }
  //! World (x, y) of a pixel's centre.
  float worldX(int x) const { return left + (x + 0.5f) * cmPerPixel; }
  float worldY(int y) const { return top - (y + 0.5f) * cmPerPixel; }
};

//! Per pixel, the nearest triangle of a mesh and where in it the pixel centre falls.
struct MeshRaster {
  std::vector<int> triangle;                  //!< -1 where no triangle covers the pixel
  std::vector<std::array<float, 3>> weights;  //!< barycentric weights of its corners
  std::vector<float> depth;                   //!< world z of the nearest surface
};

//! Z-buffered rasterisation of the pixel centres of a triangle mesh.
MeshRaster rasterizeMesh(const std::vector<Vec3>& positions,
                         const std::vector<std::array<int, 3>>& triangles,
                         const OrthoCamera& camera);

//! Per pixel, the nearest body surface, with DensePose's part index and chart coordinates.
struct BodyRaster {
  std::vector<float> depth;  //!< -infinity where no body part is
  std::vector<unsigned char> part;
  std::vector<float> u, v;
  std::vector<Vec3> normal;
};

//! Casts a ray per pixel centre into the capsules of the body.
BodyRaster rasterizeBody(const Body& body, const OrthoCamera& camera);

}  // namespace weft::synth
