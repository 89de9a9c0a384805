#pragma once
/// \file scratch_dir.h
/// The current test's scratch folder, the same folder on every call within one test (so
/// helpers can ask for it repeatedly): the first call of a test makes it with
/// sail::test::makeScratchDir() (tests/sail_test_scratch.h: <build>/tests/scratch/
/// <Suite>.<Test>-<pid>, emptied), later calls of the same test return it.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "sail_test_scratch.h"

namespace sail::test {

inline std::filesystem::path scratchDir() {
  static std::string current;
  static std::filesystem::path dir;
  const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::string key =
      info ? std::string(info->test_suite_name()) + "." + info->name() : std::string("no_test");
  if (key != current || !std::filesystem::is_directory(dir)) {
    dir = makeScratchDir();
    current = key;
  }
  return dir;
}

/// A file in this test's scratch folder.
inline std::string scratchFile(const std::string& name) { return (scratchDir() / name).string(); }

}  // namespace sail::test
