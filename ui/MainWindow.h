#pragma once

#include <QMainWindow>
#include <QPointer>
#include <memory>
#include <optional>

#include "Preferences.h"
#include "clip/Clip.h"
#include "project/Project.h"

class QComboBox;
class QMenu;
class QPlainTextEdit;
class QSlider;
class QSpinBox;
class QAction;

namespace weft {
class ColorConfig;
class FabricTexture;
class ShadingEstimator;
}  // namespace weft

namespace weft::ui {

class ClipViewer;
class ExportDialog;
class ImportDialog;
class FitPanel;
class MaskEditor;
class TexturePanel;
class JobRunner;
class GpuPreview;
class Timeline;

//! Weft's main window: the clip viewer with its layers, the timeline and the clip report.
class MainWindow : public QMainWindow {
  Q_OBJECT
 public:
  explicit MainWindow(QWidget* parent = nullptr);
  ~MainWindow() override;

  //! Opens a clip folder; returns an empty string on success, else the message shown to the user.
  QString openClip(const QString& folder, const QString& assets = {});
  //! Opens a clip folder, explaining in a dialog what to do when it cannot be opened.
  void openClipOrExplain(const QString& folder);
  //! The job importing a dropped image sequence (nullptr before the first).
  JobRunner* footageImport() const;
  //! The open clip, if any.
  const Clip* clip() const { return clip_ ? &*clip_ : nullptr; }
  ClipViewer* viewer() const { return viewer_; }
  Timeline* timeline() const { return timeline_; }
  FitPanel* fitPanel() const { return fitPanel_; }
  TexturePanel* texturePanel() const { return texturePanel_; }
  MaskEditor* maskEditor() const { return maskEditor_; }
  //! The project the window describes now: its clip, the Fit panel's settings, the texture.
  Project currentProject() const;
  //! Saves it to `file` (atomically); returns "" or the message shown to the user.
  QString saveProject(const QString& file);
  //! What to do when a project's autosave is newer than the project (after a crash).
  enum class Recovery { Ask, Recover, Ignore };
  //! Opens a project: its clip, settings and texture (from its autosave when that is newer and
  //! `recovery` allows); returns "" or the message.
  QString openProject(const QString& file, Recovery recovery = Recovery::Ask);
  QString projectPath() const { return projectPath_; }
  //! Writes the autosave beside the project (or in the clip folder): PROJECT.autosave.
  void autosave();
  QString autosavePath() const;

  //! Opens the import dialog for the open clip (nullptr without one).
  ImportDialog* openImportDialog();
  //! Opens the export dialog (nullptr, with a message, when there is no fit or texture yet).
  ExportDialog* openExportDialog();
  //! Carries the masks of the frames edited so far (else the current frame's) to the others in
  //! the background, after asking unless `confirmed`; returns the job (nullptr if none started).
  JobRunner* propagateMasks(bool confirmed);
  //! Runs a user's TorchScript normal estimator (MODEL.json beside it) over the frames in the
  //! background; its convention warnings are shown when it ends. Returns the job.
  JobRunner* estimateNormals(const QString& model);
  //! Picks the mask tool ("none", "brush", "eraser" or "box"), as the toolbar and B / E / G do.
  void setMaskTool(const QString& tool);
  //! Chooses the layer blended over the frame: "none", "mask", "normals", "proxy-grid", "uv-grid",
  //! "uv-colours", "fit-quality", "retextured" (the render of the frame with the texture panel's
  //! texture) or "split" (before on the left, after on the right).
  void setLayer(const QString& layer);
  QString layer() const;
  //! Applies and keeps preferences (the OCIO config, display and view the viewer uses, the
  //! autosave interval); returns "" or why the config cannot be used (nothing changes then).
  QString applyPreferences(const Preferences& preferences);
  //! What draws the re-textured layer: "GPU: OpenGL ..." or "CPU (why there is no GPU preview)".
  QString previewBackend() const { return previewBackend_; }
  const Preferences& preferences() const { return preferences_; }
  //! How tall the person is in pixels: DensePose's extent on frame 0, else the frame's height.
  static int personHeightPixels(const Clip& clip);
  //! Where the proxy's UV maps go, beside the fit result (RESULT/../proxy).
  QString proxyFolder() const;
  //! Where the open clip's fit goes: the project's result folder (by default CLIP/results/fit).
  QString fitResultFolder() const;

 private:
  void buildMenus();
  void showFrame(int index);
  void openDropped(const QString& path);
  //! A video or a folder of images that is not a clip yet: makes NAME.clip beside it and opens it.
  void openFootage(const QString& path);
  void rememberRecent(const QString& folder);
  //! The re-textured frame as the viewer shows it: drawn by the GPU preview where there is one,
  //! else by the render job's own per-frame function.
  QImage retexturedPreview(int index, float opacity);
  void buildProxy();
  //! The on-canvas placement handles, shown with the Place tool over the re-textured layers.
  void updatePlacementHandles(int index, const std::string& layer);
  void dragPlacement(const QString& handle, QPointF from, QPointF to);
  void resetPreviewShading();
  //! A job changed the clip's files: open it again (it lists its layers when opened), keeping the
  //! frame and the mask history, and drop the preview computed from the old layers.
  void reopenClip();
  //! Removes the proxy built from the masks and DensePose, so it is built again when next shown.
  void discardProxy();
  void resetPreviewTexture();
  //! Gives the GPU preview the display transform of the preferences (or drops it, saying why).
  void updateGpuDisplay();
  void updateRecentMenu();

  Preferences preferences_;
  std::shared_ptr<const ColorConfig> colors_;
  std::optional<Clip> clip_;
  ClipViewer* viewer_;
  Timeline* timeline_;
  QComboBox* layer_;
  QSlider* opacity_;
  QSpinBox* gridSpacing_ = nullptr;
  QAction* gridAction_ = nullptr;
  QSlider* split_ = nullptr;
  QAction* splitAction_ = nullptr;
  JobRunner* proxyRunner_ = nullptr;
  QPointer<JobRunner> importRunner_;  // the last footage import (tests wait on it)
  QPlainTextEdit* report_;
  FitPanel* fitPanel_;
  TexturePanel* texturePanel_;
  MaskEditor* maskEditor_;
  QAction* brush_ = nullptr;
  QAction* eraser_ = nullptr;
  QAction* box_ = nullptr;
  QAction* place_ = nullptr;
  //! Where the placement handles sit on a frame and the fitted map under them, read once per
  //! frame rather than on every mouse move of a drag.
  struct PlacementAnchor {
    int frame = -1;
    QPointF centre;
    double radius = 0;     // 0: no garment on the frame
    bool onCloth = false;  // the map is valid, with neighbours, under the centre
    double u = 0, v = 0;   // the map there, in its pixels of arc length
    float jacobian[4] = {1, 0, 0, 1};
  };
  PlacementAnchor placementAnchor(int index) const;
  PlacementAnchor anchor_;
  QSpinBox* hardness_ = nullptr;
  QSpinBox* brushSize_ = nullptr;
  // The re-textured preview's shading and texture, kept while the clip, fit and placement stay.
  std::unique_ptr<ShadingEstimator> previewShading_;
  std::unique_ptr<FabricTexture> previewTexture_;
  std::unique_ptr<GpuPreview> gpu_;
  QString previewBackend_;
  class QLabel* backendLabel_ = nullptr;
  std::shared_ptr<const UvMap> liveMap_;  // the training network's map of liveFrame_
  int liveFrame_ = -1;
  int gpuFrame_ = -1;  // the frame whose layers the GPU preview holds
  bool gpuTextureStale_ = true;
  QMenu* recentMenu_ = nullptr;
  QString projectPath_;
  std::string projectResult_;  // the open project's own result folder ("": the default)
  class QTimer* autosaveTimer_ = nullptr;
};

}  // namespace weft::ui
