#pragma once

#include <QImage>
#include <QString>
#include <memory>

namespace weft {
class FabricTexture;
struct DisplayShader;
struct RetextureLayers;
}  // namespace weft

namespace weft::ui {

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
  //! The texture and its placement (its MIP levels are uploaded only when the image changes).
  //! A texture larger than the GPU holds is shown from its finest level that fits. Returns the
  //! longer side of the finest level shown.
  int setTexture(const FabricTexture& texture);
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
