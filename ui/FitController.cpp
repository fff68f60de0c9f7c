#include "FitController.h"

#include <QMetaObject>
#include <algorithm>

#include "JobRunner.h"
#include "clip/Clip.h"
#include "uvfit/FitJob.h"

namespace weft::ui {

FitController::FitController(QObject* parent) : QObject(parent), runner_(new JobRunner(this)) {
  connect(runner_, &JobRunner::progressed, this, &FitController::progressed);
  connect(runner_, &JobRunner::finished, this, [this] { emit finished(result_); });
  connect(runner_, &JobRunner::cancelled, this, [this] { emit cancelled(result_); });
  connect(runner_, &JobRunner::failed, this, &FitController::failed);
}

FitController::~FitController() {
  runner_->cancel();
  runner_->wait();  // before this object goes: the job reports to it
}

bool FitController::start(const QString& clipFolder, const QString& assets,
                          const FitSettings& settings, const QString& result, bool resume) {
  if (running()) return false;
  result_ = result;
  const std::string folder = clipFolder.toStdString(), layers = assets.toStdString(),
                    out = result.toStdString();
  return runner_->start([this, folder, layers, settings, out, resume](const ProgressSink& sink) {
    const FitObserver observer = [this](const FitStep& s) {
      QMetaObject::invokeMethod(
          this, [this, s] { emit stepped(s.iteration, s.total, s.geo, s.prox, s.tmp); },
          Qt::QueuedConnection);
    };
    const Clip clip = Clip::open(folder, layers);
    const FitPeek peek{
        liveMapSeconds_, [this, &clip](const Trainer& trainer) {
          const int frame = std::clamp(liveMapFrame_.load(), 0, clip.frameCount() - 1);
          auto map = std::make_shared<const UvMap>(trainer.uvMap(clip, frame));
          QMetaObject::invokeMethod(
              this, [this, frame, map] { emit liveMapReady(frame, map); }, Qt::QueuedConnection);
        }};
    runFit(clip, settings, out, resume, sink, observer, peek);
  });
}

void FitController::cancel() {
  runner_->cancel();
}

bool FitController::running() const {
  return runner_->running();
}

void FitController::wait() {
  runner_->wait();
}

}  // namespace weft::ui
