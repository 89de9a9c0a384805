// ControlModel::fromModalModel and the sail_analyze CLI on a model file written by the
// modal_model writer (the consistent test model of tests/modal_model/model_factory.h).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "../modal_model/model_factory.h"
#include "sail/controllers/closed_loop_analysis.h"
#include "sail/modal_model/modal_model.h"
#include "scratch_dir.h"

namespace {

const std::string kBin = std::string(SAIL_BINARY_DIR) + "/bin/sail_analyze";

std::string writeTestModel(int N) {
  const std::string path = sail::test::scratchFile("model_" + std::to_string(N) + ".h5");
  sail::writeModalModel(sail::ModalModel::fromData(sail::test::makeModelData(N), "factory"), path);
  return path;
}

int run(const std::string& args, std::string& out) {
  // One output file per test: ctest runs the tests of this binary in parallel.
  const std::string outFile = sail::test::scratchFile("out.txt");
  const int rc = std::system((kBin + " " + args + " > " + outFile + " 2>&1").c_str());
  std::ifstream in(outFile);
  std::stringstream ss;
  ss << in.rdbuf();
  out = ss.str();
  return rc;
}

TEST(ControlModelFromFile, LateralColumnsAndTruncation) {
  const sail::ModalModel model =
      sail::ModalModel::fromData(sail::test::makeModelData(9), "factory");
  const sail::ControlModel c = sail::ControlModel::fromModalModel(model, 6);
  EXPECT_EQ(c.numModes(), 6);
  EXPECT_EQ(c.B_U, model.lateralBU());
  EXPECT_EQ(c.B_Theta, model.lateralBTheta());
  EXPECT_EQ(c.B_hat, model.lateralBhat().topRows(6));
  EXPECT_LT((c.R - model->R).cwiseAbs().maxCoeff(), 1e-17);
  EXPECT_EQ(c.S_U, model->S_U.leftCols(6));
  EXPECT_EQ(sail::ControlModel::fromModalModel(model).numModes(), 9);
  try {
    sail::ControlModel::fromModalModel(model, 10);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("[0, 9]"), std::string::npos) << e.what();
  }
}

TEST(SailAnalyzeCli, JsonMatchesLibrary) {
  const std::string path = writeTestModel(20);
  for (const char* name : {"attitude", "av1", "av2"}) {
    std::string out;
    ASSERT_EQ(run("--model " + path + " --modes 12 --controller " + name + " --json", out), 0)
        << out;
    const nlohmann::json j = nlohmann::json::parse(out);
    const sail::ClosedLoopAnalysis a =
        sail::analyzeClosedLoop(sail::parseControllerType(name),
                                sail::ControlModel::fromModalModel(sail::readModalModel(path), 12));
    EXPECT_EQ(j.at("controller"), name);
    EXPECT_EQ(j.at("modes"), 12);
    auto same = [&](const char* key, double v) {
      EXPECT_NEAR(j.at(key).get<double>(), v, 1e-12 * std::max(1.0, std::abs(v))) << key;
    };
    same("max_real_attitude_elastic", a.maxRealAttitudeElastic);
    same("max_real_trajectory", a.maxRealTrajectory);
    same("damping_sym_min_eig", a.dampingSymMinEig);
    same("damping_sym_max_eig", a.dampingSymMaxEig);
    same("stiffness_sym_min_eig", a.stiffnessSymMinEig);
    same("damping_sym_min_eig_all", a.dampingSymMinEigAll);
    EXPECT_EQ(j.at("eigenvalues").size(), 2u * (6 + 12));
  }
  std::string out;
  ASSERT_EQ(run("--model " + path + " --modes 3 --controller attitude", out), 0) << out;
  EXPECT_NE(out.find("max real part, attitude+elastic"), std::string::npos) << out;
}

TEST(SailAnalyzeCli, ErrorsNameTheProblem) {
  const std::string path = writeTestModel(4);
  std::string out;
  EXPECT_NE(run("--model " + path + " --controller pid", out), 0);
  EXPECT_NE(out.find("attitude, av1, av2"), std::string::npos) << out;
  EXPECT_NE(run("--model " + path + " --modes 7 --controller av1", out), 0);
  EXPECT_NE(out.find("[0, 4]"), std::string::npos) << out;
  EXPECT_NE(run("--model /nonexistent/x.h5 --controller av1", out), 0);
  EXPECT_NE(out.find("/nonexistent/x.h5"), std::string::npos) << out;
  EXPECT_NE(run("--controller av1", out), 0);
  EXPECT_NE(out.find("--model"), std::string::npos) << out;
}

// Issue 10 item 13: a gain of nan, inf, 0 or -1 used to fall back silently to the default.
TEST(SailAnalyzeCli, NonPositiveOrNonFiniteGainsRefused) {
  const std::string path = writeTestModel(4);
  for (const char* opt : {"--kv", "--k", "--kprime"})
    for (const char* v : {"nan", "inf", "0", "-1", "-inf"}) {
      std::string out;
      EXPECT_EQ(run("--model " + path + " --controller av1 " + opt + " " + v, out), 2 << 8)
          << opt << " " << v << ": " << out;
      EXPECT_NE(out.find(std::string(opt) + " '" + v + "': expected a finite gain > 0"),
                std::string::npos)
          << out;
    }
  std::string out;
  EXPECT_EQ(run("--model " + path + " --controller av1 --kv 0.5 --json", out), 0) << out;
  EXPECT_EQ(nlohmann::json::parse(out).at("k_v").get<double>(), 0.5);
}

}  // namespace
