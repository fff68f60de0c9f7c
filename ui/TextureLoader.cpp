#include "TextureLoader.h"

#include <QFileInfo>

#include "JobRunner.h"
#include "color/ColorConfig.h"
#include "common/Error.h"

namespace weft::ui {

TextureLoader::TextureLoader(QObject* parent) : QObject(parent), runner_(new JobRunner(this)) {
  runner_->setDisposable(true);
  connect(runner_, &JobRunner::progressed, this,
          [this](double f, const QString& message, const QString& eta) {
            emit progressed(tr("Reading the texture %1: %2% — %3 (%4 left)")
                                .arg(QFileInfo(QString::fromStdString(placement_.file)).fileName())
                                .arg(int(f * 100))
                                .arg(message, eta));
          });
  // The newest request wins: one that arrived while an image loaded starts now.
  auto ended = [this] {
    if (!restart_) return false;
    restart_ = false;
    start();
    return true;
  };
  connect(runner_, &JobRunner::finished, this, [this, ended] {
    std::shared_ptr<FabricTexture> texture(result_->release());
    if (!ended()) emit loaded(std::move(texture));
  });
  connect(runner_, &JobRunner::cancelled, this, [ended] { ended(); });
  connect(runner_, &JobRunner::failed, this, [this, ended](const QString& message) {
    if (ended()) return;
    failure_ = message;
    emit failed(message);
  });
}

void TextureLoader::request(const TexturePlacement& placement,
                            std::shared_ptr<const ColorConfig> colors,
                            const std::filesystem::path& cache, WarmUp warmUp) {
  const bool same = sameImage(placement, placement_) && colors == colors_;
  if (same && (loading() || !failure_.isEmpty())) return;
  placement_ = placement;
  colors_ = std::move(colors);
  cache_ = cache;
  warmUp_ = std::move(warmUp);
  failure_.clear();
  if (loading()) {
    restart_ = true;
    runner_->cancel();
    return;
  }
  start();
}

bool TextureLoader::loading() const {
  return runner_->running();
}

void TextureLoader::forget() {
  failure_.clear();
}

void TextureLoader::start() {
  result_ = std::make_shared<std::unique_ptr<FabricTexture>>();
  runner_->start([result = result_, placement = placement_, colors = colors_, cache = cache_,
                  warmUp = warmUp_](const ProgressSink& progress) {
    auto texture =
        std::make_unique<FabricTexture>(placement, *colors, cache, progressPart(progress, 0, 0.95));
    reportProgress(progress, 0.95, "drawing the first frame with it");
    try {
      if (warmUp) warmUp(*texture);
    } catch (const Error&) {
      // Only a head start: the window's own drawing of the frame meets the same problem and
      // reports it.
    }
    *result = std::move(texture);
  });
}

}  // namespace weft::ui
