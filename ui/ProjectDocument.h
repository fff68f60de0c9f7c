#pragma once

#include <QObject>
#include <QString>
#include <optional>

#include "clip/Clip.h"
#include "project/Project.h"

namespace weft::ui {

//! The open project: its clip, asset and result folders, fit settings and the whole of its render
//! settings, as one value (core's Project). A project opened from a file keeps every field it was
//! saved with, including those no panel shows (the shading, feather, codec, frame range), so saving
//! it again writes them back unchanged; the Fit and Texture panels hold the fit settings and the
//! placement being edited, which MainWindow::currentProject puts over it.
class ProjectDocument : public QObject {
  Q_OBJECT
 public:
  explicit ProjectDocument(QObject* parent = nullptr) : QObject(parent) {}

  const Clip* clip() const { return clip_ ? &*clip_ : nullptr; }
  //! A clip opened on its own: a new project around it (its fit in CLIP/results/fit).
  void openClip(Clip clip);
  //! A project read from `file` and its clip.
  void openProject(Project project, Clip clip, const QString& file);
  //! Reads the clip's folders again (a job or an edit changed its files).
  void reopenClip();
  //! After a save: the file, and the project as saved. Returns true when the clip's layers moved
  //! into a new asset folder (the window then works on those).
  bool saved(const Project& project, const QString& file);

  //! Where the project's render was last exported to (the Export dialog's default next time).
  void setRenderOutput(const std::string& output) { project_.render.output = output; }
  //! The project with the clip's folders as they are now.
  Project project() const;
  QString file() const { return file_; }
  //! Where the fit result goes: the project's result folder, else ASSETS/fit or CLIP/results/fit.
  QString resultFolder() const;
  //! Where the proxy's UV maps go, beside the fit result (RESULT/../proxy).
  QString proxyFolder() const;

  //! The project as the window showed it just after it was opened or saved: unsaved changes are
  //! what the window shows now beyond it.
  void markClean(const Project& shown);
  //! Opened from an autosave: unsaved until it is saved, whatever the window shows.
  void markRecovered() { recovered_ = true; }
  //! Whether `shown` (the window's project now) holds changes no project file has.
  bool modified(const Project& shown) const;

 private:
  std::optional<Clip> clip_;
  Project project_;
  QString file_;
  Project clean_;
  bool recovered_ = false;
};

}  // namespace weft::ui
