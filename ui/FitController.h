#pragma once

#include <QObject>
#include <QString>
#include <atomic>
#include <memory>

#include "clip/UvMap.h"
#include "uvfit/FitSettings.h"

namespace weft::ui {

class JobRunner;

//! The thin adapter between the GUI and core's fit job: runs runFit in a JobRunner and adds the
//! trainer's losses as a signal. Cancelling asks the job to stop at its next report; it writes a
//! checkpoint, from which a start with `resume` continues.
class FitController : public QObject {
  Q_OBJECT
 public:
  explicit FitController(QObject* parent = nullptr);
  ~FitController() override;

  //! Starts a fit of the clip folder (its layers from `assets` when set) into `result` (false: one
  //! is already running).
  bool start(const QString& clipFolder, const QString& assets, const FitSettings& settings,
             const QString& result, bool resume = false);
  void cancel();
  bool running() const;
  //! The frame whose map the live preview shows (the viewer's), and how often it is drawn.
  void setLiveMapFrame(int frame) { liveMapFrame_ = frame; }
  void setLiveMapSeconds(double seconds) { liveMapSeconds_ = seconds; }
  //! Blocks until the running fit has ended (tests, closing the window).
  void wait();

 signals:
  void progressed(double fraction, const QString& message, const QString& eta);
  //! Losses every ten steps.
  void stepped(int iteration, double total, double geo, double prox, double tmp);
  //! The current network's map of one frame, every few seconds while training runs.
  void liveMapReady(int frame, std::shared_ptr<const UvMap> map);
  //! The fit ended: finished, cancelled (with its checkpoint kept) or failed with a message.
  void finished(const QString& result);
  void cancelled(const QString& result);
  void failed(const QString& message);

 private:
  JobRunner* runner_;
  QString result_;
  std::atomic<int> liveMapFrame_{0};
  double liveMapSeconds_ = 3;
};

}  // namespace weft::ui
