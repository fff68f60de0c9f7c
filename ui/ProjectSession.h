#pragma once

#include <QObject>
#include <QString>

class QMenu;
class QTimer;

namespace weft::ui {

class MainWindow;

//! The project's life in the window: save, open (offering an autosave newer than the project
//! after a crash), autosave at the preferences' interval and after each finished job, and the
//! recent-clips menu.
class ProjectSession : public QObject {
  Q_OBJECT
 public:
  //! What to do when a project's autosave is newer than the project (after a crash).
  enum class Recovery { Ask, Recover, Ignore };

  explicit ProjectSession(MainWindow& window);

  //! Saves the open project to `file` (atomically); returns "" or the message shown to the user.
  QString save(const QString& file);
  //! Saves to the project's file, or to one the user chooses (Save As when `choose` or when
  //! there is none yet), explaining a failure in a dialog; false when nothing was saved.
  bool saveInteractively(bool choose);
  //! Before the window's project goes (another clip or project opens, or the window closes):
  //! asks whether to stop the jobs still running on it, and to save unsaved changes (Save /
  //! Discard / Cancel). True: go on (at once without a clip); false: the user chose to stay (or
  //! the save failed).
  bool mayLeave(const QString& next);
  //! Opens a project: its clip, settings and texture (from its autosave when that is newer and
  //! `recovery` allows); returns "" or the message.
  QString open(const QString& file, Recovery recovery = Recovery::Ask);
  //! Writes the unsaved changes beside the project (PROJECT.weft.autosave, or
  //! CLIP/results/autosave.weft for a clip without one); without changes, removes a stale one.
  void autosave();
  QString autosavePath() const;
  //! Autosaves every `minutes` (0: only after jobs).
  void setAutosaveInterval(int minutes);

  //! Fills `menu` with the recent clips and keeps it up to date.
  void setRecentMenu(QMenu* menu);
  void rememberRecent(const QString& folder);

 private:
  void updateRecentMenu();

  MainWindow& window_;
  QTimer* timer_;
  QMenu* recentMenu_ = nullptr;
};

}  // namespace weft::ui
