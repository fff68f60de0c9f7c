#pragma once

#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "io/Image.h"

namespace weft {

class Clip;

//! How a normal map to import is stored.
struct NormalEncoding {
  //! "unit": components stored in [0, 1] (n = 2c - 1, what 8/16-bit files and most visualisations
  //! hold); "signed": stored in [-1, 1]; "auto": unit for integer files, for float files unit when
  //! no component is negative, else signed.
  std::string range = "auto";
  bool flipX = false;  //!< the stored x axis points left
  bool flipY = false;  //!< the stored y axis points down
  bool flipZ = false;  //!< the stored z axis points away from the camera
};

void to_json(nlohmann::json& j, const NormalEncoding& s);
void from_json(const nlohmann::json& j, NormalEncoding& s);

//! Unit normals in Weft's convention (x right, y up, z towards the camera); kept off the garment
//! too (masks may grow later), 0 where a pixel there has none. Throws weft::Error naming `name`
//! when the garment holds NaN or zero-length normals (more than 1% of its pixels; fewer are filled
//! from their neighbours and reported in `warnings`).
Image decodeNormals(const Image& stored, const NormalEncoding& encoding, const Image* mask,
                    const std::string& name, std::vector<std::string>& warnings);

//! The fallback for a clip without normals: (0, 0, 1) on every pixel of every frame, written in
//! Weft's convention into the clip's normals layer. Flat normals make the fit an isometry of the
//! image plane (the map follows the proxy and the flow, not the cloth's relief); measured, they
//! beat Weft's shape-from-shading guesses (docs/ingest.md), so they are the fallback offered.
void writeFlatNormals(const Clip& clip);

//! Checks a decoded normal map against the garment's silhouette: most of the garment should face
//! the camera (z > 0), and along the silhouette the normals should point outwards. Returns one
//! warning naming `name` and the axis for each check that fails (empty when the map looks right).
std::vector<std::string> checkNormalConvention(const Image& normals, const Image& mask,
                                               const std::string& name);

}  // namespace weft
