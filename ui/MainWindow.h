#pragma once

#include <QMainWindow>
#include <memory>

#include "Preferences.h"
#include "ProjectSession.h"
#include "clip/Clip.h"
#include "project/Project.h"

class QLabel;

namespace weft {
class ColorConfig;
}  // namespace weft

namespace weft::ui {

class ClipJobs;
class ClipPanel;
class ClipViewer;
class ExportDialog;
class FitPanel;
class FramePresenter;
class EstimateDialog;
class ImportDialog;
class JobRunner;
class MaskEditor;
class MaskTools;
class ProjectDocument;
class TexturePanel;
class Timeline;

//! Weft's main window: the viewer and timeline in the middle, the Clip, Fit and Texture panels
//! beside them, and the menus. It wires together the open project (ProjectDocument), what the
//! viewer shows (FramePresenter), the mask tools, the project session and the clip's jobs, each
//! its own class; the functions here are the window's whole interface to them.
class MainWindow : public QMainWindow {
  Q_OBJECT
 public:
  using Recovery = ProjectSession::Recovery;

  explicit MainWindow(QWidget* parent = nullptr);
  ~MainWindow() override;

  //! Opens a clip folder; returns an empty string on success, else the message shown to the user.
  QString openClip(const QString& folder, const QString& assets = {});
  //! Opens a clip folder, explaining in a dialog what to do when it cannot be opened; first asks
  //! about the open project's jobs and unsaved changes, unless `asked` (the caller did).
  void openClipOrExplain(const QString& folder, bool asked = false);
  //! Opens the clip of a project read from `file` with the project's settings; returns "" or the
  //! message.
  QString openProjectClip(const Project& project, const QString& file);
  //! A job changed the clip's files: open it again, keeping the frame and the mask history.
  void reopenClip();
  //! A save moved the clip's layers into the project's asset folder: work on those.
  void clipFoldersMoved();

  const Clip* clip() const;
  ProjectDocument* document() const { return document_; }
  FramePresenter* presenter() const { return presenter_; }
  ProjectSession* session() const { return session_; }
  ClipJobs* jobs() const { return jobs_; }
  ClipViewer* viewer() const { return viewer_; }
  Timeline* timeline() const { return timeline_; }
  FitPanel* fitPanel() const { return fitPanel_; }
  TexturePanel* texturePanel() const { return texturePanel_; }
  MaskEditor* maskEditor() const { return maskEditor_; }
  ClipPanel* clipPanel() const { return clipPanel_; }
  //! The Clip panel's checklist and the Fit panel's Start after the clip, its fit or its texture
  //! changed (`inspect`: read the clip's files again for the report).
  void updateClipState(bool inspect = true);
  const std::shared_ptr<const ColorConfig>& colors() const { return colors_; }
  const Preferences& preferences() const { return preferences_; }
  void statusMessage(const QString& message);
  void showCurrentFrame();

  //! The project the window describes now: the document with the Fit and Texture panels' values.
  Project currentProject() const;
  QString saveProject(const QString& file) { return session_->save(file); }
  QString openProject(const QString& file, Recovery recovery = Recovery::Ask) {
    return session_->open(file, recovery);
  }
  QString projectPath() const;
  void autosave() { session_->autosave(); }
  QString autosavePath() const { return session_->autosavePath(); }

  ImportDialog* openImportDialog();
  ExportDialog* openExportDialog();
  JobRunner* propagateMasks(bool confirmed);
  EstimateDialog* openEstimateDialog();
  //! Picks the mask tool ("none", "brush", "eraser" or "box"), as the toolbar and B / E / G do.
  void setMaskTool(const QString& tool);
  //! Chooses the layer blended over the frame (FramePresenter::setLayer).
  void setLayer(const QString& layer);
  QString layer() const;
  //! Applies and keeps preferences (the OCIO config, display and view the viewer uses, the
  //! autosave interval); returns "" or why the config cannot be used (nothing changes then).
  QString applyPreferences(const Preferences& preferences);
  //! What draws the re-textured layer: "GPU: OpenGL ..." or "CPU (why there is no GPU preview)".
  QString previewBackend() const;
  //! Opens a dropped or chosen path: an image is the texture, a clip (or a file in one) opens,
  //! a video or a folder of images becomes a clip beside it.
  //! What `weft PATH` or a drop names: a project (.weft), a clip folder, a file of a clip, a video
  //! or an image folder (made into a clip), or an image (the open clip's texture).
  void openDropped(const QString& path);
  QString proxyFolder() const;
  QString fitResultFolder() const;

 protected:
  //! Closing asks about running jobs and unsaved changes first (ProjectSession::mayLeave).
  void closeEvent(QCloseEvent* event) override;

 private:
  void buildDocks();
  //! Points the panels and tools at the document's clip, from its first frame.
  void showOpenedClip(const QString& folder);

  Preferences preferences_;
  std::shared_ptr<const ColorConfig> colors_;
  ProjectDocument* document_;
  ClipViewer* viewer_;
  Timeline* timeline_;
  ClipPanel* clipPanel_;
  FitPanel* fitPanel_;
  TexturePanel* texturePanel_;
  MaskEditor* maskEditor_;
  FramePresenter* presenter_;
  MaskTools* maskTools_;
  ProjectSession* session_;
  ClipJobs* jobs_;
  QLabel* backendLabel_;
};

}  // namespace weft::ui
