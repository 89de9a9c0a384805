// bench_study_collect DIR [N]: writes a synthetic study of N run results (default 10 000) into
// DIR (a scratch folder, wiped first) and times the collection into study.csv / study.json.
// Plots are timed separately (they are optional: `sail_sweep collect DIR --no-plots`).
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "sail/common/cli.h"
#include "sail/scenarios/run_output.h"
#include "sail/studies/study.h"

namespace fs = std::filesystem;
using namespace sail::study;

namespace {

// Writes the synthetic study of \p n results into \p dir and collects it twice.
int benchCollect(const fs::path& dir, int n) {
  fs::remove_all(dir);
  fs::create_directories(dir / "runs");
  nlohmann::json plan;
  plan["study"] = "synthetic";
  plan["fingerprint"] = "0";
  plan["grid_points"] = 2;
  plan["samples"] = n / 2;
  plan["grid_keys"] = {"controllers"};
  plan["value_keys"] = {"controllers", "gains.k", "attitude.target_euler_deg"};
  plan["columns"] = {"controllers", "gains.k", "attitude.target_euler_deg[0]",
                     "attitude.target_euler_deg[1]", "attitude.target_euler_deg[2]"};
  plan["series_interval_s"] = 50.0;
  plan["duration_s"] = 10000.0;
  Random rng(7);
  for (int i = 0; i < n; ++i) {
    char name[16];
    std::snprintf(name, sizeof name, "%05d", i);
    const fs::path rd = dir / "runs" / name;
    fs::create_directories(rd);
    plan["runs"].push_back({{"index", i},
                            {"grid_point", i / (n / 2)},
                            {"sample", i % (n / 2)},
                            {"seed", deriveSeed(1, i % (n / 2))},
                            {"dir", "runs/" + std::string(name)},
                            {"values",
                             {i < n / 2 ? "attitude" : "av1",
                              5 + rng.normal(),
                              {60 + rng.normal(), -60 + rng.normal(), -45 + rng.normal()}}}});
    nlohmann::json r{{"index", i},
                     {"status", sail::toString(sail::RunStatus::Completed)},
                     {"reason", ""},
                     {"wall_time_s", 10 + rng.uniform()}};
    for (const auto& m : metricNames()) r["metrics"][m] = rng.uniform();
    sail::writeFileAtomically((rd / "result.json").string(), r.dump(1) + "\n");
  }
  sail::writeFileAtomically((dir / "plan.json").string(), plan.dump(1) + "\n");
  // Drop the page cache effect as far as we can without root tricks: collect twice, report both.
  for (int pass = 0; pass < 2; ++pass) {
    CollectTimes t;
    const auto t0 = std::chrono::steady_clock::now();
    const std::clock_t c0 = std::clock();
    const int got = collect(dir.string(), false, &t);
    const double cpu = double(std::clock() - c0) / CLOCKS_PER_SEC;
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::cout << "collect pass " << pass + 1 << ": " << got
              << " run results -> study.csv + study.json in " << s << " s wall, " << cpu
              << " s CPU (read " << t.read << " s, write " << t.write << " s)\n";
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  sail::cli::Tool tool("bench_study_collect", "bench_study_collect SCRATCH_DIR [N]",
                       "Writes a synthetic study of N run results (default 10000) into SCRATCH_DIR "
                       "(wiped first)\nand times the collection into study.csv / study.json.");
  std::string dir;
  int n = 10000;
  tool.app()
      .add_option("dir", dir, "scratch folder (wiped first)")
      ->required()
      ->option_text("SCRATCH_DIR");
  tool.app()
      .add_option("n", n, "run results")
      ->check(sail::cli::integerIn({2, 1e8}))
      ->option_text("N");
  return tool.run(argc, argv, [&] { return benchCollect(fs::absolute(dir), n); });
}
