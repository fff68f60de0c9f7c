#include "common/AtomicFile.h"

#include <fcntl.h>
#include <signal.h>
#include <stdio.h>  // renameat2
#include <sys/file.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <regex>
#include <sstream>

#include "common/Error.h"

namespace fs = std::filesystem;

namespace weft {

namespace {
void syncFile(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

fs::path temporaryName(const fs::path& target) {
  static std::atomic<unsigned> counter{0};
  const std::string stem = target.stem().string();
  return target.parent_path() / ("." + stem + ".tmp" + std::to_string(::getpid()) + "-" +
                                 std::to_string(counter++) + target.extension().string());
}
}  // namespace

StagedFolder::StagedFolder(const fs::path& target)
    : target_(target), staging_(temporaryName(target)) {
  fs::create_directories(staging_);
}

StagedFolder::~StagedFolder() {
  std::error_code ec;
  fs::remove_all(staging_, ec);  // the old version after a commit, else the unfinished new one
}

void StagedFolder::commit() {
  // Each file in it was synced as it was written (writeAtomically); the folder's entries now.
  syncFile(staging_);
  std::error_code ec;
  const bool replacing = fs::exists(target_, ec);
  const int done = replacing ? ::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, target_.c_str(),
                                           RENAME_EXCHANGE)
                             : ::rename(staging_.c_str(), target_.c_str());
  if (done != 0) {
    const int error = errno;
    throw Error(withDiskProblem(
        target_.string() + ": cannot put the new version in place (" + std::strerror(error) + ")",
        target_));
  }
  syncFile(target_.parent_path());
}

std::string diskProblem(const fs::path& path) {
  fs::path folder = path.empty() ? fs::path(".") : path;
  std::error_code ec;
  while (!fs::is_directory(folder, ec) && folder.has_parent_path() &&
         folder != folder.parent_path())
    folder = folder.parent_path();
  struct statvfs disk;
  if (::statvfs(folder.c_str(), &disk) != 0) return "";
  if (disk.f_flag & ST_RDONLY) return "read-only file system";
  // Pseudo file systems (/proc) have no blocks at all: they are not full.
  if (disk.f_blocks > 0 && double(disk.f_bavail) * double(disk.f_frsize) < 1024.0 * 1024.0)
    return "no space left on device";
  return "";
}

void removeStaleTemporaries(const fs::path& folder) {
  static const std::regex temporary(R"(\..+\.tmp([0-9]+)(-[0-9]+)?(\.[A-Za-z0-9]+)?)");
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(folder, ec)) {
    std::smatch match;
    const std::string name = entry.path().filename().string();
    if (!(entry.is_regular_file(ec) || entry.is_directory(ec)) ||
        !std::regex_match(name, match, temporary))
      continue;
    if (match[1].length() > 9) continue;  // no such process number
    const long pid = std::stol(match[1].str());
    // ESRCH: no such process. A process of another user (EPERM) is alive.
    if (pid > 0 && pid != ::getpid() && ::kill(pid_t(pid), 0) != 0 && errno == ESRCH)
      fs::remove_all(entry.path(), ec);
  }
}

void copySharingFiles(const fs::path& from, const fs::path& to) {
  fs::create_directory(to);
  for (const auto& entry : fs::directory_iterator(from)) {
    const fs::path target = to / entry.path().filename();
    // A lock or a temporary belongs to the job that made it, not to a copy.
    if (entry.path().filename().string().rfind('.', 0) == 0) continue;
    if (entry.is_symlink()) {
      fs::copy(entry.path(), target, fs::copy_options::recursive);  // what it points at
    } else if (entry.is_directory()) {
      copySharingFiles(entry.path(), target);
    } else if (entry.is_regular_file()) {
      std::error_code ec;
      fs::create_hard_link(entry.path(), target, ec);
      if (ec) fs::copy_file(entry.path(), target);  // another disk, or links refused
    }
  }
}

FolderLock::FolderLock(const fs::path& folder, const std::string& job) {
  fs::create_directories(folder);
  const fs::path file = folder / ".weft-lock";
  fd_ = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0)
    throw Error(withDiskProblem(
        folder.string() + ": cannot lock the folder (" + std::strerror(errno) + ")", folder));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    char holder[256] = {0};
    const ssize_t n = ::pread(fd_, holder, sizeof holder - 1, 0);
    ::close(fd_);
    fd_ = -1;
    throw Error(folder.string() + ": another job is writing it (" +
                (n > 0 ? std::string(holder, size_t(n)) : std::string("unknown")) +
                "); wait for it to finish or choose another folder");
  }
  const std::string who = job + ", process " + std::to_string(::getpid());
  if (::ftruncate(fd_, 0) == 0 && ::pwrite(fd_, who.data(), who.size(), 0) < 0) {
    // Only the message of a second job would lack it.
  }
}

FolderLock::~FolderLock() {
  if (fd_ >= 0) ::close(fd_);  // closing lets go of the flock
}

std::string withDiskProblem(const std::string& message, const fs::path& path) {
  const std::string problem = diskProblem(path);
  return problem.empty() ? message : message + "; " + problem;
}

void writeAtomically(const fs::path& target, const std::function<void(const fs::path&)>& write) {
  std::error_code ec;
  if (!target.parent_path().empty()) fs::create_directories(target.parent_path(), ec);
  const fs::path temporary = temporaryName(target);
  try {
    write(temporary);
  } catch (const Error& e) {
    // Asked before the partial file goes, which would free the space it filled.
    const std::string message = withDiskProblem(e.what(), target);
    fs::remove(temporary, ec);
    throw Error(message);
  } catch (...) {
    fs::remove(temporary, ec);
    throw;
  }
  syncFile(temporary);
  fs::rename(temporary, target, ec);
  if (ec) {
    fs::remove(temporary, ec);
    throw Error(target.string() + ": cannot write the file (" + ec.message() + ")");
  }
  syncFile(target.parent_path().empty() ? fs::path(".") : target.parent_path());
}

void writeTextAtomically(const fs::path& target, const std::string& text) {
  writeAtomically(target, [&](const fs::path& temporary) {
    std::ofstream out(temporary, std::ios::binary);
    out << text;
    out.close();
    if (!out) throw Error(target.string() + ": cannot write the file");
  });
}

std::string readTextFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path.string() + ": cannot open the file");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace weft
