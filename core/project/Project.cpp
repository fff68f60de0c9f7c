#include "project/Project.h"

#include <nlohmann/json.hpp>

#include <functional>

#include "common/AtomicFile.h"
#include "common/Error.h"

namespace fs = std::filesystem;

namespace weft {

bool Project::operator==(const Project& o) const { return nlohmann::json(*this) == nlohmann::json(o); }

void to_json(nlohmann::json& j, const Project& p) {
  j = nlohmann::json{{"weft_project", Project::kVersion}, {"clip", p.clip}, {"result", p.result}, {"fit", p.fit},
                     {"render", p.render}};
}

void from_json(const nlohmann::json& j, Project& p) {
  p = Project{};
  p.clip = j.at("clip").get<std::string>();
  if (j.contains("result")) p.result = j.at("result").get<std::string>();
  if (j.contains("fit")) p.fit = j.at("fit").get<FitSettings>();
  if (j.contains("render")) p.render = j.at("render").get<RenderSettings>();
}

namespace {
// Version 0 (before render settings were grouped) kept the texture placement at the top level.
void migrate(nlohmann::json& j, int version) {
  if (version == 0) {
    if (j.contains("texture")) {
      j["render"]["texture"] = j.at("texture");
      j.erase("texture");
    }
  }
}
}  // namespace

namespace {
// The project's paths with `change` applied (to or from the project file's folder).
Project withPaths(Project p, const std::function<std::string(const std::string&)>& change) {
  p.clip = change(p.clip);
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
  } catch (const nlohmann::json::parse_error& e) {
    throw Error(file.string() + ": not a readable Weft project (" + (text.empty() ? std::string("the file is empty") : e.what()) +
                "); nothing was changed");
  }
  if (!j.is_object() || !j.contains("weft_project") || !j.at("weft_project").is_number_integer())
    throw Error(file.string() + ": not a Weft project (no \"weft_project\" version)");
  const int version = j.at("weft_project").get<int>();
  if (version > Project::kVersion)
    throw Error(file.string() + ": made by a newer Weft (project version " + std::to_string(version) + "; this one reads up to " +
                std::to_string(Project::kVersion) + ")");
  migrate(j, version);
  Project p;
  try {
    p = j.get<Project>();
  } catch (const std::exception& e) {
    throw Error(file.string() + ": a setting is malformed (" + e.what() + ")");
  }
  const fs::path folder = fs::absolute(file).parent_path();
  p = withPaths(p, [&](const std::string& path) {
    return path.empty() || fs::path(path).is_absolute() ? path : (folder / path).lexically_normal().string();
  });
  if (!fs::is_directory(p.clip)) throw Error(file.string() + ": its clip folder " + p.clip + " is missing");
  if (!p.render.texture.file.empty() && !fs::exists(p.render.texture.file)) {
    if (warnings) warnings->push_back(file.string() + ": its texture " + p.render.texture.file + " is missing; opened without it");
    p.render.texture.file.clear();
  }
  return p;
}

void writeProject(const fs::path& file, const Project& project) {
  const fs::path folder = fs::absolute(file).parent_path();
  const Project relative = withPaths(project, [&](const std::string& path) {
    if (path.empty()) return path;
    const fs::path r = fs::absolute(path).lexically_normal().lexically_relative(folder);
    return r.empty() ? path : r.string();
  });
  writeTextAtomically(file, nlohmann::json(relative).dump(2) + "\n");
}

fs::path resultFolder(const Project& project) {
  return project.result.empty() ? fs::path(project.clip) / "results/fit" : fs::path(project.result);
}

}  // namespace weft
