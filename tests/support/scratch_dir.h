#pragma once
/// \file scratch_dir.h
/// A scratch folder per test: ctest runs every GoogleTest case as its own process, in
/// parallel, so no two tests may share a path. scratchDir() is
/// SAIL_BINARY_DIR/tests/scratch/<Suite>.<Test>, emptied on first use in the process.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

namespace sail::test {

inline std::filesystem::path scratchDir() {
  namespace fs = std::filesystem;
  const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::string name = info ? std::string(info->test_suite_name()) + "." + info->name()
                                : std::string("no_test");
  std::string safe;
  for (char c : name) safe += (c == '/' ? '_' : c);  // parameterised tests have '/' in names
  const fs::path dir = fs::path(SAIL_BINARY_DIR) / "tests" / "scratch" / safe;
  static std::string cleaned;  // clean once per test (one process runs one test under ctest)
  if (cleaned != safe) {
    std::error_code ec;
    fs::remove_all(dir, ec);
    cleaned = safe;
  }
  fs::create_directories(dir);
  return dir;
}

/// A file in this test's scratch folder.
inline std::string scratchFile(const std::string& name) { return (scratchDir() / name).string(); }

}  // namespace sail::test
