// fem_export under faults, as a user runs it (issue 10 item 2): a full disk during the write
// of the model file used to end in SIGSEGV (exit 139) with "m.h5.tmp-<pid>" left behind.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "sail/modal_model/modal_model.h"
#include "scratch_dir.h"
#include "tmpfs_mount.h"

namespace {

namespace fs = std::filesystem;

struct Result {
  int exit_code = -1;  // -1: killed by a signal
  int signal = 0;
  std::string output;
};

Result runExporter(const std::string& args, const fs::path& dir) {
  const fs::path log = dir / "fem_export.log";
  const std::string cmd =
      std::string(SAIL_BINARY_DIR) + "/bin/fem_export " + args + " > " + log.string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  Result r;
  // std::system runs /bin/sh, which reports a child killed by signal S as exit 128 + S.
  if (WIFEXITED(status)) {
    r.exit_code = WEXITSTATUS(status);
    if (r.exit_code > 128) r.signal = r.exit_code - 128;
  } else if (WIFSIGNALED(status)) {
    r.signal = WTERMSIG(status);
  }
  std::ifstream in(log);
  std::stringstream ss;
  ss << in.rdbuf();
  r.output = ss.str();
  return r;
}

TEST(FemExportFaults, FullDiskIsACleanErrorWithNothingLeft) {
  const fs::path dir = sail::test::scratchDir();
  const fs::path sail = dir / "s12.yaml";
  std::ofstream(sail) << "membrane: {divisions: 12}\nboom: {elements: 6}\n";
  sail::test::TmpfsMount disk(dir / "full", 300 * 1024);
  if (!disk.ok()) GTEST_SKIP() << "cannot make a small disk: " << disk.why();
  const fs::path out = disk.dir() / "m.h5";
  const Result r = runExporter(
      "--sail " + sail.string() + " --modes 60 --out " + out.string() + " --table 0", dir);
  EXPECT_EQ(r.signal, 0) << "fem_export crashed:\n" << r.output;
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("fem_export: error: " + out.string() + ": cannot write modal model"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("No space left on device"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("H5Dclose"), std::string::npos) << "HDF5 noise:\n" << r.output;
  EXPECT_TRUE(fs::is_empty(disk.dir())) << "something was left on the full disk";
}

// Item 10: the model file records the complete resolved sail description, defaults included.
TEST(FemExportFaults, ModelRecordsTheResolvedSailDescription) {
  const fs::path dir = sail::test::scratchDir();
  const fs::path out = dir / "m.h5";
  const Result r = runExporter("--sail " + std::string(SAIL_SOURCE_DIR) +
                                   "/tests/fem_export/data/tiny_sail.yaml --modes 10 --out " +
                                   out.string() + " --table 0",
                               dir);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const sail::ModalModel m = sail::readModalModel(out.string());
  const std::string& y = m->sail_resolved;
  for (const char* part : {"divisions: 3", "elements: 4", "mass: 291.05", "side: 150",
                           "youngs_modulus: 1.24e+11", "pressure: 4.56e-06"})
    EXPECT_NE(y.find(part), std::string::npos) << "lacks '" << part << "':\n" << y;
  EXPECT_EQ(m->sail_parameters.find("hub"), std::string::npos) << "the file as read is kept too";
}

}  // namespace
