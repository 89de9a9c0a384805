#pragma once
/// \file run_folder.h
/// Output folders that a reader can trust: an exclusive lock per output folder, and run
/// folders written under a temporary name and published as a whole (docs/reliability.md,
/// "Runs and outputs").

#include <string>

#include "sail/common/folder_lock.h"

namespace sail {

/// Exclusive lock on an output folder: flock(2) on "<dir>/.sail_run.lock", which holds the
/// owner's pid. Creates \p dir. A second process gets sail::IoError
/// "output folder <dir> in use by pid N". The kernel drops the lock when the process dies, so a
/// killed run never leaves a stale lock. (The locking itself is sail::FolderLock, common/.)
/// Environment variable by which a parallel parent (runControllersInParallel), which holds
/// the lock of its output folder, tells its child runs not to take it again: its value is the
/// absolute, normalised output folder.
inline constexpr const char* kInheritedLockVariable = "SAIL_OUTPUT_LOCK_HELD";

/// True if the lock of \p dir is held by this process (an OutputFolderLock alive: a job that
/// holds it for its whole length, runs and videos) or by its parent (kInheritedLockVariable).
bool outputLockInherited(const std::string& dir);

class OutputFolderLock {
 public:
  explicit OutputFolderLock(const std::string& dir);
  ~OutputFolderLock();
  OutputFolderLock(const OutputFolderLock&) = delete;
  OutputFolderLock& operator=(const OutputFolderLock&) = delete;
  const std::string& path() const { return lock_.path(); }

 private:
  FolderLock lock_;
  std::string folder_;  // absolute, normalised (the locks this process holds)
};

/// A folder written at "<parent>/.<name>.tmp-<pid>" and published as "<parent>/<name>" in one
/// step (renameat2 RENAME_EXCHANGE with the old folder, then the old one is removed; a plain
/// rename when there is no old folder). Until publish(), an existing "<parent>/<name>" is
/// untouched, so a killed or failed run never mixes its files with an older result. The
/// caller must hold the parent's OutputFolderLock: the constructor removes leftovers of killed
/// runs ("<parent>/.<name>.tmp-*", ".<name>.old-*").
class StagedFolder {
 public:
  explicit StagedFolder(const std::string& finalDir);
  ~StagedFolder();  ///< discards the temporary folder unless published
  StagedFolder(const StagedFolder&) = delete;
  StagedFolder& operator=(const StagedFolder&) = delete;

  const std::string& path() const { return tmp_; }         ///< where to write
  const std::string& finalPath() const { return final_; }  ///< where it is published
  /// Publishes the folder; throws sail::IoError (naming the paths and the system's
  /// reason) if that fails, leaving the old folder in place.
  void publish();
  /// Removes the temporary folder (idempotent; never throws).
  void discard() noexcept;
  bool published() const { return published_; }

 private:
  std::string final_, tmp_;
  bool published_ = false;
};

/// "<what> <path>: <strerror(err)>", e.g. "cannot write /x/y: No space left on device".
std::string describeSystemError(const std::string& what, const std::string& path, int err);

}  // namespace sail
