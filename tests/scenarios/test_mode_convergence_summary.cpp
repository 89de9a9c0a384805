// summary.json of a run records the model file's mesh-convergence verdict on the run's modes
// ("mode_convergence", docs/scenarios.md): a small sail's convergence study (fem_export
// --convergence --out in-process) gives the model file; a 2 s run of 6 of its 8 modes lists
// exactly those 6 modes, split as the file's verdict says; a file without the verdict gives a
// summary without the key.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "sail/fem_export/fem_convergence.h"
#include "sail/modal_model/modal_model.h"
#include "sail/scenarios/scenario_config.h"
#include "sail/scenarios/scenario_runner.h"
#include "sail_test_scratch.h"

namespace fs = std::filesystem;

namespace {

nlohmann::json runAndReadSummary(const fs::path& model, const fs::path& out) {
  const sail::ScenarioConfig c = sail::parseScenario(
      "name: conv\nmodel: {file: " + model.string() +
          ", modes: 6}\n"
          "simulation: {duration_s: 2}\noutput: {interval_s: 0.5, plots: false}\n"
          "controllers: [av2]\n",
      "conv.yaml", ".", {});
  const std::vector<sail::RunSummary> r = sail::runScenario(c, out.string());
  EXPECT_EQ(r.size(), 1u);
  std::ifstream in(out / "av2" / "summary.json");
  return nlohmann::json::parse(in);
}

TEST(ModeConvergenceSummary, SummaryListsTheVerdictOnTheRunsModes) {
  const fs::path dir = sail::test::makeScratchDir();
  sail::SailDescription sail =
      sail::loadSailDescription(std::string(SAIL_SOURCE_DIR) + "/tests/scenarios/data/s6.yaml");
  const sail::ConvergenceStudy st = sail::runConvergenceStudy(sail, 8, 2, sail::ExportOptions{});
  sail::ModalModelData d = st.base;
  d.convergence = sail::toModeConvergence(st);
  const fs::path with = dir / "with_verdict.h5", without = dir / "without.h5";
  sail::writeModalModel(sail::ModalModel::fromData(d, "s6"), with.string());
  sail::writeModalModel(sail::ModalModel::fromData(st.base, "s6"), without.string());

  const nlohmann::json j = runAndReadSummary(with, dir / "out");
  ASSERT_EQ(j["status"], "completed") << j.dump(1);
  ASSERT_TRUE(j.contains("mode_convergence")) << j.dump(1);
  const nlohmann::json& m = j["mode_convergence"];
  std::vector<int> yes, no;
  for (int k = 0; k < 6; ++k) (st.converged[k] ? yes : no).push_back(k + 1);
  EXPECT_EQ(m["converged"].get<std::vector<int>>(), yes);
  EXPECT_EQ(m["not_converged"].get<std::vector<int>>(), no);
  EXPECT_EQ(m["family"], "straight");
  EXPECT_EQ(m["mesh_levels"].get<std::vector<double>>(), (std::vector<double>{6, 12}));
  EXPECT_NE(m["source"].get<std::string>().find(with.string()), std::string::npos);
  EXPECT_NE(m["criterion"].get<std::string>().find("subspace MAC"), std::string::npos);

  const nlohmann::json plain = runAndReadSummary(without, dir / "out_plain");
  ASSERT_EQ(plain["status"], "completed");
  EXPECT_FALSE(plain.contains("mode_convergence"));
}

}  // namespace
