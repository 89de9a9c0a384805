// Unit tests of the third fault campaign's study cases (issue 27, items 1-7; docs/reliability.md,
// "Third campaign (issue 27)"): duplicate keys and bad values in study files, plan sizes counted
// in 64 bits and refused before anything is written, study names, the study folder lock, the
// model and sail files in the fingerprint, running markers and unreadable results. No
// simulation runs (test_study_faults_cli runs sail_sweep itself).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "sail/common/errors.h"
#include "sail/scenarios/scenario_config.h"
#include "sail/studies/study.h"
#include "scratch_dir.h"
#include "tmpfs_mount.h"

namespace fs = std::filesystem;
using namespace sail::study;

namespace {

void writeText(const fs::path& p, const std::string& s) {
  std::ofstream out(p, std::ios::binary);
  out << s;
}

std::string readText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

constexpr const char* kBase =
    "name: base\nmodel: {file: model.h5, modes: 4}\ncontrollers: [attitude, av1, av2]\n"
    "attitude: {initial_euler_deg: [0, 0, 0], target_euler_deg: [60, -60, -45]}\n"
    "gains: {k: 5.0}\nsimulation: {duration_s: 100}\n";

// A study of the base scenario above, in \p dir (study.yaml, base.yaml, model.h5).
void writeStudy(const fs::path& dir, const std::string& body, const std::string& base = kBase) {
  writeText(dir / "base.yaml", base);
  if (!fs::exists(dir / "model.h5")) writeText(dir / "model.h5", "model bytes, version 1");
  writeText(dir / "study.yaml", "scenario: base.yaml\n" + body);
}

// The message of the InputError that loading and planning the study throw ("no error" if none).
std::string planError(const fs::path& dir, const std::string& body, const PlanOptions& opt = {},
                      const std::string& base = kBase) {
  writeStudy(dir, body, base);
  try {
    planStudy(loadStudy((dir / "study.yaml").string()), (dir / "out").string(), opt);
  } catch (const sail::InputError& e) {
    return e.what();
  }
  return "no error";
}

#define EXPECT_HAS(text, part) EXPECT_NE(std::string(text).find(part), std::string::npos) << (text)

}  // namespace

// --- 1. duplicate keys and values that are not of the key's kind --------------------------------

TEST(StudyFaults, DuplicateKeysAreRefusedNamingBothLines) {
  const sail::test::ScratchDir d;
  const std::string runs = planError(d.path(), "monte_carlo: {runs: 2, runs: 50}\n");
  EXPECT_HAS(runs, "study.yaml: duplicate key 'monte_carlo.runs' at line 2");
  const std::string grid = planError(d.path(), "grid:\n  gains.k: [4, 5]\n  gains.k: [6]\n");
  EXPECT_HAS(grid, "duplicate key 'grid.gains.k' at line 4 (first given at line 3)");
  const std::string disp = planError(
      d.path(),
      "monte_carlo:\n  runs: 2\n  dispersions:\n    gains.k: {dist: normal, std: 1, std: 2}\n");
  EXPECT_HAS(disp, "duplicate key 'monte_carlo.dispersions.gains.k.std' at line 5");
  // The base scenario is emitted into every run's file from its parsed form: checked too.
  const std::string base = planError(d.path(), "", {}, std::string(kBase) + "gains: {k: 7}\n");
  EXPECT_HAS(base, "base.yaml: duplicate key 'gains' at line 7 (first given at line 5)");
  EXPECT_FALSE(fs::exists(d / "out"));
}

TEST(StudyFaults, ValuesOfTheWrongKindNameFileKeyValueAndValidValues) {
  const sail::test::ScratchDir d;
  struct Case {
    std::string body;
    std::vector<std::string> parts;
  };
  const std::vector<Case> cases{
      {"monte_carlo: {runs: 2, paired: maybe}\n",
       {"study.yaml", "key 'monte_carlo.paired'", "'maybe'", "true, false"}},
      {"keep: [full]\n", {"study.yaml", "key 'keep'", "'[full]'", "summary, full"}},
      {"monte_carlo: {runs: 2, dispersions: {gains.k: {dist: [normal], std: 1}}}\n",
       {"key 'monte_carlo.dispersions.gains.k.dist'", "'[normal]'",
        "normal, uniform, truncated_normal, choice, rotation"}},
      {"monte_carlo: {runs: 2, dispersions: {gains.k: {std: 1}}}\n",
       {"key 'monte_carlo.dispersions.gains.k.dist'", "missing", "normal, uniform"}},
      {"monte_carlo: {runs: 2, dispersions: {gains.k: {dist: normal, std: 1, relative: "
       "perhaps}}}\n",
       {"key 'monte_carlo.dispersions.gains.k.relative'", "'perhaps'", "true, false"}},
      {"monte_carlo: {runs: 2, seed: -1}\n", {"key 'monte_carlo.seed'", "'-1'", "[0, 2^64 - 1]"}},
      {"monte_carlo: [2]\n", {"key 'monte_carlo'", "'[2]'", "runs, seed, paired, dispersions"}},
      {"slurm: {partition: [a, b]}\n", {"key 'slurm.partition'", "'[a, b]'", "single value"}},
      {"name: [a]\n", {"key 'name'", "'[a]'", "single value"}},
      {"grid: {gains.k: [4, 5, 4]}\n", {"key 'grid.gains.k'", "'4' is listed twice"}},
      {"set: {gains.k: 4}\ngrid: {gains.k: [4, 5]}\n",
       {"key 'grid.gains.k'", "also given in 'set'"}},
      {"set: {gains.k: 4}\nmonte_carlo: {runs: 2, dispersions: {gains.k: {dist: normal, std: "
       "1}}}\n",
       {"key 'monte_carlo.dispersions.gains.k'", "also given in 'set'"}},
      {"grid: {[a, b]: [1]}\n", {"key 'grid'", "keys must be plain names", "line 2"}},
  };
  for (const auto& c : cases) {
    const std::string e = planError(d.path(), c.body);
    for (const auto& p : c.parts) EXPECT_HAS(e, p) << " for: " << c.body;
    EXPECT_EQ(e.find("bad conversion"), std::string::npos) << e;
  }
  EXPECT_FALSE(fs::exists(d / "out"));
}

// --- 2. plan sizes ---------------------------------------------------------------------------

TEST(StudyFaults, ThreeAxesOf1300ValuesAreCountedIn64BitsAndRefused) {
  const sail::test::ScratchDir d;
  std::string grid = "grid:\n";
  for (const char* key : {"gains.k", "gains.k_prime", "control.rate_hz"}) {
    grid += std::string("  ") + key + ": [";
    for (int i = 0; i < 1300; ++i) grid += (i ? ", " : "") + std::to_string(1 + i);
    grid += "]\n";
  }
  // 3 controllers (the base's list) x 1300^3 = 6 591 000 000 runs: more than 2^31.
  const std::string e = planError(d.path(), grid);
  EXPECT_HAS(e, "3 x 1300 x 1300 x 1300 grid points x 1 sample = 6591000000 runs");
  EXPECT_HAS(e, "more than the limit of 100000 runs");
  EXPECT_HAS(e, "--allow-large");
  EXPECT_HAS(e, "TB of disk");
  PlanOptions large;
  large.allowLarge = true;
  EXPECT_HAS(planError(d.path(), grid, large), "more than 10000000 runs");
  EXPECT_FALSE(fs::exists(d / "out"));  // nothing written, not even the folder
}

TEST(StudyFaults, TenMillionMonteCarloRunsAreRefusedWithTheirDiskAndNothingIsWritten) {
  const sail::test::ScratchDir d;
  const std::string e =
      planError(d.path(), "grid: {controllers: [av1]}\nmonte_carlo: {runs: 10000000}\n");
  EXPECT_HAS(e, "1 grid point x 10000000 samples = 10000000 runs");
  EXPECT_HAS(e, "would take about");
  EXPECT_HAS(e, "per run with keep: summary");
  EXPECT_HAS(e, "more than the limit of 100000 runs");
  EXPECT_FALSE(fs::exists(d / "out"));
  // Just below the limit the plan is not refused for its size (the check is on the count; the
  // expansion of 100 000 runs is left to the CLI tests' smaller studies).
  writeStudy(d.path(), "grid: {controllers: [av1]}\nmonte_carlo: {runs: 3}\n");
  const Plan p = planStudy(loadStudy((d / "study.yaml").string()), (d / "out").string());
  EXPECT_EQ(p.runs.size(), 3u);
  EXPECT_GT(p.estimatedBytes, 3 * 8 * 4096);  // at least the folders and small files
  EXPECT_FALSE(fs::exists(d / "out"));        // planStudy writes nothing
}

TEST(StudyFaults, PlanLargerThanTheFreeDiskIsRefusedBeforeWriting) {
  const sail::test::ScratchDir d;
  sail::test::TmpfsMount disk(d / "small", 256 * 1024);
  if (!disk.ok()) GTEST_SKIP() << "no small disk for this test: " << disk.why();
  writeStudy(d.path(), "grid: {controllers: [av1]}\nmonte_carlo: {runs: 40}\n");
  try {
    planStudy(loadStudy((d / "study.yaml").string()), (d / "small" / "out").string());
    FAIL() << "a study of 40 runs was planned on a 256 kB disk";
  } catch (const sail::InputError& e) {
    EXPECT_HAS(e.what(), "40 runs");
    EXPECT_HAS(e.what(), "are free on the file system of " + (d / "small").string());
  }
  EXPECT_FALSE(fs::exists(d / "small" / "out"));
}

// --- 3. study names ----------------------------------------------------------------------------

TEST(StudyFaults, NameFollowsTheScenarioFolderNameRules) {
  const sail::test::ScratchDir d;
  const std::string nl = planError(d.path(), "name: \"x\\ngains: {k: 0.5}\\n#\"\n");
  EXPECT_HAS(nl, "key 'name'");
  EXPECT_HAS(nl, "'x\\ngains: {k: 0.5}\\n#'");  // shown escaped, on one line
  EXPECT_HAS(nl, "character 2 is a control character (\\n)");
  EXPECT_HAS(planError(d.path(), "name: \"..\"\n"), "'..' is not a folder of its own");
  EXPECT_HAS(planError(d.path(), "name: \".\"\n"), "'.' is not a folder of its own");
  EXPECT_HAS(planError(d.path(), "name: a/b\n"), "contains '/'");
  EXPECT_HAS(planError(d.path(), "name: \"a\\tb\"\n"), "without control characters");
  EXPECT_HAS(planError(d.path(), "name: " + std::string(256, 'n') + "\n"), "256 bytes long");
  EXPECT_FALSE(fs::exists(d / "out"));
  writeStudy(d.path(), "name: \"my study 2\"\n");
  EXPECT_EQ(loadStudy((d / "study.yaml").string()).name, "my study 2");
}

TEST(StudyFaults, NewlinesInTheFolderCannotInjectKeysIntoRunFiles) {
  const sail::test::ScratchDir d;
  // The name is checked; the folder (--out) may hold anything: every generated comment is one
  // line, so nothing can become a key of the run's scenario.
  writeStudy(d.path(), "grid: {controllers: [av1]}\n");
  const fs::path out = d / "o\ngains: {k: 0.5}\n#";
  const Plan p = preparePlan(loadStudy((d / "study.yaml").string()), out.string());
  ASSERT_EQ(p.runs.size(), 1u);
  const sail::ScenarioConfig c = sail::loadScenario(p.runs[0].dir + "/scenario.yaml");
  EXPECT_DOUBLE_EQ(c.k, 5.0);
  EXPECT_EQ(readText(p.runs[0].dir + "/scenario.yaml").find("\ngains: {k: 0.5}"),
            std::string::npos);
}

// --- 4. the study folder lock ------------------------------------------------------------------

TEST(StudyFaults, StudyFolderLockNamesTheHolder) {
  const sail::test::ScratchDir d;
  const StudyLock first((d / "study").string());
  try {
    const StudyLock second((d / "study").string());
    FAIL() << "a study folder was locked twice";
  } catch (const sail::IoError& e) {
    EXPECT_HAS(e.what(), "study folder " + (d / "study").string() + " in use by pid " +
                             std::to_string(::getpid()));
    EXPECT_HAS(e.what(), "another sail_sweep");
  }
  EXPECT_EQ(readText(d / "study" / ".sail_sweep.lock"), std::to_string(::getpid()) + "\n");
}

// --- 6. model and sail files in the fingerprint -----------------------------------------------

TEST(StudyFaults, ReplacedModelFileIsRefusedNamingIt) {
  const sail::test::ScratchDir d;
  writeStudy(d.path(), "grid: {controllers: [av1, av2]}\n");
  const StudyFile s = loadStudy((d / "study.yaml").string());
  preparePlan(s, (d / "out").string());
  const nlohmann::json inputs = nlohmann::json::parse(readText(d / "out" / "inputs.json"));
  ASSERT_EQ(inputs.size(), 1u);
  EXPECT_EQ(inputs[0]["kind"], "model file");
  EXPECT_EQ(inputs[0]["path"], (d / "model.h5").string());
  const auto planTime = fs::last_write_time(d / "out" / "plan.json");
  // Another model under the same name.
  writeText(d / "model.h5", "model bytes, version 2");
  try {
    preparePlan(s, (d / "out").string());
    FAIL() << "a replaced model file was not noticed";
  } catch (const sail::InputError& e) {
    EXPECT_HAS(e.what(), "the model file " + (d / "model.h5").string() + " changed since");
    EXPECT_HAS(e.what(), "content checksum fnv1a64:");
  }
  EXPECT_THROW(checkInputsUnchanged((d / "out").string()), sail::InputError);  // Slurm tasks
  EXPECT_EQ(fs::last_write_time(d / "out" / "plan.json"), planTime);           // nothing written
  // The original content again: accepted.
  writeText(d / "model.h5", "model bytes, version 1");
  EXPECT_NO_THROW(preparePlan(s, (d / "out").string()));
  EXPECT_NO_THROW(checkInputsUnchanged((d / "out").string()));
}

TEST(StudyFaults, SailFilesOfBaseAndGridAreFingerprintedByContent) {
  const sail::test::ScratchDir d;
  const std::string sail = readText(fs::path(SAIL_SOURCE_DIR) / "fem_export/sails/paper_150m.yaml");
  writeText(d / "a.yaml", sail);
  writeText(d / "b.yaml", sail);
  const std::string base =
      "name: base\nmodel: {sail: a.yaml, export_modes: 4, modes: 4}\ncontrollers: [av1]\n"
      "simulation: {duration_s: 100}\n";
  // A grid over model.sail: every value is an input.
  writeStudy(d.path(), "grid: {model.sail: [a.yaml, b.yaml]}\n", base);
  const StudyFile s = loadStudy((d / "study.yaml").string());
  preparePlan(s, (d / "out").string());
  EXPECT_EQ(nlohmann::json::parse(readText(d / "out" / "inputs.json")).size(), 2u);
  // A comment does not change the content.
  writeText(d / "b.yaml", "# a comment\n" + sail);
  EXPECT_NO_THROW(preparePlan(s, (d / "out").string()));
  // A changed value does.
  std::string other = sail;
  const auto at = other.find("side:");
  ASSERT_NE(at, std::string::npos);
  other.insert(other.find_first_of("0123456789", at), "1");
  writeText(d / "b.yaml", other);
  try {
    preparePlan(s, (d / "out").string());
    FAIL() << "a changed grid sail file was not noticed";
  } catch (const sail::InputError& e) {
    EXPECT_HAS(e.what(), "the sail file " + (d / "b.yaml").string() + " changed since");
  }
  // The base sail of sail.* dispersions.
  writeText(d / "b.yaml", sail);
  writeStudy(d.path(),
             "monte_carlo: {runs: 2, dispersions: {sail.vanes.leg: {dist: normal, std: 0.1}}}\n",
             base);
  const StudyFile s2 = loadStudy((d / "study.yaml").string());
  preparePlan(s2, (d / "out2").string());
  writeText(d / "a.yaml", other);
  try {
    preparePlan(s2, (d / "out2").string());
    FAIL() << "a changed base sail was not noticed";
  } catch (const sail::InputError& e) {
    EXPECT_HAS(e.what(), "the sail file " + (d / "a.yaml").string() + " changed since");
  }
}

// --- 5. running markers ------------------------------------------------------------------------

namespace {

// The start time of a process (/proc/<pid>/stat field 22).
unsigned long long startOf(pid_t pid) {
  const std::string stat = readText("/proc/" + std::to_string(pid) + "/stat");
  std::istringstream in(stat.substr(stat.rfind(')') + 2));
  std::string f;
  for (int i = 3; i <= 21; ++i) in >> f;
  unsigned long long t = 0;
  in >> t;
  return t;
}

std::string hostName() {
  char b[256] = {0};
  ::gethostname(b, sizeof b - 1);
  return b;
}

}  // namespace

TEST(StudyFaults, RunsOfLiveProcessesAreBusyAndStaleMarkersAreNot) {
  const sail::test::ScratchDir d;
  writeStudy(d.path(), "grid: {controllers: [attitude, av1, av2]}\n");
  const Plan p = preparePlan(loadStudy((d / "study.yaml").string()), (d / "out").string());
  ASSERT_EQ(p.runs.size(), 3u);
  const std::string boot = [] {
    std::string b = readText("/proc/sys/kernel/random/boot_id");
    while (!b.empty() && b.back() == '\n') b.pop_back();
    return b;
  }();
  const long me = ::getpid();
  // Run 0: its sail_run is this (live) process. Run 1: a pid whose start time does not match
  // (the pid was used again): stale. Run 2: another host: cannot be checked, busy.
  writeText(p.runs[0].dir + "/running", nlohmann::json{{"host", hostName()},
                                                       {"boot_id", boot},
                                                       {"sail_sweep_pid", 999999999},
                                                       {"sail_run_pid", me},
                                                       {"sail_run_start", startOf(me)}}
                                            .dump());
  writeText(p.runs[1].dir + "/running", nlohmann::json{{"host", hostName()},
                                                       {"boot_id", boot},
                                                       {"sail_sweep_pid", me},
                                                       {"sail_sweep_start", startOf(me) + 1}}
                                            .dump());
  writeText(p.runs[2].dir + "/running", "elsewhere.example 4242\n");  // the older format
  const PendingRuns pending = findPendingRuns(p, false);
  ASSERT_EQ(pending.busy.size(), 2u);
  EXPECT_EQ(pending.busy[0].index, 0);
  EXPECT_HAS(pending.busy[0].why,
             "run 0 (runs/00000) is being run by sail_run pid " + std::to_string(me));
  EXPECT_HAS(pending.busy[0].why, "(its sail_sweep, pid 999999999, is gone)");
  EXPECT_EQ(pending.busy[1].index, 2);
  EXPECT_HAS(pending.busy[1].why, "host elsewhere.example");
  EXPECT_HAS(pending.busy[1].why, "remove " + p.runs[2].dir + "/running");
  EXPECT_EQ(pending.runs, std::vector<int>{1});
}

// --- 7. unreadable results -----------------------------------------------------------------------

TEST(StudyFaults, UnreadableResultsAreNamedWithTheReason) {
  const sail::test::ScratchDir d;
  writeStudy(d.path(), "grid: {controllers: [av1]}\nmonte_carlo: {runs: 6}\n");
  const Plan p = preparePlan(loadStudy((d / "study.yaml").string()), (d / "out").string());
  ASSERT_EQ(p.runs.size(), 6u);
  const std::string good =
      "{\"index\": 0, \"status\": \"completed\", \"reason\": \"\", \"wall_time_s\": 1.5, "
      "\"metrics\": {\"settling_time_s\": 7000}}\n";
  writeText(p.runs[0].dir + "/result.json", good);
  writeText(p.runs[1].dir + "/result.json", good.substr(0, 40));  // torn
  writeText(p.runs[2].dir + "/result.json", "");                  // empty
  writeText(p.runs[3].dir + "/result.json", good);                // run 0's
  writeText(p.runs[4].dir + "/result.json",
            "{\"index\": 4, \"status\": \"maybe\", \"metrics\": {}}");
  // run 5: no result (missing, not unreadable)
  RunResult r;
  std::string why;
  EXPECT_EQ(readResultFile(p.runs[0].dir, 0, r, &why), ResultState::Ok);
  EXPECT_EQ(readResultFile(p.runs[1].dir, 1, r, &why), ResultState::Unreadable);
  EXPECT_HAS(why, p.runs[1].dir + "/result.json: not valid JSON");
  EXPECT_EQ(readResultFile(p.runs[2].dir, 2, r, &why), ResultState::Unreadable);
  EXPECT_HAS(why, "result.json: is empty (0 bytes)");
  EXPECT_EQ(readResultFile(p.runs[3].dir, 3, r, &why), ResultState::Unreadable);
  EXPECT_HAS(why, "key 'index' = 0, but this is the folder of run 3");
  EXPECT_EQ(readResultFile(p.runs[4].dir, 4, r, &why), ResultState::Unreadable);
  EXPECT_HAS(why, "key 'status' = \"maybe\" is not one of completed, failed");
  writeText(p.runs[4].dir + "/result.json",
            "{\"index\": 4, \"status\": \"complted\", \"metrics\": {}}");
  EXPECT_EQ(readResultFile(p.runs[4].dir, 4, r, &why), ResultState::Unreadable);
  EXPECT_HAS(why, "is not one of completed, failed; did you mean 'completed'?");
  writeText(p.runs[4].dir + "/result.json",
            "{\"index\": 4, \"status\": \"maybe\", \"metrics\": {}}");
  EXPECT_EQ(readResultFile(p.runs[5].dir, 5, r, &why), ResultState::Missing);

  int unreadable = 0;
  EXPECT_EQ(collect((d / "out").string(), false, nullptr, &unreadable), 1);
  EXPECT_EQ(unreadable, 4);
  const std::string csv = readText(d / "out" / "study.csv");
  EXPECT_HAS(csv, "\n1,1,0,");
  EXPECT_HAS(csv, ",unreadable,");
  EXPECT_HAS(csv, p.runs[1].dir + "/result.json: not valid JSON");
  EXPECT_HAS(csv, ",missing,");
  const nlohmann::json j = nlohmann::json::parse(readText(d / "out" / "study.json"));
  EXPECT_EQ(j["completed"], 1);
  EXPECT_EQ(j["unreadable"], 4);
  EXPECT_EQ(j["missing"], 1);
  ASSERT_EQ(j["unreadable_results"].size(), 4u);
  EXPECT_EQ(j["unreadable_results"][0]["index"], 1);
  // A resume runs them again and says why.
  const PendingRuns pending = findPendingRuns(p, false);
  EXPECT_EQ(pending.runs.size(), 5u);
  ASSERT_EQ(pending.unreadable.size(), 4u);
  EXPECT_HAS(pending.unreadable[0], "run 1: " + p.runs[1].dir + "/result.json: not valid JSON");
}
