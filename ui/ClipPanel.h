#pragma once

#include <QWidget>

class QLabel;
class QPlainTextEdit;
class QPushButton;
class QVBoxLayout;

namespace weft {
class Clip;
class ColorConfig;
}  // namespace weft

namespace weft::ui {

//! The Clip panel. On top, a checklist of what the open clip has and what a fit and a re-texture
//! still need, a line each (frames, garment mask, normals, fit, texture) with a tick or a cross
//! and, beside a cross, the buttons that make what is missing; below, the full report of the
//! clip's files (core's inspectClip).
class ClipPanel : public QWidget {
  Q_OBJECT
 public:
  explicit ClipPanel(QWidget* parent = nullptr);

  //! Shows the clip's state (nullptr: no clip); `fitted` and `textured` say whether the project
  //! has a fit result and a texture. `inspect`: read the clip's files again for the report.
  void showClip(const Clip* clip, const ColorConfig& colors, bool fitted, bool textured,
                bool inspect = true);
  //! The line of one item ("frames", "mask", "normals", "fit", "texture").
  QLabel* line(const QString& item) const;
  QPushButton* button(const QString& action) const;

 signals:
  //! A button was pressed: "box" (draw a box), "estimate", "import-masks", "import-normals",
  //! "flat-normals" or "fit".
  void actionRequested(const QString& action);

 private:
  void showChecklist(const Clip* clip, bool fitted, bool textured);
  void addLine(const QString& item, const QStringList& actions);

  QVBoxLayout* lines_;
  QPlainTextEdit* report_;
};

}  // namespace weft::ui
