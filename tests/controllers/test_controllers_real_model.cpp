// The paper sail exported by fem_export (integration): the identities of docs/theory.md section 3
// and the closed-loop analysis of the three controllers with N = 20 and N = 100 modes.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "sail/common/errors.h"
#include "sail/controllers/closed_loop_analysis.h"
#include "sail/modal_model/modal_model.h"

namespace {

// Exports the paper sail once per test binary run (about a second), or uses $SAIL_TEST_MODEL.
// A failed export is a failure of every test here, never a skip: fem_export is always built
// with the suite (CMake adds the dependency), so a missing binary or a failing export means a
// broken fem_export, which must not turn these integration tests silently into no-ops.
class PaperModel : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (const char* env = std::getenv("SAIL_TEST_MODEL")) {
      path_ = env;
      return;
    }
    const std::string exe = std::string(SAIL_BINARY_DIR) + "/bin/fem_export";
    const std::string sail = std::string(SAIL_SOURCE_DIR) + "/fem_export/sails/paper_150m.yaml";
    // One file per process: ctest runs the tests of this binary in parallel processes.
    const std::string stem =
        std::string(SAIL_BINARY_DIR) + "/tests/ctrl_paper_model_" + std::to_string(getpid());
    const std::string out = stem + ".h5";
    const std::string log = stem + ".log";
    const std::string cmd =
        exe + " --sail " + sail + " --out " + out + " --modes 100 --table 0 > " + log + " 2>&1";
    const int rc = std::system(cmd.c_str());
    if (rc == 0 && std::ifstream(out)) {
      path_ = out;
      std::remove(log.c_str());
      return;
    }
    std::ifstream in(log);
    std::stringstream ss;
    ss << in.rdbuf();
    error_ = "model export failed (status " + std::to_string(rc) + "): " + cmd + "\n" + ss.str();
  }
  static void TearDownTestSuite() {
    if (!std::getenv("SAIL_TEST_MODEL") && !path_.empty()) std::remove(path_.c_str());
  }
  void SetUp() override {
    if (path_.empty()) FAIL() << error_;
  }
  static std::string path_;
  static std::string error_;
};
std::string PaperModel::error_;
std::string PaperModel::path_;

TEST_F(PaperModel, CollocationIdentities) {
  const sail::ControlModel m = sail::ControlModel::fromModalModel(sail::readModalModel(path_));
  const double L = m.boomLength;
  EXPECT_NEAR(L, 150 / std::sqrt(2.0), 1e-9);
  sail::Matrix3x8 R19;  // Eq. 19
  R19 << 0, 0, 0, 2, 0, 0, 0, -2, 0, -2, 0, 0, 0, 2, 0, 0, 1, 0, 1, 0, 1, 0, 1, 0;
  R19 /= 4 * L;
  EXPECT_LT((m.R - R19).cwiseAbs().maxCoeff(), 1e-12 / L);
  EXPECT_LT((m.B_Theta * m.R.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(),
            1e-12);                                                             // F = R^T
  EXPECT_LT((m.R * m.B_U.transpose()).cwiseAbs().maxCoeff(), 1e-14 / L);        // R B_U^T = 0
  EXPECT_LT((m.B_U * m.B_Theta.transpose()).cwiseAbs().maxCoeff(), 1e-12 * L);  // B_U B_Theta^T = 0
}

void checkModes(const std::string& path, int N) {
  const sail::ControlModel m = sail::ControlModel::fromModalModel(sail::readModalModel(path), N);
  for (sail::ControllerType t :
       {sail::ControllerType::Attitude, sail::ControllerType::Av1, sail::ControllerType::Av2}) {
    SCOPED_TRACE(sail::toString(t) + " N = " + std::to_string(N));
    const sail::ClosedLoopAnalysis a = sail::analyzeClosedLoop(t, m);
    const double tol = 1e-9 * a.eigenvalues.cwiseAbs().maxCoeff();
    EXPECT_LE(a.trajectoryFeedbackNorm, 1e-12);
    EXPECT_LT(a.splitModal.reassemblyError, 1e-13);
    EXPECT_LT(a.splitHub.reassemblyError, 1e-13);
    EXPECT_GE(a.stiffnessSymMinEig, 0.0);
    if (t != sail::ControllerType::Av1) {
      EXPECT_LE(a.maxRealAttitudeElastic, tol);
      EXPECT_LE(a.maxRealAll, tol);
      EXPECT_GE(a.dampingSymMinEig, -1e-12 * a.dampingSymMaxEig);
    }
    ::testing::Test::RecordProperty(sail::toString(t) + "_N" + std::to_string(N) + "_max_real",
                                    sail::formatNumber(a.maxRealAll));
    ::testing::Test::RecordProperty(
        sail::toString(t) + "_N" + std::to_string(N) + "_damping_sym_min_eig",
        sail::formatNumber(a.dampingSymMinEig));
  }
}

TEST_F(PaperModel, ClosedLoopN20) { checkModes(path_, 20); }
TEST_F(PaperModel, ClosedLoopN100) { checkModes(path_, 100); }

}  // namespace
