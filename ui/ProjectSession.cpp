#include "ProjectSession.h"

#include <QDir>
#include <QFileInfo>
#include <QMenu>
#include <QMessageBox>
#include <QSettings>
#include <QTimer>

#include "FitPanel.h"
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
    window_.statusMessage(tr("Saved %1 (its masks, normals and fit in %2)")
                              .arg(file, QString::fromStdString(saved.assets)));
    return {};
  } catch (const Error& e) {
    return QString::fromStdString(e.what());
  }
}

QString ProjectSession::open(const QString& file, Recovery recovery) {
  try {
    std::vector<std::string> warnings;
    Project p = readProject(file.toStdString(), &warnings);
    // An autosave newer than the project: the work since the last save, left by a crash.
    const QFileInfo saved(file), autosaved(file + ".autosave");
    if (recovery != Recovery::Ignore && autosaved.exists() &&
        autosaved.lastModified() > saved.lastModified()) {
      const bool recover =
          recovery == Recovery::Recover ||
          QMessageBox::question(
              &window_, tr("Recover unsaved work?"),
              tr("%1 has an autosave newer than its last save (Weft may have stopped "
                 "unexpectedly). Open the autosaved state?")
                  .arg(file)) == QMessageBox::Yes;
      if (recover) {
        p = readProject(autosaved.filePath().toStdString(), &warnings);
        warnings.push_back("recovered from " + autosaved.filePath().toStdString() +
                           "; save to keep it");
      }
    }
    const QString error = window_.openProjectClip(p, file);
    if (!error.isEmpty()) return error;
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
