#pragma once

#include <QObject>
#include <QString>
#include <functional>
#include <optional>

#include "common/Progress.h"

namespace weft {

class Clip;

namespace ui {

class ExportDialog;
class FootageDialog;
class EstimateDialog;
class ImportDialog;
class JobRunner;
class MainWindow;

//! The jobs the window runs on its clip in the background: importing footage and layers,
//! estimating normals, propagating masks, exporting. Each reports progress in the status bar,
//! reopens the clip when its files changed and autosaves the project when it ends.
class ClipJobs : public QObject {
  Q_OBJECT
 public:
  explicit ClipJobs(MainWindow& window);

  //! Opens the import dialog for the open clip (nullptr without one).
  ImportDialog* openImportDialog();
  //! Opens the export dialog (nullptr, with a message, when there is no fit or texture yet).
  ExportDialog* openExportDialog();
  //! Carries the masks of the frames edited so far (else the current frame's) to the others,
  //! after asking unless `confirmed`; returns the job (nullptr if none started).
  JobRunner* propagateMasks(bool confirmed);
  //! Adds what moves unlike the fitted garment to the holdout layer (runHoldoutFromMotion from
  //! the project's fit result) and shows that layer, after asking unless `confirmed`; returns the
  //! job (nullptr, with a message, when there is no fit yet).
  JobRunner* holdoutFromMotion(bool confirmed);
  //! Writes the clip's physical scale into its clip.json (none: the 165 cm convention).
  void setClipScale(std::optional<double> cmPerPixel);
  //! Writes normals facing the camera on every frame of the open clip (ingest's
  //! writeFlatNormals), after asking unless `confirmed` (nullptr if no job started).
  JobRunner* writeFlatNormals(bool confirmed = false);
  //! Opens Clip ▸ Estimate… for the open clip (nullptr without one).
  EstimateDialog* openEstimateDialog();
  //! A video or a folder of images: opens the NAME.clip made for it before, else the dialog that
  //! makes one (frame range, panel, size; returned, nullptr when the clip opened at once or the
  //! file cannot be read). The caller has asked ProjectSession::mayLeave.
  FootageDialog* openFootage(const QString& path);

 private:
  //! A job of its own that reports in the status bar as "`what`: N% — step (ETA left)".
  JobRunner* job(const QString& what);
  //! A job that changes the clip's layers: it reopens the clip when it ends and says how it went.
  using ClipWork = std::function<void(const Clip&, const ProgressSink&)>;
  JobRunner* clipEdit(const QString& what, const QString& finished, const QString& stopped,
                      const QString& failedTitle, ClipWork work);

  MainWindow& window_;
};

}  // namespace ui
}  // namespace weft
