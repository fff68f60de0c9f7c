#pragma once

#include <QDialog>
#include <QImage>
#include <memory>

#include "ingest/Import.h"

class QComboBox;
class QLabel;
class QLineEdit;
class QProgressBar;
class QPushButton;
class QSpinBox;

namespace weft {
class ColorConfig;
}  // namespace weft

namespace weft::ui {

class JobRunner;

//! File ▸ Open Video… / Open Footage: a video or an image folder made into a new clip with the
//! importer's options (frame range, step, a panel of the picture, a size limit), previewed on a
//! frame with the crop drawn on it before anything is written; the import runs in the background
//! with progress and Cancel.
class FootageDialog : public QDialog {
  Q_OBJECT
 public:
  FootageDialog(const QString& source, std::shared_ptr<const ColorConfig> colors,
                QWidget* parent = nullptr);

  //! What the controls describe (throws weft::Error for a malformed crop).
  ImportSettings settings() const;
  QString clipFolder() const;
  QComboBox* panel() const { return panel_; }
  QSpinBox* lastFrame() const { return end_; }
  QSpinBox* step() const { return step_; }
  QPushButton* importButton() const { return import_; }
  JobRunner* runner() const { return runner_; }

 signals:
  //! The clip was written: the window opens it.
  void imported(const QString& clipFolder);

 private:
  void showPreview();
  void run();

  QString source_;
  std::shared_ptr<const ColorConfig> colors_;
  int sourceFrames_ = 0;
  double sourceFps_ = 0;  // 0: images
  QImage picture_;        // the frame previewed, as stored
  QLineEdit* out_;
  QSpinBox* start_;
  QSpinBox* end_;
  QSpinBox* step_;
  QComboBox* panel_;
  QLineEdit* crop_;
  QSpinBox* maxSize_;
  QLabel* preview_;
  QLabel* summary_;
  QProgressBar* progress_;
  QPushButton* import_;
  QPushButton* cancel_;
  JobRunner* runner_;
};

}  // namespace weft::ui
