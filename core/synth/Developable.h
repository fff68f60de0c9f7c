#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace weft {

//! Analytic developable surfaces whose UV map is known exactly: height fields z = f(s) that vary
//! across one direction s of the image and not along the other, r. The cloth is inextensible, so
//! its exact UV is (arc length along s, r). Over a clip the folds deepen, flatten and travel while
//! each material point keeps its UV, and the sheet drifts: a truth for the solvers with none of
//! the simulator's approximations (no render mesh, no hidden cloth, exact flow).
//!   folds           folds along the image's vertical axis (s = x)
//!   diagonal-folds  two sizes of folds across a direction 35 degrees from x
//!   tube            a cylinder seen from the front with fine wrinkles around it
const std::vector<std::string>& developablePresets();
bool isDevelopablePreset(const std::string& preset);

//! Writes a clip folder: frames/ (a check print with Lambertian shading), masks/, normals/ (image
//! frame, declared in clip.json), flow/ (the exact flow, so that a fit measures its solver and not
//! an optical flow), gt/uv (pixels of arc length), gt/flow and gt/occlusion, and clip.json with
//! cm_per_pixel 1 (the evaluator's centimetres are then pixels). Throws weft::Error for an unknown
//! preset or a size outside 32-4096.
void writeDevelopableClip(const std::string& preset, int frames, int size,
                          const std::filesystem::path& out);

}  // namespace weft
