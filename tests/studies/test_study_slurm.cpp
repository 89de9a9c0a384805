// The Slurm executor on a real (single-node) cluster: an 8-run study with 2 runs per array task
// and a dependent collect job gives the same study.csv as the local executor, except wall times.
//
// Needs a running cluster (bash scripts/local_slurm.sh start, as root). With SAIL_REQUIRE_SLURM
// set (CI sets it) a missing cluster is a failure; without it the test is skipped with a message.
#include <gtest/gtest.h>

#include <cstdlib>

#include "study_test_util.h"

using namespace studytest;

TEST(StudySlurm, ArrayOfTwoRunsPerTaskMatchesLocal) {
  const bool required = std::getenv("SAIL_REQUIRE_SLURM") != nullptr;
  const Cmd status =
      sh("bash " + q(fs::path(SAIL_SOURCE_DIR) / "scripts/local_slurm.sh") + " status");
  if (status.rc != 0) {
    if (required)
      FAIL() << "SAIL_REQUIRE_SLURM is set but no Slurm cluster answers:\n" << status.out;
    GTEST_SKIP() << "no Slurm cluster (start one with: sudo bash scripts/local_slurm.sh start; "
                    "set SAIL_REQUIRE_SLURM=1 to make this a failure)";
  }
  const fs::path d = scratch("slurm");
  writeStudy(d, "study.yaml", 4, "slurm: {runs_per_task: 2, time: '00:10:00', mem: 500M}\n");
  const Cmd local =
      sh(sweep() + " " + q(d / "study.yaml") + " --jobs 2 --no-plots --out " + q(d / "local"));
  ASSERT_EQ(local.rc, 0) << local.out;
  const Cmd sl = sh("timeout 600 " + sweep() + " " + q(d / "study.yaml") +
                    " --executor slurm --throttle 2 --wait --out " + q(d / "slurm"));
  ASSERT_EQ(sl.rc, 0) << sl.out;
  EXPECT_NE(sl.out.find("--array=0-3%2"), std::string::npos) << sl.out;  // 8 runs, 2 per task
  EXPECT_NE(sl.out.find("--dependency=afterany:"), std::string::npos) << sl.out;
  EXPECT_NE(sl.out.find("'--mem=500M'"), std::string::npos) << sl.out;  // argv, quoted for show
  // Two runs per task, sample-major: both controllers of one sample in one task.
  const std::string tasks = readText(d / "slurm" / "slurm" / "tasks-0.txt");
  EXPECT_EQ(tasks, "0 4\n1 5\n2 6\n3 7\n");
  const CsvTable a = readCsvTable(d / "local" / "study.csv");
  const CsvTable b = readCsvTable(d / "slurm" / "study.csv");
  ASSERT_EQ(a.header, b.header);
  ASSERT_EQ(a.rows.size(), 8u);
  ASSERT_EQ(b.rows.size(), 8u) << b.text;
  const int wall = a.col("wall_time_s");
  for (size_t i = 0; i < a.rows.size(); ++i) {
    EXPECT_EQ(b.rows[i][b.col("status")], "completed") << b.text;
    for (size_t c = 0; c < a.header.size(); ++c)
      if (static_cast<int>(c) != wall) {
        EXPECT_EQ(a.rows[i][c], b.rows[i][c]) << "row " << i << " column " << a.header[c];
      }
  }
  EXPECT_TRUE(fs::exists(d / "slurm" / "plots" / "histograms.png"));  // the collect job plotted
  const Cmd st = sh(sweep() + " status " + q(d / "slurm"));
  EXPECT_NE(st.out.find("8 completed, 0 failed, 0 running, 0 not run"), std::string::npos)
      << st.out;
}
