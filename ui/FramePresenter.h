#pragma once

#include <QHash>
#include <QImage>
#include <QObject>
#include <QString>
#include <memory>
#include <string>

#include "clip/UvMap.h"
#include "io/Image.h"
#include "retexture/RenderJob.h"

class QAction;
class QComboBox;
class QSlider;
class QSpinBox;
class QToolBar;

namespace weft {
class FabricTexture;
class ShadingEstimator;
}  // namespace weft

namespace weft::ui {

class GpuPreview;
struct TextureAtlas;
class JobRunner;
class MainWindow;
class PlacementTool;
class TextureLoader;

//! What the viewer shows: the View toolbar (layer, opacity, grid spacing, split, placement), the
//! frame with its layer, the live map of a running fit, and the caches behind the re-textured
//! layer (the shading estimate, the MIP-mapped texture, the GPU preview's uploads).
class FramePresenter : public QObject {
  Q_OBJECT
 public:
  //! Builds the View toolbar into `window`.
  explicit FramePresenter(MainWindow& window);
  ~FramePresenter() override;

  //! Draws frame `index` with the chosen layer (a layer the frame lacks falls back to the frame).
  void show(int index);
  //! "none", "mask", "holdout", "normals", "facing-away", "proxy-grid", "uv-grid", "uv-colours",
  //! "fit-quality", "fold-lines", "retextured" or "split".
  void setLayer(const QString& layer);
  QString layer() const;
  void setOpacity(int percent);
  int opacity() const;
  //! A running fit's map of `frame`, or none.
  void setLiveMap(std::shared_ptr<const UvMap> map, int frame);
  //! The masks, fit or colour config changed: the shading and handles are computed again.
  void resetShading();
  //! The texture image or config changed: it is read and MIP-mapped again when next shown.
  void resetTexture();
  //! The same image placed anew: only its placement moves.
  void placeTexture();
  //! Removes the proxy built from the masks and DensePose, so it is built again when next shown.
  void discardProxy();
  //! Gives the GPU preview the display transform of the preferences (or drops it, saying why).
  void updateGpuDisplay();
  QString backend() const { return backend_; }
  //! Whether a texture is being read and MIP-mapped in the background (the re-textured layer
  //! shows the bare frame meanwhile).
  bool textureLoading() const;
  PlacementTool* placement() const { return placement_; }

 signals:
  //! The backend changed: "GPU: OpenGL ..." or "CPU (why there is no GPU preview)".
  void backendChanged(const QString& backend);

 private:
  //! The re-textured frame: drawn by the GPU preview where there is one, else by the render job's
  //! own per-frame function.
  QImage retexturedImage(int index, float opacity);
  //! Gives the GPU preview the texture's levels where it lacks them; throws weft::Error.
  void uploadTexture();
  //! Whether what the texture loader's worker made is of frame `index` with these settings and
  //! the shading as it is now.
  bool warmStartFits(int index, const RenderSettings& settings) const;
  void buildProxy();
  //! Whether the placement's texture is read and MIP-mapped; if not, asks the loader for it.
  bool textureReady();
  void textureLoaded(std::shared_ptr<FabricTexture> texture);

  MainWindow& window_;
  QComboBox* layer_;
  QSlider* opacity_;
  //! Each layer keeps its own opacity: an overlay starts at half, the re-textured frame at full.
  QHash<QString, int> layerOpacity_;
  QString shownLayer_;
  QSpinBox* gridSpacing_;
  QAction* gridAction_;
  QSlider* split_;
  QAction* splitAction_;
  PlacementTool* placement_;
  JobRunner* proxyRunner_;
  std::unique_ptr<ShadingEstimator> shading_;
  RenderSettings shadingSettings_;                   // what shading_ was estimated under
  std::optional<std::array<double, 3>> plateGrain_;  // clipGrain, measured once per clip
  int shadingGeneration_ = 0;  // counts resetShading(): an estimate made before is stale
  // The CPU preview's frame and buffers, kept from one frame to the next.
  ClipFrame previewFrame_;
  RenderBuffers renderBuffers_;
  //! What the texture loader's worker drew with a new texture: the first frame and its shading.
  struct WarmStart {
    int generation = 0, frame = 0;
    RenderSettings settings;
    std::unique_ptr<ShadingEstimator> shading;
    std::array<double, 3> plateGrain{};
    Image rendered, stored;
    // For the GPU preview, where it draws: the texture's levels and the frame's layers.
    std::shared_ptr<const TextureAtlas> atlas;
    std::shared_ptr<const RetextureLayers> layers;
  };
  std::shared_ptr<WarmStart> warmStart_;
  TextureLoader* textureLoader_;
  std::shared_ptr<FabricTexture> texture_;
  std::unique_ptr<GpuPreview> gpu_;
  QString backend_;
  std::shared_ptr<const UvMap> liveMap_;  // the running fit's map of liveFrame_
  int liveFrame_ = -1;
  int gpuFrame_ = -1;  // the frame whose layers the GPU preview holds, and under what
  RenderSettings gpuSettings_;
  bool gpuTextureStale_ = true;
};

}  // namespace weft::ui
