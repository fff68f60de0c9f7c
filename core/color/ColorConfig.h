#pragma once

#include <memory>
#include <string>
#include <vector>

#include "io/Image.h"
#include "io/ImageIO.h"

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

//! One name the config accepts where a colour space is asked for.
struct ColorName {
  enum class Kind { Space, Role, Alias };
  Kind kind = Kind::Space;
  std::string name;
  std::string space;  //!< the colour space it stands for (itself for a space)
};

//! The names Weft's settings use by default, so that a default means the same under every config:
//! OCIO accepts a role's name wherever a colour space is asked for.
namespace color_role {
//! 8-bit sRGB-encoded images (frames, fabric textures): what an artist picks colours in. The
//! texture_paint role is not it: ACES configs name a log space there.
inline constexpr const char* kImages = "color_picking";
inline constexpr const char* kSceneLinear = "scene_linear";  //!< where Weft computes
inline constexpr const char* kData = "data";                 //!< UV, STMap, masks: never converted
}  // namespace color_role

//! The one place Weft turns colour spaces into each other, through OpenColorIO. The config comes
//! from a file the user chose, else from $OCIO, else from a small built-in config (OCIO 2.1 has no
//! ocio://default): "sRGB", "Linear Rec.709" (the scene-linear reference), "Raw" (data) and
//! "CIE-XYZ-D65" (to say where primaries lie), with the roles Weft's defaults name.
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
  //! True for a colour space, a role or an alias of this config. The roles of color_role stand
  //! for a space in any config that has one of the names usual for them ("sRGB", "Raw", ...),
  //! so that Weft's defaults work under a small config without those roles.
  bool hasColorSpace(const std::string& name) const;
  //! The colour space `name` (a space, role or alias) stands for; throws like requireColorSpace.
  std::string spaceOf(const std::string& name, const std::string& origin = "") const;
  //! Throws weft::Error when `name` is not a colour space, role or alias here, saying where the
  //! name came from (`origin`, e.g. "--texture-space" or "clip.json of shot/") and which names of
  //! the config are nearest to it.
  void requireColorSpace(const std::string& name, const std::string& origin) const;
  //! Every name the config accepts: its spaces, then its roles, then its aliases.
  std::vector<ColorName> names() const;
  //! Identifies what converting `from` to `to` does (OCIO's processor cache id, which hashes the
  //! operations, not the names): a cache of converted pixels keyed by it is right under any config.
  std::string conversionId(const std::string& from, const std::string& to) const;
  //! What a file of pixels in colour space `name` says of them: the space's own name, and for a
  //! space that is not data the CIE xy of its primaries and white.
  ColorLabel label(const std::string& name) const;

  //! Converts the RGB channels of `image` (3 or 4 channels; alpha untouched) in place.
  //! Throws weft::Error naming the colour space when it is unknown.
  void convert(Image& image, const std::string& from, const std::string& to) const;
  //! A converted copy of an image read from an 8-bit file (readImage's values, k / 255), the
  //! same values as convert's: where the conversion treats each channel on its own (a curve, no
  //! mixing of channels), through a table of the 256 levels rather than per pixel; otherwise, or
  //! where a value is not such a level, by convert. Made in `storage`'s memory (Image::reusing).
  Image convertedEightBit(const Image& image, const std::string& from, const std::string& to,
                          Image storage = {}) const;
  //! convert on the rows [firstRow, lastRow) of `image` alone.
  void convert(Image& image, const std::string& from, const std::string& to, int firstRow,
               int lastRow) const;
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

//! What `weft-cli colorspaces` and the GUI's Preferences show of a config: its source, the
//! scene-linear space, each role with the space it names, and each space with its aliases (every
//! name there is one that a colour-space setting accepts).
std::string colorNamesText(const ColorConfig& colors);

}  // namespace weft
