#pragma once

#include <QFutureWatcher>
#include <QObject>
#include <QString>
#include <atomic>
#include <functional>

#include "common/Progress.h"

namespace weft::ui {

//! Runs one core job (anything taking a ProgressSink) on a worker thread and turns its progress
//! into queued signals; cancel() makes the job's next report throw Cancelled.
class JobRunner : public QObject {
  Q_OBJECT
 public:
  using Job = std::function<void(const ProgressSink&)>;

  explicit JobRunner(QObject* parent = nullptr);
  ~JobRunner() override;

  //! False when a job is already running.
  bool start(Job job);
  void cancel() { stop_ = true; }
  //! From start() until its end is signalled (finished, cancelled or failed).
  bool running() const { return active_; }
  void wait() { watcher_.waitForFinished(); }

 signals:
  void progressed(double fraction, const QString& message, const QString& eta);
  void finished();
  void cancelled();
  void failed(const QString& message);

 private:
  QFutureWatcher<void> watcher_;
  std::atomic<bool> stop_{false};
  bool active_ = false;  // on the GUI thread only
};

}  // namespace weft::ui
