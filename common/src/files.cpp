#include "sail/common/files.h"

#include <fcntl.h>
#include <stdio.h>  // renameat2, RENAME_EXCHANGE
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "sail/common/errors.h"

namespace fs = std::filesystem;

namespace sail {
namespace {

[[noreturn]] void fail(const std::string& path, const std::string& what, const std::string& stage,
                       int err) {
  throw IoError(path + ": cannot write" + (what.empty() ? "" : " " + what) + ": " + stage + ": " +
                std::strerror(err));
}

// fsync of an open descriptor of \p path (file or folder); the error number, 0 on success.
int syncPath(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return errno;
  const int err = ::fsync(fd) == 0 ? 0 : errno;
  ::close(fd);
  // A folder on a file system that cannot sync folders (EINVAL) is not a failed write.
  return err == EINVAL ? 0 : err;
}

std::string folderOf(const std::string& path) {
  const fs::path parent = fs::path(path).parent_path();
  return parent.empty() ? "." : parent.string();
}

void publish(const std::string& tmp, const std::string& path, const std::string& what,
             bool syncTmp);

void writeBytes(const std::string& path, const char* data, size_t size, const std::string& what) {
  const std::string tmp = temporaryPathFor(path);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) {
    const int err = errno;
    fail(path, what, "creating the temporary file " + tmp, err);
  }
  size_t done = 0;
  while (done < size) {
    const ssize_t n = ::write(fd, data + done, size - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int err = n < 0 ? errno : ENOSPC;
      ::close(fd);
      ::unlink(tmp.c_str());
      fail(path, what,
           "writing the temporary file " + tmp + " (" + std::to_string(done) + " of " +
               std::to_string(size) + " bytes written)",
           err);
    }
    done += static_cast<size_t>(n);
  }
  const int syncErr = ::fsync(fd) == 0 ? 0 : errno;
  const int closeErr = ::close(fd) == 0 ? 0 : errno;
  if (syncErr || closeErr) {
    ::unlink(tmp.c_str());
    fail(path, what, "flushing the temporary file " + tmp, syncErr ? syncErr : closeErr);
  }
  publish(tmp, path, what, false);  // fsynced above
}

// \p tmp (a folder) takes the place of the folder \p path: exchanged in one step
// (RENAME_EXCHANGE), the old one then removed, so that <path> is the old or the new folder,
// never a mixture or missing. On a file system without RENAME_EXCHANGE the old folder is
// moved aside first (a short window in which <path> is missing).
void replaceFolder(const std::string& tmp, const std::string& path, const std::string& what) {
  if (::renameat2(AT_FDCWD, tmp.c_str(), AT_FDCWD, path.c_str(), RENAME_EXCHANGE) == 0) {
    removeQuietly(tmp);  // now the old folder
    return;
  }
  if (errno != EINVAL && errno != ENOSYS) {
    const int err = errno;
    removeQuietly(tmp);
    fail(path, what, "exchanging it with " + tmp, err);
  }
  const fs::path p(path);
  const std::string aside =
      (p.parent_path() / ("." + p.filename().string() + ".old-" + std::to_string(::getpid())))
          .string();
  if (::rename(path.c_str(), aside.c_str()) != 0) {
    const int err = errno;
    removeQuietly(tmp);
    fail(path, what, "moving the older " + path + " aside", err);
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::rename(aside.c_str(), path.c_str());
    removeQuietly(tmp);
    fail(path, what, "renaming " + tmp + " to it", err);
  }
  removeQuietly(aside);
}

}  // namespace

std::string readText(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw IoError(path + ": cannot read: " + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd, &st) == 0 && S_ISDIR(st.st_mode)) {
    ::close(fd);
    throw IoError(path + ": cannot read: is a folder, not a file");
  }
  std::string text;
  char buf[65536];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int err = errno;
      ::close(fd);
      throw IoError(path + ": cannot read: " + std::strerror(err));
    }
    if (n == 0) break;
    text.append(buf, static_cast<size_t>(n));
  }
  ::close(fd);
  return text;
}

std::string temporaryPathFor(const std::string& path) {
  static std::atomic<unsigned> counter{0};
  return path + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
}

void writeFileAtomically(const std::string& path, const std::string& bytes,
                         const std::string& what) {
  writeBytes(path, bytes.data(), bytes.size(), what);
}

void writeFileAtomically(const std::string& path, const std::vector<char>& bytes,
                         const std::string& what) {
  writeBytes(path, bytes.data(), bytes.size(), what);
}

void writeFileAtomically(const std::string& path, const std::vector<unsigned char>& bytes,
                         const std::string& what) {
  writeBytes(path, reinterpret_cast<const char*>(bytes.data()), bytes.size(), what);
}

void publishFile(const std::string& tmp, const std::string& path, const std::string& what) {
  publish(tmp, path, what, true);
}

namespace {

// The one rename that publishes a file or folder in the project.
void publish(const std::string& tmp, const std::string& path, const std::string& what,
             bool syncTmp) {
  std::error_code ec;
  const bool folder = fs::is_directory(tmp, ec);
  if (!folder && syncTmp) {
    if (const int err = syncPath(tmp)) {
      removeQuietly(tmp);
      fail(path, what, "flushing " + tmp, err);
    }
  }
  if (folder && fs::exists(path, ec)) {
    replaceFolder(tmp, path, what);
  } else if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    removeQuietly(tmp);
    fail(path, what, "renaming " + tmp + " to it", err);
  }
  if (const int err = syncPath(folderOf(path))) fail(path, what, "flushing its folder", err);
}

}  // namespace

void removeQuietly(const std::string& path) noexcept {
  std::error_code ec;
  fs::remove_all(path, ec);
}

}  // namespace sail
