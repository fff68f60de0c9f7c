#pragma once

#include <QDialog>
#include <memory>

#include "retexture/ExportJob.h"
#include "retexture/RenderJob.h"

class QCheckBox;
class QLabel;
class QLineEdit;
class QProgressBar;
class QPushButton;
class QSpinBox;

namespace weft {
class Clip;
class ColorConfig;
}  // namespace weft

namespace weft::ui {

class JobRunner;

//! Export: the re-textured frames as a video or an image sequence, and optionally the passes for
//! compositing, over a frame range; runs in the background with progress and Cancel. The settings
//! are core's RenderSettings and ExportSettings, unchanged: the project's render settings with the
//! output and frame range chosen here.
class ExportDialog : public QDialog {
  Q_OBJECT
 public:
  ExportDialog(const Clip& clip, std::shared_ptr<const ColorConfig> colors,
               const QString& resultFolder, const RenderSettings& render,
               QWidget* parent = nullptr);

  QLineEdit* output() const { return output_; }
  QLineEdit* passesFolder() const { return passesFolder_; }
  QCheckBox* pass(const QString& name) const;
  QSpinBox* firstFrame() const { return first_; }
  QSpinBox* lastFrame() const { return last_; }
  QPushButton* exportButton() const { return export_; }
  QPushButton* cancelButton() const { return cancel_; }
  JobRunner* runner() const { return runner_; }

  RenderSettings renderSettings() const;
  ExportSettings exportSettings() const;

 private:
  void run();

  const Clip& clip_;
  std::shared_ptr<const ColorConfig> colors_;
  QString result_;
  RenderSettings render_;  // the project's: texture, shading, feather, codec, audio, numbering
  QLineEdit* output_;
  QLineEdit* passesFolder_;
  std::vector<QCheckBox*> passes_;
  QSpinBox* first_;
  QSpinBox* last_;
  QProgressBar* progress_;
  QLabel* status_;
  QPushButton* export_;
  QPushButton* cancel_;
  JobRunner* runner_;
};

}  // namespace weft::ui
