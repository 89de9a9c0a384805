#include "sail/common/folder_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "sail/common/errors.h"

namespace sail {
namespace {

std::string readPid(int fd) {
  char buf[32] = {};
  const ssize_t n = ::pread(fd, buf, sizeof buf - 1, 0);
  std::string s = n > 0 ? std::string(buf, static_cast<size_t>(n)) : "";
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s.empty() ? "?" : s;
}

}  // namespace

FolderLock::FolderLock(const std::string& dir, const std::string& lockFile, const std::string& what,
                       const std::string& hint, bool removeWhenReleased)
    : path_(dir + "/" + lockFile), remove_(removeWhenReleased) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw IoError("cannot create " + what + " " + dir + ": " + ec.message());
  for (;;) {
    fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw IoError("cannot open lock file " + path_ + ": " + std::strerror(errno));
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      const int err = errno;
      const std::string pid = readPid(fd_);
      ::close(fd_);
      fd_ = -1;
      if (err == EWOULDBLOCK)
        throw FolderInUseError(what + " " + dir + " in use by pid " + pid + " (" + hint + ")");
      throw IoError("cannot lock " + path_ + ": " + std::strerror(err));
    }
    // Locked; but the holder before us may have removed the file between our open and our
    // flock: then this lock is on a file nobody else sees; take the one at the path.
    struct stat mine {
    }, there{};
    if (::fstat(fd_, &mine) == 0 && ::stat(path_.c_str(), &there) == 0 &&
        mine.st_ino == there.st_ino && mine.st_dev == there.st_dev)
      break;
    ::close(fd_);
    fd_ = -1;
  }
  const std::string me = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd_, 0) != 0 ||
      ::pwrite(fd_, me.data(), me.size(), 0) != static_cast<ssize_t>(me.size())) {
    // The lock holds without the pid; a second process then reports pid "?".
  }
}

FolderLock::~FolderLock() {
  if (fd_ < 0) return;
  if (remove_) ::unlink(path_.c_str());  // still locked: nobody can hold the removed file
  ::close(fd_);                          // releases the flock
}

}  // namespace sail
