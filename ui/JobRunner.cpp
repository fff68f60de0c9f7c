#include "JobRunner.h"

#include <QMetaObject>
#include <QtConcurrent>
#include <memory>

namespace weft::ui {

JobRunner::JobRunner(QObject* parent) : QObject(parent) {
  thread_.setMaxThreadCount(1);
}

JobRunner::~JobRunner() {
  cancel();
  wait();
}

bool JobRunner::start(Job job) {
  if (running()) return false;
  stop_ = false;
  active_ = true;
  watcher_.setFuture(QtConcurrent::run(&thread_, [this, job = std::move(job)] {
    auto eta = std::make_shared<EtaClock>();
    const ProgressSink sink = [this, eta](double fraction, const std::string& message) {
      const QString left = QString::fromStdString(EtaClock::format(eta->remaining(fraction)));
      QMetaObject::invokeMethod(
          this,
          [this, fraction, m = QString::fromStdString(message), left] {
            emit progressed(fraction, m, left);
          },
          Qt::QueuedConnection);
      return !stop_.load();
    };
    try {
      job(sink);
      QMetaObject::invokeMethod(
          this,
          [this] {
            active_ = false;
            emit finished();
          },
          Qt::QueuedConnection);
    } catch (const Cancelled&) {
      QMetaObject::invokeMethod(
          this,
          [this] {
            active_ = false;
            emit cancelled();
          },
          Qt::QueuedConnection);
    } catch (const std::exception& e) {
      QMetaObject::invokeMethod(
          this,
          [this, m = QString::fromUtf8(e.what())] {
            active_ = false;
            emit failed(m);
          },
          Qt::QueuedConnection);
    }
  }));
  return true;
}

}  // namespace weft::ui
