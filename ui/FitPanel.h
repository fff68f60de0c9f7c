#pragma once

#include <QWidget>

#include "uvfit/FitSettings.h"

class QCheckBox;
class QComboBox;
class QLabel;
class QProgressBar;
class QPushButton;
class QSpinBox;
class QDoubleSpinBox;

namespace weft::ui {

class FitController;
class LossChart;

//! The Fit panel: a quality preset and the number of steps, advanced settings (the FitSettings
//! an artist may want to change), Start / Pause / Resume / Cancel, a progress bar with the time
//! left, and a live chart of the losses. The work runs in a FitController.
class FitPanel : public QWidget {
  Q_OBJECT
 public:
  explicit FitPanel(QWidget* parent = nullptr);

  //! The clip to fit and the folder its result goes to ("" disables the panel).
  void setClip(const QString& clipFolder, const QString& assets, const QString& resultFolder);
  //! Whether the clip's result folder holds a finished fit.
  bool fitted() const;
  //! Why the clip cannot be fitted yet ("": it can); Start stays disabled and says why.
  void setBlocker(const QString& reason);
  //! The settings the controls describe.
  FitSettings settings() const;
  //! Shows these settings (a project's): their quality preset and number of steps.
  void setSettings(const FitSettings& settings);
  FitController* controller() const { return controller_; }
  QPushButton* startButton() const { return start_; }
  QPushButton* pauseButton() const { return pause_; }
  QPushButton* cancelButton() const { return cancel_; }
  QSpinBox* stepsBox() const { return steps_; }
  QPushButton* resumeButton() const { return resume_; }
  QProgressBar* progressBar() const { return progress_; }
  //! Loss points charted so far (all series together).
  int chartedPoints() const;

 signals:
  //! A fit started (or resumed).
  void fitStarted();
  //! A fit finished and wrote its result folder.
  void resultReady(const QString& resultFolder);
  void statusMessage(const QString& message);

 private:
  void begin(bool resume);
  void setRunning(bool running);
  //! The status line of a panel at rest: why the clip cannot be fitted, or what its result
  //! folder holds.
  void showResultState();
  //! After a fit from scratch: the checkpoint it set aside comes back (`restore`: it was cancelled
  //! or failed) or goes (it finished or paused with its own).
  void keepPreviousCheckpoint(bool restore);
  //! Shows a preset's (or a project's) advanced values.
  void showAdvanced(const FitSettings& s);

  QString clip_, assets_, result_, blocker_;
  FitController* controller_;
  QComboBox* preset_;
  QSpinBox* steps_;
  QPushButton* start_;
  QPushButton* pause_;
  QPushButton* cancel_;
  bool discardOnStop_ = false;  // Cancel (not Pause): the checkpoint goes too
  QWidget* advanced_;
  QSpinBox* workingSize_;
  QComboBox* solver_;
  QSpinBox* fieldFrames_;
  QSpinBox* batch_;
  QDoubleSpinBox* learningRate_;
  QDoubleSpinBox* weightProx_;
  QDoubleSpinBox* weightTmp_;
  QDoubleSpinBox* foldHidden_;
  QCheckBox* proxyAlongFlow_;
  QCheckBox* stopOnPlateau_;
  QSpinBox* layers_;
  QSpinBox* width_;
  QSpinBox* seed_;
  QComboBox* device_;
  QPushButton* resume_;
  QProgressBar* progress_;
  QLabel* status_;
  LossChart* chart_;
  FitSettings base_;  // the settings the preset and steps are applied to (a project's own)
};

}  // namespace weft::ui
