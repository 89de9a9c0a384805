#pragma once
// A scratch folder for the running GoogleTest test, inside the build tree and unique per test
// and per process: <build>/tests/scratch/<Suite>.<Test>-<pid>. ctest runs the tests of one
// binary in parallel processes, and two suites may run in the same build tree at once, so no
// two tests (nor two runs of one test) ever share a path. Nothing is written outside the build
// tree (no /tmp: shared by every build tree and user). The folder is emptied on creation;
// ScratchDir removes it again when the test passed, and keeps it for inspection otherwise
// (until the next run of the same test, which removes copies whose process has ended).
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <string>

#ifndef SAIL_BINARY_DIR
#error "SAIL_BINARY_DIR must be defined (sail_add_test does it)"
#endif

namespace sail::test {

/// Path of the current test's scratch folder (created, empty). \p suffix distinguishes several
/// folders of one test.
inline std::filesystem::path makeScratchDir(const std::string& suffix = "") {
  const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = info ? std::string(info->test_suite_name()) + "." + info->name() : "no_test";
  for (char& c : name)
    if (c == '/') c = '_';  // parameterised tests
  if (!suffix.empty()) name += "." + suffix;
  const std::filesystem::path root = std::filesystem::path(SAIL_BINARY_DIR) / "tests" / "scratch";
  const std::filesystem::path d = root / (name + "-" + std::to_string(::getpid()));
  // Folders this test left in earlier runs (kept because they failed, or not removed) go when
  // the process that made them is gone: at most one stale copy per test.
  std::error_code ec;
  for (std::filesystem::directory_iterator it(root, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string leaf = it->path().filename().string();
    if (leaf.size() <= name.size() + 1 || leaf.compare(0, name.size() + 1, name + "-") != 0)
      continue;
    const std::string pid = leaf.substr(name.size() + 1);
    if (pid.find_first_not_of("0123456789") != std::string::npos) continue;
    if (::kill(static_cast<pid_t>(std::stol(pid)), 0) != 0 && errno == ESRCH) {
      std::error_code ignored;
      std::filesystem::remove_all(it->path(), ignored);
    }
  }
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

/// RAII form: the folder is removed at scope exit unless the test has failed.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& suffix = "") : path_(makeScratchDir(suffix)) {}
  ~ScratchDir() {
    if (!::testing::Test::HasFailure()) {
      std::error_code ec;
      std::filesystem::remove_all(path_, ec);
    }
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& leaf) const { return path_ / leaf; }

 private:
  std::filesystem::path path_;
};

}  // namespace sail::test
