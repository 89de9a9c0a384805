#pragma once
/// \file tmpfs_mount.h
/// A small tmpfs mounted on a folder for the life of the object, to test writers on a full
/// disk. Needs root (CI and the development machine run as root); when mounting is not
/// possible, ok() is false and why() says why, so the test can GTEST_SKIP with that reason.
#include <sys/mount.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <string>

namespace sail::test {

class TmpfsMount {
 public:
  TmpfsMount(const std::filesystem::path& dir, long bytes) : dir_(dir) {
    std::filesystem::create_directories(dir_);
    const std::string opts = "size=" + std::to_string(bytes);
    if (::geteuid() != 0) {
      why_ = "mounting a tmpfs needs root (euid " + std::to_string(::geteuid()) + ")";
    } else if (::mount("tmpfs", dir_.c_str(), "tmpfs", 0, opts.c_str()) != 0) {
      why_ = "mount -t tmpfs -o " + opts + " " + dir_.string() + " failed: " + std::strerror(errno);
    } else {
      mounted_ = true;
    }
  }
  ~TmpfsMount() {
    if (mounted_) ::umount2(dir_.c_str(), MNT_DETACH);
  }
  TmpfsMount(const TmpfsMount&) = delete;
  TmpfsMount& operator=(const TmpfsMount&) = delete;

  bool ok() const { return mounted_; }
  const std::string& why() const { return why_; }
  const std::filesystem::path& dir() const { return dir_; }

 private:
  std::filesystem::path dir_;
  bool mounted_ = false;
  std::string why_;
};

}  // namespace sail::test
