#include "ClipJobs.h"

#include <QFileInfo>
#include <QLineEdit>
#include <QMessageBox>
#include <QPlainTextEdit>
#include <memory>

#include "EstimateDialog.h"
#include "ExportDialog.h"
#include "FitPanel.h"
#include "FootageDialog.h"
#include "FramePresenter.h"
#include "ImportDialog.h"
#include "JobRunner.h"
#include "MainWindow.h"
#include "MaskEditor.h"
#include "ProjectDocument.h"
#include "ProjectSession.h"
#include "TexturePanel.h"
#include "Timeline.h"
#include "common/Error.h"
#include "ingest/Import.h"
#include "ingest/MaskJob.h"
#include "ingest/Normals.h"
#include "uvfit/MotionHoldout.h"

namespace weft::ui {

ClipJobs::ClipJobs(MainWindow& window) : QObject(&window), window_(window) {}

JobRunner* ClipJobs::job(const QString& what) {
  auto* runner = new JobRunner(this);
  connect(
      runner, &JobRunner::progressed, this,
      [this, what](double f, const QString& m, const QString& eta) {
        window_.statusMessage(tr("%1: %2% — %3 (%4 left)").arg(what).arg(int(f * 100)).arg(m, eta));
      });
  return runner;
}

ImportDialog* ClipJobs::openImportDialog() {
  const Clip* clip = window_.clip();
  if (!clip) {
    QMessageBox::information(&window_, tr("Import"),
                             tr("Open a clip first: layers are imported into it."));
    return nullptr;
  }
  auto* dialog = new ImportDialog(QString::fromStdString(clip->folder().string()),
                                  QString::fromStdString(clip->assetFolder().string()),
                                  window_.colors(), &window_);
  dialog->setAttribute(Qt::WA_DeleteOnClose);
  connect(dialog, &ImportDialog::imported, this, [this] {
    window_.session()->autosave();  // after each finished job
    window_.presenter()->discardProxy();
    window_.reopenClip();
  });
  dialog->show();
  return dialog;
}

ExportDialog* ClipJobs::openExportDialog() {
  QString missing;
  const QString result = window_.document()->resultFolder();
  if (!window_.clip())
    missing = tr("Open a clip first.");
  else if (!std::filesystem::exists(std::filesystem::path(result.toStdString()) / "uv"))
    missing = tr(
        "Fit the clip first (the Fit panel): the export draws the texture through the fitted map.");
  else if (window_.texturePanel()->placement().file.empty())
    missing = tr("Choose a texture first: click one on the shelf or drop an image on the viewer.");
  if (!missing.isEmpty()) {
    QMessageBox::information(&window_, tr("Export"), missing);
    return nullptr;
  }
  auto* dialog = new ExportDialog(*window_.clip(), window_.colors(), result,
                                  window_.currentProject().render, &window_);
  dialog->setAttribute(Qt::WA_DeleteOnClose);
  connect(dialog->runner(), &JobRunner::finished, this, [this, dialog] {
    // The project remembers where it was exported (saved with it), for the next export.
    window_.document()->setRenderOutput(dialog->output()->text().toStdString());
    window_.session()->autosave();  // after each finished job
  });
  dialog->show();
  return dialog;
}

EstimateDialog* ClipJobs::openEstimateDialog() {
  const Clip* clip = window_.clip();
  if (!clip) {
    QMessageBox::information(&window_, tr("Estimate"),
                             tr("Open a clip first: its layers are estimated from its frames."));
    return nullptr;
  }
  auto* dialog = new EstimateDialog(QString::fromStdString(clip->folder().string()),
                                    QString::fromStdString(clip->assetFolder().string()),
                                    window_.fitPanel()->settings().device, &window_);
  dialog->setAttribute(Qt::WA_DeleteOnClose);
  connect(dialog, &EstimateDialog::estimated, this, [this] {
    window_.presenter()->discardProxy();  // the masks may have changed
    window_.reopenClip();
    window_.session()->autosave();  // after each finished job
  });
  dialog->show();
  return dialog;
}

JobRunner* ClipJobs::propagateMasks(bool confirmed) {
  const Clip* clip = window_.clip();
  if (!clip) return nullptr;
  const int current = window_.timeline()->frame();
  std::vector<int> keys = window_.maskEditor()->editedFrames();
  if (keys.empty() && clip->has(ClipLayer::Mask, current)) keys = {current};
  if (keys.empty()) {
    QMessageBox::information(
        &window_, tr("Propagate"),
        tr("Paint or box the garment's mask on a frame first: its mask is carried to the others."));
    return nullptr;
  }
  std::sort(keys.begin(), keys.end());
  QStringList names;
  for (int k : keys) names << QString::number(k);
  if (!confirmed &&
      QMessageBox::question(
          &window_, tr("Propagate the masks?"),
          tr("Carry the masks of frame(s) %1 to the other %2 frames along the optical flow, "
             "following the garment's edge by its colours? Their masks are replaced; the "
             "keyframes stay exactly as they are.")
              .arg(names.join(", "))
              .arg(clip->frameCount() - int(keys.size()))) != QMessageBox::Yes)
    return nullptr;
  MaskSettings settings;
  settings.propagateFrom = keys;
  return clipEdit(tr("Propagating"), tr("Propagated the masks to every frame"),
                  tr("Propagation stopped"), tr("Cannot propagate the masks"),
                  [settings](const Clip& clip, const ProgressSink& progress) {
                    runMaskEdit(clip, settings, progress);
                  });
}

JobRunner* ClipJobs::holdoutFromMotion(bool confirmed) {
  const Clip* clip = window_.clip();
  if (!clip) return nullptr;
  const std::filesystem::path result = window_.document()->resultFolder().toStdString();
  if (!std::filesystem::exists(result / "uv")) {
    QMessageBox::information(&window_, tr("Holdout from motion"),
                             tr("Fit the clip first (the Fit panel): what moves unlike the fitted "
                                "garment is held out."));
    return nullptr;
  }
  if (!confirmed &&
      QMessageBox::question(
          &window_, tr("Find the holdout from motion?"),
          tr("Hold out what moves unlike the fitted garment in front of it (a hand, an arm "
             "passing)? It is added to the holdout layer, which you can then paint and erase; fit "
             "again afterwards so that the fit leaves it out.")) != QMessageBox::Yes)
    return nullptr;
  JobRunner* runner =
      clipEdit(tr("Holdout from motion"), tr("Added the holdout found from motion"),
               tr("Holdout from motion stopped"), tr("Cannot find the holdout from motion"),
               [result](const Clip& clip, const ProgressSink& progress) {
                 runHoldoutFromMotion(clip, result, MotionHoldoutSettings{}, progress);
               });
  connect(runner, &JobRunner::finished, this, [this] { window_.setLayer("holdout"); });
  return runner;
}

void ClipJobs::setClipScale(std::optional<double> cm) {
  const Clip* clip = window_.clip();
  if (!clip) return;
  try {
    // The file's own settings (in memory an asset folder's normals change the convention).
    const std::filesystem::path file = clip->folder() / "clip.json";
    ClipSettings settings = clip->hasSettingsFile() ? readClipSettings(file) : ClipSettings{};
    settings.cmPerPixel = cm;
    writeClipSettings(file, settings);
    window_.reopenClip();
    window_.statusMessage(cm ? tr("Clip scale: %1 cm per pixel").arg(*cm)
                             : tr("Clip scale: a 165 cm person fills the frame"));
  } catch (const Error& e) {
    QMessageBox::warning(&window_, tr("Cannot set the clip's scale"),
                         QString::fromStdString(e.what()));
  }
}

JobRunner* ClipJobs::writeFlatNormals(bool confirmed) {
  if (!window_.clip()) return nullptr;
  if (!confirmed &&
      QMessageBox::question(
          &window_, tr("Write flat normals?"),
          tr("Give every frame normals facing the camera (replacing any it has)? The fit then "
             "follows the proxy and the flow, not the cloth's relief: good for a first look, "
             "less for folds. Normals from a model (Estimate…) or another tool (Import…) do "
             "better.")) != QMessageBox::Yes)
    return nullptr;
  return clipEdit(tr("Flat normals"), tr("Wrote flat normals"), tr("Flat normals stopped"),
                  tr("Cannot write flat normals"),
                  [](const Clip& clip, const ProgressSink&) { weft::writeFlatNormals(clip); });
}

JobRunner* ClipJobs::clipEdit(const QString& what, const QString& finished, const QString& stopped,
                              const QString& failedTitle, ClipWork work) {
  const Clip* clip = window_.clip();
  const std::string folder = clip->folder().string(), assets = clip->assetFolder().string();
  JobRunner* runner = job(what);
  auto done = [this, runner](const QString& message) {
    window_.presenter()->discardProxy();
    window_.reopenClip();
    window_.statusMessage(message);
    runner->deleteLater();
  };
  connect(runner, &JobRunner::finished, this, [this, done, finished] {
    done(finished);
    window_.session()->autosave();  // after each finished job
  });
  connect(runner, &JobRunner::cancelled, this, [done, stopped] { done(stopped); });
  connect(runner, &JobRunner::failed, this, [this, done, failedTitle](const QString& m) {
    done(failedTitle);
    QMessageBox::warning(&window_, failedTitle, m);
  });
  runner->start([folder, assets, work](const ProgressSink& progress) {
    work(Clip::open(folder, assets), progress);
  });
  return runner;
}

FootageDialog* ClipJobs::openFootage(const QString& path) {
  // The clip made for it sits beside it, NAME.clip, and opens as it is when dropped again.
  const QFileInfo info(path);
  const QString made = info.absolutePath() + "/" +
                       (info.isDir() ? info.fileName() : info.completeBaseName()) + ".clip";
  if (QFileInfo::exists(made + "/clip.json")) {
    window_.openClipOrExplain(made, true);
    return nullptr;
  }
  FootageDialog* dialog = nullptr;
  try {
    dialog = new FootageDialog(path, window_.colors(), &window_);
  } catch (const Error& e) {
    QMessageBox::warning(
        &window_, tr("Cannot open the file"),
        tr("%1\n\nDrop a video, an image-sequence folder or a clip folder (docs/clip-format.md).")
            .arg(QString::fromStdString(e.what())));
    return nullptr;
  }
  // Window-modal: nothing changes in the window while the clip is made, so the answer the user
  // gave before the dialog (ProjectSession::mayLeave) still holds when it opens.
  dialog->setWindowModality(Qt::WindowModal);
  dialog->setAttribute(Qt::WA_DeleteOnClose);
  connect(dialog, &FootageDialog::imported, this, [this](const QString& folder) {
    window_.openClipOrExplain(folder, true);
    if (window_.clip()) window_.session()->autosave();
  });
  dialog->show();
  return dialog;
}

}  // namespace weft::ui
