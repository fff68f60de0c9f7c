#pragma once

#include <QImage>
#include <QString>
#include <array>
#include <memory>
#include <string>
#include <vector>

namespace weft {
class FabricTexture;
struct DisplayShader;
struct RetextureLayers;
}  // namespace weft

namespace weft::ui {

//! A texture's MIP levels packed side by side, as the preview draws them: made where reading the
//! levels from disk does not hold up the window (the texture loader's worker).
struct TextureAtlas {
  std::string texelsId;                    // FabricTexture::texelsId() of the levels
  int width = 0, height = 0;               // of the whole atlas
  std::vector<std::array<int, 4>> levels;  // x, y, width, height of each level, finest first
  std::vector<float> pixels;               // RGBA, rows top-down
};

//! The re-textured layer drawn with OpenGL (shaders/retexture.frag) into an offscreen framebuffer:
//! the frame's layers are uploaded once, so a change of texture placement, feather or opacity only
//! redraws. Needs an OpenGL 4.0 context; where none can be had (no display, the offscreen platform,
//! an old driver) create() says why and the viewer draws on the CPU instead.
class GpuPreview {
 public:
  //! A preview with its own context, or nullptr with the reason in `whyNot`.
  static std::unique_ptr<GpuPreview> create(QString& whyNot);
  ~GpuPreview();

  //! "OpenGL 4.5 on llvmpipe ...": what it draws with.
  QString renderer() const;
  //! Builds the shader program around OCIO's display transform; throws weft::Error with the
  //! compiler's log when the driver refuses it.
  void setDisplay(const DisplayShader& display);
  //! The longest finest level the preview shows: kPreviewSide, or less where the GPU holds less.
  static constexpr int kPreviewSide = 2048;
  int atlasSide() const;
  //! The levels of `texture` no longer than `maxSide` (atlasSide()), packed; reads them from disk.
  static TextureAtlas packAtlas(const FabricTexture& texture, int maxSide);
  //! The texture and its placement (its MIP levels are uploaded only when the image changes,
  //! from `packed` where it holds them, else packed here). A larger texture is shown from its
  //! finest level of at most atlasSide(). Returns the longer side of the finest level shown.
  int setTexture(const FabricTexture& texture, std::shared_ptr<const TextureAtlas> packed = {});
  //! The frame to draw.
  void setFrame(const RetextureLayers& layers);
  //! Draws the frame re-textured and shown through the display transform, 8 bits per channel.
  QImage render(double featherPixels, float opacity);

 private:
  struct Impl;
  explicit GpuPreview(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace weft::ui
