#pragma once

#include <QMainWindow>
#include <memory>
#include <optional>

#include "clip/Clip.h"

class QComboBox;
class QMenu;
class QPlainTextEdit;
class QSlider;

namespace weft {
class ColorConfig;
}

namespace weft::ui {

class ClipViewer;
class FitPanel;
class Timeline;

//! Weft's main window: the clip viewer with its layers, the timeline and the clip report.
class MainWindow : public QMainWindow {
  Q_OBJECT
 public:
  explicit MainWindow(QWidget* parent = nullptr);
  ~MainWindow() override;

  //! Opens a clip folder; returns an empty string on success, else the message shown to the user.
  QString openClip(const QString& folder);
  //! Opens a clip folder, explaining in a dialog what to do when it cannot be opened.
  void openClipOrExplain(const QString& folder);
  //! The open clip, if any.
  const Clip* clip() const { return clip_ ? &*clip_ : nullptr; }
  ClipViewer* viewer() const { return viewer_; }
  Timeline* timeline() const { return timeline_; }
  FitPanel* fitPanel() const { return fitPanel_; }
  //! Chooses the layer blended over the frame: "none", "mask", "normals" or "uv-grid".
  void setLayer(const QString& layer);
  QString layer() const;
  //! Where the open clip's fit goes: CLIP/results/fit.
  QString fitResultFolder() const;

 private:
  void buildMenus();
  void showFrame(int index);
  void openDropped(const QString& path);
  void rememberRecent(const QString& folder);
  void updateRecentMenu();

  std::shared_ptr<const ColorConfig> colors_;
  std::optional<Clip> clip_;
  ClipViewer* viewer_;
  Timeline* timeline_;
  QComboBox* layer_;
  QSlider* opacity_;
  QPlainTextEdit* report_;
  FitPanel* fitPanel_;
  QMenu* recentMenu_ = nullptr;
};

}  // namespace weft::ui
