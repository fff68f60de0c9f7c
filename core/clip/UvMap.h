#pragma once

#include <filesystem>
#include <vector>

#include "io/Image.h"

namespace weft {

class Clip;

//! A UV map of one frame: 4 channels per pixel, R = u, G = v (pixels of arc length at the clip's
//! full resolution), B = chart (pattern panel of ground truth; 0 for a single-chart result),
//! A = 1 where the map is valid. Stored as float EXR in a result's uv/ folder.
using UvMap = Image;

//! Reads FOLDER/NNNNNN.exr (a result's uv/) for frame i of the clip; throws weft::Error naming the
//! missing or mis-sized file. Made in `storage`'s memory (readImage).
UvMap readUvMap(const std::filesystem::path& folder, const Clip& clip, int i, UvMap storage = {});
//! readUvMap for every frame of the clip.
std::vector<UvMap> readUvMaps(const std::filesystem::path& folder, const Clip& clip);
//! Writes the maps as FOLDER/NNNNNN.exr, one per frame of the clip.
void writeUvMaps(const std::filesystem::path& folder, const Clip& clip,
                 const std::vector<UvMap>& maps);

//! The identity map (u, v) = (x, y) over each frame's garment mask: the baseline that knows
//! nothing.
std::vector<UvMap> identityUvMaps(const Clip& clip);

//! The median length of the UV step between horizontal neighbours: the map's scale.
float typicalUvStep(const UvMap& uv);

//! du/dx, du/dy, dv/dx, dv/dy at a pixel by central differences between valid neighbours of the
//! same chart (one-sided at the map's edge); false where neither is possible. A neighbour more
//! than `maxStep` away in UV is across a seam or tear and is not differenced.
bool uvJacobian(const UvMap& uv, int x, int y, float maxStep, float J[4]);

//! The maxStep for uvJacobian: 8 times the map's typical step, so that seams (where the texture
//! coordinates jump) are not read as huge derivatives, whatever the map's scale.
inline float seamStep(const UvMap& uv) {
  return 8.0f * typicalUvStep(uv);
}

//! Bilinear sample of (u, v) at a continuous pixel position (pixel centres at i + 0.5); false when
//! any of the four neighbours is invalid or of another chart than `chart`.
bool sampleUv(const UvMap& uv, float px, float py, int chart, float out[2]);

}  // namespace weft
