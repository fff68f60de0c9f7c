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
  //! Opens a project: its clip, settings and texture (from its autosave when that is newer and
  //! `recovery` allows); returns "" or the message.
  QString open(const QString& file, Recovery recovery = Recovery::Ask);
  //! Writes the autosave beside the project (or in the clip folder): PROJECT.autosave.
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
