#pragma once

#include <QFutureWatcher>
#include <QObject>
#include <QString>
#include <QThreadPool>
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
  //! A job whose work is a cache that is made again when needed (a texture's MIP levels, the
  //! proxy): leaving the project stops it without asking.
  void setDisposable(bool disposable) { disposable_ = disposable; }
  bool disposable() const { return disposable_; }
  void wait() { watcher_.waitForFinished(); }

 signals:
  void progressed(double fraction, const QString& message, const QString& eta);
  void finished();
  void cancelled();
  void failed(const QString& message);

 private:
  // A thread of its own: a job runs for minutes, and Qt draws scaled images on the global pool's
  // threads (the viewer's paint waited seconds for them while two jobs held both).
  QThreadPool thread_;
  QFutureWatcher<void> watcher_;
  std::atomic<bool> stop_{false};
  bool active_ = false;  // on the GUI thread only
  bool disposable_ = false;
};

}  // namespace weft::ui
