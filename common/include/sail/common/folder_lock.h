#pragma once
/// \file folder_lock.h
/// An exclusive lock on a folder, held for the life of the object: flock(2) on a lock file in
/// the folder, which holds the owner's pid. Used by sail_run for its output folder
/// (".sail_run.lock", sail/scenarios/run_folder.h) and by sail_sweep for its study folder
/// (".sail_sweep.lock"). The kernel drops the lock when the process dies, so a killed process
/// never leaves a stale lock; the descriptor is close-on-exec, so child processes do not
/// inherit it.

#include <string>

namespace sail {

class FolderLock {
 public:
  /// Creates \p dir (and its parents) and locks "<dir>/<lockFile>". If another process holds it,
  /// throws IoError "<what> <dir> in use by pid N (<hint>)", N read from the lock file ("?" if
  /// it holds none). Other failures (the folder cannot be made, the file cannot be opened)
  /// throw IoError naming the path and the system's reason.
  /// With \p removeWhenReleased the lock file is removed (while still locked) when the object
  /// goes, so that a finished process leaves nothing behind; a process that then waited on the
  /// removed file sees that it is gone and locks the new one (only a killed process leaves
  /// the file, which the next one reuses).
  FolderLock(const std::string& dir, const std::string& lockFile, const std::string& what,
             const std::string& hint, bool removeWhenReleased = false);
  ~FolderLock();
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;
  const std::string& path() const { return path_; }  ///< the lock file

 private:
  std::string path_;
  int fd_ = -1;
  bool remove_ = false;
};

}  // namespace sail
