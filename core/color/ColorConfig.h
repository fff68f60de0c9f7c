#pragma once

#include <memory>
#include <string>
#include <vector>

#include "io/Image.h"

namespace weft {

//! OCIO's GPU form of a display transform: GLSL defining `vec4 functionName(vec4)` and the LUTs
//! and uniforms it reads, for a renderer to upload (core knows no OpenGL).
struct DisplayShader {
  struct Lut {
    std::string sampler;                   //!< the sampler uniform's name in the GLSL
    int width = 0, height = 1, depth = 1;  //!< depth > 1: a 3D LUT (width = height = depth)
    int channels = 3;                      //!< 1 (red) or 3 (RGB)
    bool linear = true;                    //!< linear interpolation, else nearest
    bool oneDimensional = false;           //!< declared as sampler1D
    std::vector<float> values;
  };
  struct Uniform {
    std::string name;
    std::vector<float> values;  //!< 1 (a float or bool as 0/1) or 3
  };
  std::string glsl;
  std::string functionName;
  std::vector<Lut> luts;
  std::vector<Uniform> uniforms;
};

//! The one place Weft turns colour spaces into each other, through OpenColorIO. The config comes
//! from a file the user chose, else from $OCIO, else from a small built-in config (OCIO 2.1 has no
//! ocio://default): "sRGB", "Linear Rec.709" (the scene-linear reference) and "Raw" (data).
class ColorConfig {
 public:
  //! Loads `configPath`, or $OCIO when it is empty, or the built-in config when neither is set.
  //! Throws weft::Error naming the file when the config cannot be read or is invalid.
  static std::shared_ptr<const ColorConfig> load(const std::string& configPath = "");
  //! The built-in config, whatever the environment says.
  static std::shared_ptr<const ColorConfig> builtIn();

  ~ColorConfig();

  //! "built-in" or the path of the config file.
  const std::string& source() const { return source_; }
  std::vector<std::string> colorSpaces() const;
  std::vector<std::string> displays() const;
  std::vector<std::string> views(const std::string& display) const;
  //! The scene-linear working space Weft computes in.
  std::string linearSpace() const;
  bool hasColorSpace(const std::string& name) const;

  //! Converts the RGB channels of `image` (3 or 4 channels; alpha untouched) in place.
  //! Throws weft::Error naming the colour space when it is unknown.
  void convert(Image& image, const std::string& from, const std::string& to) const;
  //! Converts `image` from `from` into what `display`/`view` shows (empty names: the defaults).
  void toDisplay(Image& image, const std::string& from, const std::string& display = "",
                 const std::string& view = "") const;

  //! The same transform as toDisplay, as GLSL 4.0 for the GPU preview (function `functionName`).
  DisplayShader displayShader(const std::string& from, const std::string& display,
                              const std::string& view, const std::string& functionName) const;

  struct Impl;

 private:
  explicit ColorConfig(std::unique_ptr<Impl> impl, std::string source);
  std::unique_ptr<Impl> impl_;
  std::string source_;
};

}  // namespace weft
