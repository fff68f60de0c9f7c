#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace weft::test {

//! A fresh folder under the system temp dir, removed with everything in it when destroyed.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

//! What killed or failed jobs left under `folder`: hidden files and folders (their temporaries),
//! the result lock apart (the system lets go of it with the process).
std::vector<std::string> leftovers(const std::filesystem::path& folder);

}  // namespace weft::test
