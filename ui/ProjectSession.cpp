#include "ProjectSession.h"

#include <QCoreApplication>
#include <QDir>
#include <QFileDialog>
#include <QFileInfo>
#include <QMenu>
#include <QMessageBox>
#include <QPushButton>
#include <QSettings>
#include <QTimer>
#include <optional>

#include "FitPanel.h"
#include "JobRunner.h"
#include "MainWindow.h"
#include "ProjectDocument.h"
#include "TexturePanel.h"
#include "common/Error.h"

namespace weft::ui {

namespace {
constexpr int kMaxRecent = 8;
const char* kRecentKey = "recentClips";
}  // namespace

ProjectSession::ProjectSession(MainWindow& window) : QObject(&window), window_(window) {
  timer_ = new QTimer(this);
  connect(timer_, &QTimer::timeout, this, &ProjectSession::autosave);
}

void ProjectSession::setAutosaveInterval(int minutes) {
  timer_->stop();
  if (minutes > 0) timer_->start(minutes * 60 * 1000);
}

QString ProjectSession::save(const QString& file) {
  if (!window_.clip()) return tr("Open a clip first: a project is a clip and its settings.");
  try {
    const Project saved = saveProjectAs(file.toStdString(), window_.currentProject());
    if (window_.document()->saved(saved, file)) window_.clipFoldersMoved();
    window_.document()->markClean(window_.currentProject());
    QFile::remove(autosavePath());  // the project file holds it all now
    window_.statusMessage(tr("Saved %1 (its masks, normals and fit in %2)")
                              .arg(file, QString::fromStdString(saved.assets)));
    return {};
  } catch (const Error& e) {
    return QString::fromStdString(e.what());
  }
}

bool ProjectSession::saveInteractively(bool choose) {
  const Clip* clip = window_.clip();
  if (!clip) return false;
  QString path = window_.projectPath();
  if (choose || path.isEmpty()) {
    const QString suggested =
        QDir(QString::fromStdString(clip->folder().parent_path().string()))
            .filePath(QString::fromStdString(clip->folder().filename().string()) + ".weft");
    path = QFileDialog::getSaveFileName(&window_, tr("Save the project"), suggested,
                                        tr("Weft projects (*.weft)"));
    if (path.isEmpty()) return false;
  }
  const QString error = save(path);
  if (!error.isEmpty()) QMessageBox::warning(&window_, tr("Cannot save the project"), error);
  return error.isEmpty();
}

bool ProjectSession::mayLeave(const QString& next) {
  if (!window_.clip()) return true;  // nothing open: nothing to lose
  QList<JobRunner*> running, disposable;
  for (JobRunner* job : window_.findChildren<JobRunner*>())
    if (job->running()) (job->disposable() ? disposable : running).push_back(job);
  auto stop = [](const QList<JobRunner*>& jobs) {
    for (JobRunner* job : jobs) job->cancel();  // all asked first, then waited for
    for (JobRunner* job : jobs) job->wait();
  };
  stop(disposable);
  if (!running.isEmpty()) {
    QMessageBox box(QMessageBox::Question, tr("A job is still running"),
                    tr("Weft is still working on this clip (a fit, an export or an import). "
                       "Cancel it and %1?")
                        .arg(next),
                    QMessageBox::NoButton, &window_);
    QPushButton* goOn = box.addButton(tr("Cancel the Job and Go On"), QMessageBox::AcceptRole);
    box.addButton(tr("Keep Running"), QMessageBox::RejectRole);
    box.exec();
    if (box.clickedButton() != static_cast<QAbstractButton*>(goOn)) return false;
    stop(running);
    QCoreApplication::processEvents();  // their ends, reported, before the project goes
  }
  if (!window_.document()->modified(window_.currentProject())) return true;
  const QString name = window_.projectPath().isEmpty()
                           ? QString::fromStdString(window_.clip()->folder().filename().string())
                           : QFileInfo(window_.projectPath()).fileName();
  const auto answer = QMessageBox::question(
      &window_, tr("Save the changes?"),
      tr("%1 has changes to its fit or texture settings that are not saved in a project. Save "
         "them before you %2?")
          .arg(name, next),
      QMessageBox::Save | QMessageBox::Discard | QMessageBox::Cancel, QMessageBox::Save);
  if (answer == QMessageBox::Cancel) return false;
  if (answer == QMessageBox::Save) return saveInteractively(false);
  QFile::remove(autosavePath());  // discarded: nothing to offer when the project opens again
  return true;
}

QString ProjectSession::open(const QString& file, Recovery recovery) {
  try {
    std::vector<std::string> warnings;
    Project p = readProject(file.toStdString(), &warnings);
    // An autosave newer than the project: the work since the last save, left by a crash. Only
    // one of this project's own clip is offered (an older Weft wrote other clips' state there).
    const QFileInfo saved(file), autosaved(file + ".autosave");
    std::optional<Project> pending;
    std::vector<std::string> autosaveWarnings;  // its own (a missing texture), if it is used
    if (recovery != Recovery::Ignore && autosaved.exists() &&
        autosaved.lastModified() > saved.lastModified()) {
      try {
        pending = readProject(autosaved.filePath().toStdString(), &autosaveWarnings);
      } catch (const Error& e) {
        warnings.push_back("its autosave cannot be used (" + std::string(e.what()) + ")");
      }
      if (pending && (pending->clip != p.clip || *pending == p)) {
        if (pending->clip != p.clip)
          warnings.push_back("its autosave " + autosaved.filePath().toStdString() +
                             " is of another clip (" + pending->clip + ") and was not used");
        pending.reset();
      }
    }
    if (pending) {
      const bool recover =
          recovery == Recovery::Recover ||
          QMessageBox::question(
              &window_, tr("Recover unsaved work?"),
              tr("%1 has an autosave newer than its last save (Weft may have stopped "
                 "unexpectedly). Open the autosaved state?")
                  .arg(file)) == QMessageBox::Yes;
      if (recover) {
        p = *pending;
        warnings.insert(warnings.end(), autosaveWarnings.begin(), autosaveWarnings.end());
        warnings.push_back("recovered from " + autosaved.filePath().toStdString() +
                           "; save to keep it");
      } else {
        pending.reset();
      }
    }
    const QString error = window_.openProjectClip(p, file);
    if (!error.isEmpty()) return error;
    if (pending) window_.document()->markRecovered();
    QString message = tr("Opened the project %1").arg(file);
    for (const std::string& w : warnings) message += "; " + QString::fromStdString(w);
    window_.statusMessage(message);
    return {};
  } catch (const Error& e) {
    return QString::fromStdString(e.what());
  }
}

QString ProjectSession::autosavePath() const {
  const QString file = window_.document()->file();
  if (!file.isEmpty()) return file + ".autosave";
  const Clip* clip = window_.clip();
  return clip ? QDir(QString::fromStdString(clip->folder().string()))
                    .filePath("results/autosave.weft")
              : QString();
}

void ProjectSession::autosave() {
  if (!window_.clip()) return;
  if (!window_.document()->modified(window_.currentProject())) {
    QFile::remove(autosavePath());  // nothing unsaved: an older autosave would offer stale work
    return;
  }
  try {
    std::filesystem::create_directories(
        std::filesystem::path(autosavePath().toStdString()).parent_path());
    writeProject(autosavePath().toStdString(), window_.currentProject());
  } catch (const std::exception& e) {
    window_.statusMessage(tr("Autosave failed: %1").arg(QString::fromUtf8(e.what())));
  }
}

void ProjectSession::setRecentMenu(QMenu* menu) {
  recentMenu_ = menu;
  updateRecentMenu();
}

void ProjectSession::rememberRecent(const QString& folder) {
  QSettings settings;
  QStringList recent = settings.value(kRecentKey).toStringList();
  recent.removeAll(folder);
  recent.prepend(folder);
  while (recent.size() > kMaxRecent) recent.removeLast();
  settings.setValue(kRecentKey, recent);
  updateRecentMenu();
}

void ProjectSession::updateRecentMenu() {
  if (!recentMenu_) return;
  recentMenu_->clear();
  const QStringList recent = QSettings().value(kRecentKey).toStringList();
  for (const QString& folder : recent)
    recentMenu_->addAction(folder, &window_, [this, folder] { window_.openClipOrExplain(folder); });
  recentMenu_->setEnabled(!recent.isEmpty());
}

}  // namespace weft::ui
