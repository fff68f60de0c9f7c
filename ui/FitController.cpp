#include "FitController.h"

#include <QMetaObject>
#include <QtConcurrent>

#include "clip/Clip.h"
#include "common/Error.h"
#include "common/Progress.h"
#include "uvfit/FitJob.h"

namespace weft::ui {

FitController::FitController(QObject* parent) : QObject(parent) {}

FitController::~FitController() {
  cancel();
  wait();
}

bool FitController::start(const QString& clipFolder, const FitSettings& settings, const QString& result, bool resume) {
  if (running()) return false;
  stop_ = false;
  const std::string folder = clipFolder.toStdString(), out = result.toStdString();
  watcher_.setFuture(QtConcurrent::run([this, folder, settings, out, resume, result] {
    auto eta = std::make_shared<EtaClock>();
    const ProgressSink sink = [this, eta](double fraction, const std::string& message) {
      const QString left = QString::fromStdString(EtaClock::format(eta->remaining(fraction)));
      QMetaObject::invokeMethod(this, [this, fraction, message = QString::fromStdString(message), left] {
        emit progressed(fraction, message, left);
      }, Qt::QueuedConnection);
      return !stop_.load();
    };
    const FitObserver observer = [this](const FitStep& s) {
      QMetaObject::invokeMethod(this, [this, s] { emit stepped(s.iteration, s.total, s.geo, s.prox, s.tmp); },
                                Qt::QueuedConnection);
    };
    try {
      runFit(Clip::open(folder), settings, out, resume, sink, observer);
      QMetaObject::invokeMethod(this, [this, result] { emit finished(result); }, Qt::QueuedConnection);
    } catch (const Cancelled&) {
      QMetaObject::invokeMethod(this, [this, result] { emit cancelled(result); }, Qt::QueuedConnection);
    } catch (const std::exception& e) {
      QMetaObject::invokeMethod(this, [this, m = QString::fromUtf8(e.what())] { emit failed(m); }, Qt::QueuedConnection);
    }
  }));
  return true;
}

void FitController::cancel() { stop_ = true; }

bool FitController::running() const { return watcher_.isRunning(); }

void FitController::wait() { watcher_.waitForFinished(); }

}  // namespace weft::ui
