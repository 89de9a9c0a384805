// Output plumbing: atomic publication of CSV series and files.
#include "sail/run_output.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace fs = std::filesystem;

namespace {
std::string slurp(const std::string& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
fs::path scratch(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("sail_test_run_output_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}
}  // namespace

TEST(CsvSeries, ReadersSeeNothingUntilPublished) {
  const fs::path d = scratch("csv");
  const std::string p = (d / "ts.csv").string();
  {
    sail::CsvSeries csv(p, {"time", "x"}, {"a comment"});
    csv.append({0.0, 1.5});
    csv.append({1.0, -2.25});
    EXPECT_FALSE(fs::exists(p));
    EXPECT_TRUE(fs::exists(p + ".partial"));
    EXPECT_THROW(csv.append({1.0}), std::invalid_argument);
    csv.publish();
    EXPECT_TRUE(fs::exists(p));
    EXPECT_FALSE(fs::exists(p + ".partial"));
    EXPECT_EQ(csv.rows(), 2);
  }
  EXPECT_EQ(slurp(p), "# a comment\ntime,x\n0,1.5\n1,-2.25\n");
}

TEST(CsvSeries, DestructorPublishesWhatWasWritten) {
  const fs::path d = scratch("csv_destroy");
  const std::string p = (d / "ts.csv").string();
  {
    sail::CsvSeries csv(p, {"t"});
    csv.append({3.0});
  }  // e.g. unwinding after an exception mid-run
  EXPECT_EQ(slurp(p), "t\n3\n");
}

TEST(WriteFileAtomically, ReplacesContentAndLeavesNoTemporary) {
  const fs::path d = scratch("atomic");
  const std::string p = (d / "summary.json").string();
  sail::writeFileAtomically(p, "{\"a\": 1}\n");
  sail::writeFileAtomically(p, "{\"a\": 2}\n");
  EXPECT_EQ(slurp(p), "{\"a\": 2}\n");
  int files = 0;
  for (const auto& e : fs::directory_iterator(d)) (void)e, ++files;
  EXPECT_EQ(files, 1);
  EXPECT_THROW(sail::writeFileAtomically((d / "no_such_dir" / "x").string(), "x"), std::runtime_error);
}
