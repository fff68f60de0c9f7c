#pragma once

#include <filesystem>
#include <functional>
#include <string>

namespace weft {

//! Writes `target` without ever leaving a half-written file behind: `write` fills a temporary file
//! in the same folder (its name keeps the extension, so format-by-extension writers work), which is
//! flushed to disk and renamed over the target only when `write` returned normally. A weft::Error
//! from `write` comes back with the disk's problem (diskProblem) added where there is one.
void writeAtomically(const std::filesystem::path& target,
                     const std::function<void(const std::filesystem::path& temporary)>& write);

//! A new version of the folder `target`, written into a staging folder beside it
//! (".NAME.tmpPID-N") that takes the target's place in one atomic exchange on commit(): a kill at
//! any moment leaves the old folder or the new one under the name (and perhaps the staging
//! folder, which removeStaleTemporaries removes). Without a commit (an error, a cancel) the
//! staging folder goes with this object and the target stays as it was.
class StagedFolder {
 public:
  explicit StagedFolder(const std::filesystem::path& target);
  ~StagedFolder();
  StagedFolder(const StagedFolder&) = delete;
  StagedFolder& operator=(const StagedFolder&) = delete;

  //! The staging folder, to write the new version into.
  const std::filesystem::path& path() const { return staging_; }
  //! The new version in the target's place; the old one is removed.
  void commit();

 private:
  std::filesystem::path target_, staging_;
};

//! Why the disk that holds `path` (a file to write, or a folder; the nearest existing folder above
//! it is asked) may be refusing writes: "no space left on device" when its file system has less
//! than 1 MiB free, "read-only file system" when it is mounted read-only, else empty. Libraries
//! that fail a write seldom say which (OpenEXR: "File output failed", ffmpeg: nothing at all).
std::string diskProblem(const std::filesystem::path& path);

//! `message`, with "; " and diskProblem(path) after it when there is one.
std::string withDiskProblem(const std::string& message, const std::filesystem::path& path);

//! Copies the folder `from` to `to` (which must not exist) sharing its files: each is a hard link
//! to the original where the file system allows (the same disk), a copy where it does not. The
//! two stay apart because Weft never writes into a file of its folders but replaces it
//! (writeAtomically, StagedFolder): they share a file until one of them gets a new version.
//! Lock files (FolderLock's, written in place) and hidden temporaries are left out.
void copySharingFiles(const std::filesystem::path& from, const std::filesystem::path& to);

//! Removes the temporaries that writeAtomically, StagedFolder and the video writer leave
//! in `folder` when their process is killed (".NAME.tmpPID-N.EXT", ".NAME.tmpPID.EXT", staging
//! folders ".NAME.tmpPID-N"), those of processes that are gone
//! only; a folder that does not exist is left alone. Jobs call it on their output folders before
//! they write, so that a killed run's leftovers go with the next run of the same output.
void removeStaleTemporaries(const std::filesystem::path& folder);

//! An exclusive lock on a folder for as long as it lives, so that two jobs never write one result
//! at once: flock on FOLDER/.weft-lock, which the system lets go when the process ends, however
//! it ends (no stale lock after a kill -9). A second lock on the folder, from any process, is
//! refused with a weft::Error naming the folder and what holds it (`job`, its process).
class FolderLock {
 public:
  FolderLock(const std::filesystem::path& folder, const std::string& job);
  ~FolderLock();
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

 private:
  int fd_ = -1;
};

//! Writes a text file atomically.
void writeTextAtomically(const std::filesystem::path& target, const std::string& text);

//! Reads a whole text file; throws weft::Error naming the file when it cannot.
std::string readTextFile(const std::filesystem::path& path);

}  // namespace weft
