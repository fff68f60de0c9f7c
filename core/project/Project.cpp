#include "project/Project.h"

#include <unistd.h>

#include <functional>
#include <nlohmann/json.hpp>

#include "common/AtomicFile.h"
#include "common/Error.h"
#include "common/JsonFields.h"
#include "io/ImageIO.h"

namespace fs = std::filesystem;

namespace weft {

bool Project::operator==(const Project& o) const {
  return nlohmann::json(*this) == nlohmann::json(o);
}

namespace {
struct Fields {
  template <typename S, typename F>
  void operator()(S& s, F&& f) const {
    f("clip", s.clip);
    f("assets", s.assets);
    f("result", s.result);
    f("fit", s.fit);
    f("render", s.render);
  }
};
}  // namespace

void to_json(nlohmann::json& j, const Project& p) {
  fieldsToJson(j, p, Fields{});
  j["weft_project"] = Project::kVersion;
}

void from_json(const nlohmann::json& j, Project& p) {
  if (!j.contains("clip")) throw Error("no \"clip\" folder");
  nlohmann::json fields = j;
  fields.erase("weft_project");
  p = Project{};
  fieldsFromJson(fields, p, Fields{});
}

namespace {
// Version 0 (before render settings were grouped) kept the texture placement at the top level.
// Version 1 wrote every fit's tmp_robust_px (2 unless changed), which only the local/global
// solver read; since version 2 the field solver reads it too, with its own default
// (FitSettings), so a field fit's 2 from then becomes that default: the threshold the field was
// measured at, not the local/global solver's.
void migrate(nlohmann::json& j, int version) {
  if (version == 0) {
    if (j.contains("texture")) {
      if (j.contains("render") && !j.at("render").is_object())
        throw Error("\"render\" must be an object of render settings, not " +
                    std::string(j.at("render").type_name()));
      j["render"]["texture"] = j.at("texture");
      j.erase("texture");
    }
  }
  if (version <= 1 && j.contains("fit") && j.at("fit").is_object()) {
    nlohmann::json& fit = j["fit"];
    const bool field = !fit.contains("solver") || fit.at("solver") == "field";
    if (field && fit.contains("tmp_robust_px") && fit.at("tmp_robust_px") == 2.0)
      fit["tmp_robust_px"] = FitSettings{}.tmpRobustPx;
  }
}
}  // namespace

namespace {
// The project's paths with `change` applied (to or from the project file's folder).
Project withPaths(Project p, const std::function<std::string(const std::string&)>& change) {
  p.clip = change(p.clip);
  p.assets = change(p.assets);
  p.result = change(p.result);
  p.render.texture.file = change(p.render.texture.file);
  return p;
}
}  // namespace

Project readProject(const fs::path& file, std::vector<std::string>* warnings) {
  const std::string text = readTextFile(file);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {  // a syntax error, or a number past double's range
    throw Error(file.string() + ": not a readable Weft project (" +
                (text.empty() ? std::string("the file is empty") : e.what()) +
                "); nothing was changed");
  }
  if (!j.is_object() || !j.contains("weft_project") || !j.at("weft_project").is_number_integer())
    throw Error(file.string() + ": not a Weft project (no \"weft_project\" version)");
  int version = 0;
  try {
    version = numberAs<int>(j.at("weft_project"));
  } catch (const Error& e) {
    throw Error(file.string() + ": \"weft_project\" (the version) " + e.what());
  }
  if (version > Project::kVersion)
    throw Error(file.string() + ": made by a newer Weft (project version " +
                std::to_string(version) + "; this one reads up to " +
                std::to_string(Project::kVersion) + ")");
  Project p;
  try {
    migrate(j, version);
    p = j.get<Project>();
  } catch (const Error& e) {
    throw Error(file.string() + ": " + e.what() + "; nothing was changed");
  } catch (const nlohmann::json::exception& e) {
    throw Error(file.string() + ": " + jsonMessage(e) + "; nothing was changed");
  }
  const fs::path folder = fs::absolute(file).parent_path();
  p = withPaths(p, [&](const std::string& path) {
    return path.empty() || fs::path(path).is_absolute()
               ? path
               : (folder / path).lexically_normal().string();
  });
  if (!fs::is_directory(p.clip))
    throw Error(file.string() + ": its clip folder " + p.clip + " is missing");
  std::error_code ec;
  if (!p.assets.empty() && fs::exists(p.assets, ec) && !fs::is_directory(p.assets))
    throw Error(file.string() + ": its \"assets\" (" + p.assets + ") is a file, not a folder");
  // Jobs write into the result folder (the fit, the texture cache): a project file may only point
  // them into its own folders, never through a link or up and out of them.
  if (!p.result.empty()) {
    auto inside = [&](const std::string& root) {
      if (root.empty()) return false;
      const fs::path base = fs::weakly_canonical(root, ec),
                     target = fs::weakly_canonical(p.result, ec);
      const fs::path relative = target.lexically_relative(base);
      return !relative.empty() && *relative.begin() != "..";
    };
    if (fs::is_symlink(p.result, ec) ||
        !(inside(folder.string()) || inside(p.assets) || inside(p.clip)))
      throw Error(file.string() + ": its \"result\" (" + p.result +
                  ") must be a folder inside the project's own folder, its assets or its clip "
                  "folder, not a link; nothing was changed");
  }
  if (!p.assets.empty() && !fs::is_directory(p.assets)) {
    if (warnings)
      warnings->push_back(
          file.string() + ": its asset folder " + p.assets +
          " is missing; opened with the clip's own masks and normals, and without its fit result");
    p.assets.clear();
  }
  if (!p.render.texture.file.empty() && !fs::exists(p.render.texture.file)) {
    if (warnings)
      warnings->push_back(file.string() + ": its texture " + p.render.texture.file +
                          " is missing; opened without it");
    p.render.texture.file.clear();
  }
  return p;
}

void writeProject(const fs::path& file, const Project& project) {
  const fs::path folder = fs::absolute(file).parent_path();
  removeStaleTemporaries(folder);
  const Project relative = withPaths(project, [&](const std::string& path) {
    if (path.empty()) return path;
    const fs::path r = fs::absolute(path).lexically_normal().lexically_relative(folder);
    return r.empty() ? path : r.string();
  });
  writeTextAtomically(file, nlohmann::json(relative).dump(2) + "\n");
}

fs::path resultFolder(const Project& project) {
  if (!project.result.empty()) return project.result;
  return project.assets.empty() ? fs::path(project.clip) / "results/fit"
                                : fs::path(project.assets) / "fit";
}

Clip openProjectClip(const Project& project) {
  return Clip::open(project.clip, project.assets);
}

namespace {
// True when `assets` is FILE's own asset folder: NAME.assets or NAME.assets-N beside it.
bool isOwnAssetFolder(const fs::path& file, const std::string& assets) {
  if (assets.empty()) return false;
  const fs::path a = fs::absolute(assets).lexically_normal();
  const std::string prefix = file.stem().string() + ".assets", leaf = a.filename().string();
  const bool named = leaf == prefix ||
                     (leaf.size() > prefix.size() + 1 && leaf.rfind(prefix + "-", 0) == 0 &&
                      leaf.find_first_not_of("0123456789", prefix.size() + 1) == std::string::npos);
  return named && a.parent_path() == fs::absolute(file).lexically_normal().parent_path();
}

// Copies the clip's own asset layers into `to`; normals go into Weft's convention, which an asset
// folder's normals are always in.
void copyClipLayers(const Clip& clip, const fs::path& to) {
  for (ClipLayer layer : allClipLayers()) {
    if (!isAssetLayer(layer)) continue;
    for (int i = 0; i < clip.frameCount(); ++i) {
      const fs::path from = clip.layerPath(layer, i);
      if (from.empty()) continue;
      const fs::path folder = to / layerFolder(layer);
      fs::create_directories(folder);
      if (layer != ClipLayer::Normals) {
        fs::copy_file(from, folder / from.filename());
        continue;
      }
      Image n = clip.normals(i);
      const auto toImage = clip.settings().normals.toImageFrame(),
                 fromImage = NormalConvention{}.toImageFrame();
      for (size_t p = 0; p < n.pixels.size(); ++p) n.pixels[p] *= toImage[p % 3] * fromImage[p % 3];
      writeImage(folder / frameFileName(clip.frameNumber(i), ".exr"), n, PixelType::Float,
                 ColorLabel::data());
    }
  }
}
}  // namespace

Project saveProjectAs(const fs::path& file, const Project& project) {
  Project saved = project;
  if (isOwnAssetFolder(file, project.assets)) {
    writeProject(file, saved);
    return saved;
  }
  const fs::path folder = fs::absolute(file).lexically_normal().parent_path();
  const std::string name = file.stem().string() + ".assets";
  fs::path target = folder / name;
  for (int n = 2; fs::exists(target); ++n) target = folder / (name + "-" + std::to_string(n));
  const fs::path partial = folder / ("." + target.filename().string() + ".partial");
  try {
    fs::remove_all(partial);
    if (!project.assets.empty()) {
      copySharingFiles(project.assets, partial);
    } else {
      fs::create_directories(partial);
      copyClipLayers(Clip::open(project.clip), partial);
      const fs::path fit = resultFolder(project);
      // The fit result is big (its flow cache and checkpoint): its files are shared, not copied.
      if (project.result.empty() && fs::is_directory(fit)) copySharingFiles(fit, partial / "fit");
    }
    ::sync();  // the copies on disk before the folder and then the JSON name them
    fs::rename(partial, target);
  } catch (const fs::filesystem_error& e) {
    std::error_code ignored;
    fs::remove_all(partial, ignored);
    throw Error(file.string() + ": could not write its asset folder " + target.string() + " (" +
                e.what() + ")");
  }
  saved.assets = target.string();
  writeProject(file, saved);
  // Once the new JSON is in place, the file's other asset folders (the one it named before, and
  // any a crash left behind) are no one's.
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(folder, ec)) {
    const std::string leaf = entry.path().filename().string();
    const bool leftover = leaf.rfind("." + name, 0) == 0 && leaf.size() > 8 &&
                          leaf.substr(leaf.size() - 8) == ".partial";
    if (entry.path() != target && entry.is_directory() &&
        (isOwnAssetFolder(file, entry.path().string()) || leftover))
      fs::remove_all(entry.path(), ec);
  }
  return saved;
}

}  // namespace weft
