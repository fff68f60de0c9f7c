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
    // The end, signalled on the GUI thread: running() is false from there on.
    auto end = [this](auto signal) {
      QMetaObject::invokeMethod(
          this,
          [this, signal] {
            active_ = false;
            signal();
          },
          Qt::QueuedConnection);
    };
    try {
      job(sink);
      end([this] { emit finished(); });
    } catch (const Cancelled&) {
      end([this] { emit cancelled(); });
    } catch (const std::exception& e) {
      end([this, m = QString::fromUtf8(e.what())] { emit failed(m); });
    }
  }));
  return true;
}

}  // namespace weft::ui
