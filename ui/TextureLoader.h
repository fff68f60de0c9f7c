#pragma once

#include <QObject>
#include <QString>
#include <filesystem>
#include <functional>
#include <memory>

#include "retexture/FabricTexture.h"

namespace weft {
class ColorConfig;
}  // namespace weft

namespace weft::ui {

class JobRunner;

//! Reads and MIP-maps a texture on a worker thread (a 12000 px image takes minutes, and the window
//! must stay live meanwhile). One image at a time: a request for another image cancels the one
//! loading and starts when it has stopped.
class TextureLoader : public QObject {
  Q_OBJECT
 public:
  explicit TextureLoader(QObject* parent = nullptr);

  //! What else runs on the worker with the new texture before it is handed over (the first
  //! frame's render, or the GPU preview's packed levels and layers, so that the event loop does
  //! not wait for them to be read).
  using WarmUp = std::function<void(const FabricTexture&)>;

  //! Loads the placement's image into a FabricTexture (the MIP-mapped copy cached in `cache`),
  //! unless that image is loading already or failed to load before (until forget()).
  void request(const TexturePlacement& placement, std::shared_ptr<const ColorConfig> colors,
               const std::filesystem::path& cache, WarmUp warmUp = {});
  //! The image loading or last requested (no file: none).
  const TexturePlacement& placement() const { return placement_; }
  bool loading() const;
  //! Why the last image could not be used ("" when it could).
  const QString& failure() const { return failure_; }
  //! Clears the failure, so that the same image is tried again (the colour config changed).
  void forget();

 signals:
  //! "Reading the texture stripes.png: 40% — making the texture's MIP levels (1m 05s left)".
  void progressed(const QString& message);
  void loaded(std::shared_ptr<FabricTexture> texture);
  void failed(const QString& message);

 private:
  void start();

  JobRunner* runner_;
  TexturePlacement placement_;
  std::shared_ptr<const ColorConfig> colors_;
  std::filesystem::path cache_;
  WarmUp warmUp_;
  QString failure_;
  bool restart_ = false;  // another image was asked for while one loaded
  std::shared_ptr<std::unique_ptr<FabricTexture>> result_;
};

}  // namespace weft::ui
