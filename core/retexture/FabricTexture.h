#pragma once

#include <array>
#include <filesystem>
#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "color/ColorConfig.h"
#include "common/Progress.h"
#include "io/Image.h"

namespace weft {

//! Where a new texture lies on the cloth: one plain value, from the GUI or the command line into
//! the renderer and the project file. Cloth positions are the UV map's, in cm of arc length.
struct TexturePlacement {
  std::string file;  //!< any image OpenImageIO reads
  std::string colorSpace =
      color_role::kImages;          //!< the texture's own: an OCIO space, role or alias
  double cmPerRepeat = 20;          //!< size on the cloth of one repeat of the texture
  double rotationDegrees = 0;       //!< turns the pattern on the cloth, counter-clockwise
  double offsetU = 0, offsetV = 0;  //!< shifts the pattern, in repeats
  std::string wrap = "periodic";    //!< periodic (a tiling fabric), clamp, or decal (one copy,
                                    //!< with the image's alpha; nothing outside it)

  bool operator==(const TexturePlacement& o) const;
};

void to_json(nlohmann::json& j, const TexturePlacement& p);
void from_json(const nlohmann::json& j, TexturePlacement& p);

//! Whether two placements show the same texels: the same file read in the same colour space (one
//! FabricTexture serves both; only the placement differs).
bool sameImage(const TexturePlacement& a, const TexturePlacement& b);

//! Where cloth position (u, v) cm falls in the texture: s = m[0] u + m[1] v + m[2],
//! t = m[3] u + m[4] v + m[5] (0-1 across the image, before wrapping).
std::array<double, 6> textureCoordinateMap(const TexturePlacement& p);
//! `changed` with its offsets set so that the pattern at cloth position (u, v) stays where it was
//! under `before` (a rotation or rescale about that point, as the viewer's handles do).
TexturePlacement keepingPointFixed(const TexturePlacement& before, TexturePlacement changed,
                                   double u, double v);
//! The pattern dragged over the cloth by (du, dv) cm.
TexturePlacement draggedBy(TexturePlacement p, double du, double dv);

//! A texture ready for filtered lookups on the cloth: linearised with OpenColorIO from its own
//! colour space (OIIO 2.4 has no colour transform at lookup), turned into a float MIP-mapped
//! texture (cached by file, date, size and the colour conversion), and sampled with the footprint
//! of the pixel by OIIO's elliptical, anisotropic filter with bilinear probes, so fine stripes do
//! not alias: through OIIO's TextureSystem, or where the levels fit in `inMemoryBytes`, by the
//! same filter over the levels held in memory (MipFilter, a fraction of the cost per lookup).
//! shaders/retexture.frag samples the same MIP levels the same way for the GPU preview.
class FabricTexture {
 public:
  //! Footprints are made at most this anisotropic (widening their narrow side) before the lookup,
  //! so OIIO's own limit never acts and the GPU preview can follow the filter exactly.
  static constexpr float kMaxAnisotropy = 15.75f;
  //! The MIP levels are held in memory up to this size (a 4096 px texture's take 341 MB); a
  //! larger texture is read tile by tile through OIIO's cache.
  static constexpr size_t kInMemoryBytes = size_t(512) << 20;

  //! Throws weft::Error naming the file when it cannot be read or converted, or when the
  //! placement is unusable (cm per repeat not positive, unknown wrap or colour space). Reading
  //! and MIP-mapping a large image takes seconds: `progress` hears each stage (and may cancel).
  FabricTexture(const TexturePlacement& placement, const ColorConfig& colors,
                const std::filesystem::path& cacheFolder, const ProgressSink& progress = {},
                size_t inMemoryBytes = kInMemoryBytes);
  ~FabricTexture();

  //! Linear RGBA, alpha premultiplied, at cloth position (u, v) (cm) whose pixel spans
  //! (dudx, dvdx) and (dudy, dvdy) (cm per pixel). Decal: alpha 0 outside the image. For many
  //! lookups, a Sampler's are faster.
  void lookup(float u, float v, float dudx, float dvdx, float dudy, float dvdy,
              float rgba[4]) const;

  //! Lookups on one thread, as many as it likes: a sampler holds a texture cache of its own for
  //! as long as it lives (OIIO's shared one slows down when threads share it), taken from a
  //! pool and given back. One per thread at a time; it must not outlive its texture.
  class Sampler {
   public:
    explicit Sampler(const FabricTexture& texture);
    ~Sampler();
    Sampler(const Sampler&) = delete;
    Sampler& operator=(const Sampler&) = delete;
    //! FabricTexture::lookup.
    void lookup(float u, float v, float dudx, float dvdx, float dudy, float dvdy,
                float rgba[4]) const;

   private:
    struct State;
    std::unique_ptr<State> state_;
  };

  //! The texture coordinates (s, t) (0-1 across the image, t down, before wrapping) of cloth
  //! position (u, v) in cm: what the STMap pass stores.
  void textureCoordinates(double u, double v, double& s, double& t) const;

  const TexturePlacement& placement() const;
  //! Moves, turns, rescales or rewraps the same image without reading it again (the GUI's
  //! handles); throws weft::Error for an unusable placement or one of another image.
  void place(const TexturePlacement& placement);

  //! The MIP levels the lookups read, finest first: linear RGBA, alpha premultiplied; only
  //! those at most `maxSide` pixels on their longer side (0: all).
  std::vector<Image> mipLevels(int maxSide = 0) const;
  //! The image's size in pixels.
  int width() const;
  int height() const;
  //! Names everything that decides the texels (the file, its date and size, the colour
  //! conversion): equal for two textures only when their MIP levels are the same.
  std::string texelsId() const;
  //! textureCoordinateMap of the placement.
  std::array<double, 6> coordinateMap() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace weft
