#include "sail/scenarios/run_folder.h"

#include <fcntl.h>
#include <stdio.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <set>
#include <stdexcept>
#include <string>

#include "sail/common/errors.h"
#include "sail/common/files.h"

namespace fs = std::filesystem;

namespace sail {

std::string describeSystemError(const std::string& what, const std::string& path, int err) {
  return what + " " + path + ": " + std::strerror(err);
}

namespace {

void removeLeftovers(const fs::path& parent, const std::string& name) {
  std::error_code ec;
  if (!fs::is_directory(parent, ec)) return;
  const std::string tmp = "." + name + ".tmp-", old = "." + name + ".old-";
  for (const auto& e : fs::directory_iterator(parent, ec)) {
    const std::string n = e.path().filename().string();
    if (n.rfind(tmp, 0) == 0 || n.rfind(old, 0) == 0) fs::remove_all(e.path(), ec);
  }
}

}  // namespace

namespace {

std::string normalFolder(const std::string& dir) {
  std::string s = fs::absolute(dir).lexically_normal().string();
  while (s.size() > 1 && s.back() == '/') s.pop_back();
  return s;
}

// The output folders this process holds the lock of (an OutputFolderLock alive).
std::multiset<std::string>& heldHere() {
  static std::multiset<std::string> held;
  return held;
}

}  // namespace

bool outputLockInherited(const std::string& dir) {
  const std::string me = normalFolder(dir);
  if (heldHere().count(me)) return true;
  const char* held = std::getenv(kInheritedLockVariable);
  if (!held || !*held) return false;
  return me == normalFolder(held);
}

OutputFolderLock::OutputFolderLock(const std::string& dir)
    : lock_(dir, ".sail_run.lock", "output folder",
            "another sail_run writes there; wait for it or choose another --out",
            /*removeWhenReleased=*/true),
      folder_(normalFolder(dir)) {
  heldHere().insert(folder_);
}

OutputFolderLock::~OutputFolderLock() {
  const auto it = heldHere().find(folder_);
  if (it != heldHere().end()) heldHere().erase(it);
}

StagedFolder::StagedFolder(const std::string& finalDir) : final_(finalDir) {
  const fs::path f(finalDir);
  const fs::path parent = f.has_parent_path() ? f.parent_path() : fs::path(".");
  const std::string name = f.filename().string();
  removeLeftovers(parent, name);
  tmp_ = (parent / ("." + name + ".tmp-" + std::to_string(::getpid()))).string();
  std::error_code ec;
  fs::remove_all(tmp_, ec);
  fs::create_directories(tmp_, ec);
  if (ec) throw sail::IoError("cannot create run folder " + tmp_ + ": " + ec.message());
}

StagedFolder::~StagedFolder() {
  if (!published_) discard();
}

void StagedFolder::publish() {
  if (published_) return;
  // Exchanged with an older folder in one step where the file system can (sail::publishFile).
  publishFile(tmp_, final_, "run folder");
  published_ = true;
}

void StagedFolder::discard() noexcept {
  std::error_code ec;
  if (!published_ && !tmp_.empty()) fs::remove_all(tmp_, ec);
}

}  // namespace sail
