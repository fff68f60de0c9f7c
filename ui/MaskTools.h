#pragma once

#include <QObject>
#include <QString>

class QAction;
class QComboBox;
class QSpinBox;

namespace weft::ui {

class MainWindow;
class MaskEditor;

//! The Mask toolbar: what to paint (the garment's mask or the holdout in front of it), brush,
//! eraser and GrabCut box over the viewer, Refine and Propagate, and the brush's size and
//! hardness, driving the window's MaskEditor.
class MaskTools : public QObject {
  Q_OBJECT
 public:
  MaskTools(MainWindow& window, MaskEditor* editor);
  //! "none", "brush", "eraser" or "box", as the toolbar and B / E / G do.
  void setTool(const QString& tool);

 private:
  MainWindow& window_;
  MaskEditor* editor_;
  QAction* brush_;
  QAction* eraser_;
  QAction* box_;
  QComboBox* layer_;
  QSpinBox* size_;
  QSpinBox* hardness_;
};

}  // namespace weft::ui
