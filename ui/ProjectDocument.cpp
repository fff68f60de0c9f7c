#include "ProjectDocument.h"

namespace weft::ui {

void ProjectDocument::openClip(Clip clip) {
  clip_ = std::move(clip);
  project_ = Project{};
  file_.clear();
}

void ProjectDocument::openProject(Project project, Clip clip, const QString& file) {
  clip_ = std::move(clip);
  project_ = std::move(project);
  file_ = file;
}

void ProjectDocument::reopenClip() {
  if (!clip_) return;
  clip_ = Clip::open(clip_->folder(), clip_->assetFolder());
}

bool ProjectDocument::saved(const Project& project, const QString& file) {
  file_ = file;
  project_ = project;
  if (!clip_ || project.assets == clip_->assetFolder().string()) return false;
  clip_ = Clip::open(project.clip, project.assets);
  return true;
}

Project ProjectDocument::project() const {
  Project p = project_;
  if (!clip_) return p;
  p.clip = std::filesystem::absolute(clip_->folder()).lexically_normal().string();
  p.assets = clip_->assetFolder().string();
  return p;
}

QString ProjectDocument::resultFolder() const {
  if (!clip_) return {};
  return QString::fromStdString(weft::resultFolder(project()).string());
}

void ProjectDocument::markClean(const Project& shown) {
  clean_ = shown;
  recovered_ = false;
}

bool ProjectDocument::modified(const Project& shown) const {
  return clip_ && (recovered_ || !(shown == clean_));
}

QString ProjectDocument::proxyFolder() const {
  return QString::fromStdString(
      (std::filesystem::path(resultFolder().toStdString()).parent_path() / "proxy").string());
}

}  // namespace weft::ui
