// Checkpoint and resume (docs/checkpoints.md) on the real 150 m paper sail (the 30-mode model
// of the scenarios.export_model fixture, 6 modes kept, 20 s runs):
// - a checkpoint's State round trip (file written and read back) restores every State
//   variable bit for bit: time, q, u, z, vane angles and commands, controller memory;
// - a run of T and a run interrupted at T/2 (requestInterruptAt: a simulated time, no wall
//   clock) then resumed to T give byte-identical timeseries.csv, bit-identical states.h5 and
//   the same summary.json (every key but wall times and the work counters of the restart),
//   for av2 with the estimator and sensor noise (all controller memory) and for none;
// - the refusals: a completed run, a run without checkpoint, another scenario, another model
//   file; a resume interrupted before its next checkpoint leaves the interrupted run as it was;
// - issue 27 items 8-9: a checkpoint with one hex digit changed is refused (its content
//   checksum), also through sail_run (exit 2), and the folder stays byte for byte; a version 1
//   checkpoint (before the checksum) still resumes bit for bit, with a warning; a checkpoint in
//   another controller's folder, or resumed with a scenario of another name, is refused naming
//   the checkpoint's controller and scenario, the folder and the scenario file's name.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cctype>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "sail/common/checksum.h"
#include "sail/modal_model/modal_model.h"
#include "sail/render/state_history.h"
#include "sail/scenarios/checkpoint.h"
#include "sail/scenarios/run_status.h"
#include "sail/scenarios/scenario_config.h"
#include "sail/scenarios/scenario_runner.h"
#include "sail/scenarios/simulation.h"
#include "sail_test_scratch.h"

namespace fs = std::filesystem;
using ::testing::HasSubstr;

namespace {

const std::string kModel = std::string(SAIL_BINARY_DIR) + "/tests/scenario_paper_30.h5";
constexpr double kT = 20.0;  // [s] run length

// av2 with the estimator and noise on every sensor: every entry of the controller memory moves.
const char* kAv2 =
    "controllers: [av2]\nestimator: {enabled: true, cutoff_hz: 0.01}\n"
    "sensors: {attitude_sigma_deg: 0.01, rate_sigma_deg_s: 0.001, tip_velocity_sigma_m_s: 1.0e-4,"
    " hub_velocity_sigma_m_s: 1.0e-4, seed: 7}\n"
    "dynamics: {initial_modal_rate: 0.002}\n";
const char* kNone =
    "controllers: [none]\ndynamics: {initial_modal_rate: 0.002}\n"
    "attitude: {initial_rate_deg_s: [0.01, -0.02, 0.005]}\n";

std::string scenarioText(const std::string& extra, const std::string& model = kModel,
                         const std::string& name = "ckpt") {
  return "name: " + name + "\nmodel: {file: " + model +
         ", modes: 6}\n"
         "simulation: {duration_s: 20}\n"
         "output: {interval_s: 0.5, plots: false, checkpoint_interval_s: 4}\n" +
         extra;
}

sail::ScenarioConfig config(const std::string& extra, const std::string& model = kModel,
                            const std::vector<sail::Override>& overrides = {},
                            const std::string& name = "ckpt") {
  return sail::parseScenario(scenarioText(extra, model, name), "ckpt.yaml", ".", overrides);
}

void writeText(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << text;
  ASSERT_TRUE(out.good()) << p;
}

// sail_run with \p args (already quoted); its exit status, its output in \p log.
int sailRun(const std::string& args, const fs::path& log) {
  const std::string cmd = "'" + std::string(SAIL_BINARY_DIR) + "/bin/sail_run' " + args + " > '" +
                          log.string() + "' 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

// The message of the std::invalid_argument that resumeRun(\p c, \p runDir) throws ("" and a
// test failure if it resumes).
std::string resumeRefusal(const sail::ScenarioConfig& c, const fs::path& runDir) {
  sail::clearInterrupt();
  try {
    sail::resumeRun(c, runDir.string());
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  ADD_FAILURE() << "resume of " << runDir << " was not refused";
  return "";
}

std::string readText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

nlohmann::json readJson(const fs::path& p) { return nlohmann::json::parse(readText(p)); }

// Runs \p c into \p out; with \p interruptAt > 0 stopped at that simulated time.
sail::RunSummary run(const sail::ScenarioConfig& c, const fs::path& out, double interruptAt = -1) {
  sail::clearInterrupt();
  if (interruptAt > 0) sail::requestInterruptAt(interruptAt);
  const auto results = sail::runScenario(c, out.string());
  sail::clearInterrupt();
  EXPECT_EQ(results.size(), 1u);
  return results.empty() ? sail::RunSummary{} : results.front();
}

sail::RunSummary resume(const sail::ScenarioConfig& c, const fs::path& dir,
                        double interruptAt = -1) {
  sail::clearInterrupt();
  if (interruptAt > 0) sail::requestInterruptAt(interruptAt);
  const sail::RunSummary r = sail::resumeRun(c, dir.string());
  sail::clearInterrupt();
  return r;
}

// summary.json without what a restart changes by nature: wall times, the work counters that
// include the restart's own work (realizations, handleEvents calls) and the resume count.
nlohmann::json comparable(nlohmann::json j) {
  j.erase("wall_time_s");
  j.erase("sim_seconds_per_wall_second");
  j.erase("resumes");
  j["integrator_statistics"].erase("wall_time_s");
  j["integrator_statistics"].erase("realizations");
  j["integrator_statistics"].erase("events_handled");
  return j;
}

// Every file of the folder with its bytes (for "unchanged" checks).
std::map<std::string, std::string> snapshot(const fs::path& dir) {
  std::map<std::string, std::string> m;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) m[fs::relative(e.path(), dir).string()] = readText(e.path());
  return m;
}

void expectSameHistories(const fs::path& a, const fs::path& b) {
  const sail::StateHistory ha = sail::readStateHistory(a.string());
  const sail::StateHistory hb = sail::readStateHistory(b.string());
  ASSERT_EQ(ha.numRows(), hb.numRows());
  EXPECT_TRUE((ha.time.array() == hb.time.array()).all());
  EXPECT_TRUE((ha.q.array() == hb.q.array()).all());
  EXPECT_TRUE((ha.u.array() == hb.u.array()).all());
  EXPECT_TRUE((ha.eta.array() == hb.eta.array()).all());
  EXPECT_TRUE((ha.etaDot.array() == hb.etaDot.array()).all());
  EXPECT_TRUE((ha.alpha.array() == hb.alpha.array()).all());
}

// The interrupted-and-resumed run against the uninterrupted one.
void checkResumeIsIdentical(const std::string& extra, const std::string& controller) {
  const sail::test::ScratchDir dir;
  const sail::ScenarioConfig c = config(extra);
  const sail::RunSummary full = run(c, dir / "full");
  ASSERT_EQ(full.status, sail::RunStatus::Completed) << full.reason;
  EXPECT_FALSE(fs::exists(dir / "full" / controller / sail::kCheckpointFile));

  const sail::RunSummary half = run(c, dir / "part", kT / 2);
  ASSERT_EQ(half.status, sail::RunStatus::Interrupted) << half.reason;
  const fs::path runDir = dir / "part" / controller;
  const sail::Checkpoint ck = sail::readCheckpoint((runDir / sail::kCheckpointFile).string());
  // The checkpoint at the interrupt is the last restart point before T/2, past the periodic
  // one at 8 s.
  EXPECT_GE(ck.state.time, 8.0);
  EXPECT_LT(ck.state.time, kT / 2);

  const sail::RunSummary resumed = resume(c, runDir);
  ASSERT_EQ(resumed.status, sail::RunStatus::Completed) << resumed.reason;
  EXPECT_EQ(resumed.resumes, 1);
  EXPECT_FALSE(fs::exists(runDir / sail::kCheckpointFile));  // completed: nothing to resume

  // Tolerance: none. Every byte of the time series and every bit of states.h5.
  const fs::path a = dir / "full" / controller, b = runDir;
  EXPECT_EQ(readText(a / "timeseries.csv"), readText(b / "timeseries.csv"));
  expectSameHistories(a / "states.h5", b / "states.h5");
  const nlohmann::json sa = readJson(a / "summary.json"), sb = readJson(b / "summary.json");
  EXPECT_EQ(comparable(sa), comparable(sb)) << sa.dump(1) << "\n" << sb.dump(1);
  EXPECT_EQ(sb["resumes"], 1);
}

}  // namespace

// Round trip of a State through checkpoint.json: every variable comes back bit for bit.
TEST(Checkpoint, StateRoundTripRestoresEveryVariable) {
  const sail::test::ScratchDir dir;
  const sail::ScenarioConfig c = config(kAv2);
  const sail::ModalModel model = sail::readModalModel(kModel);
  sail::Simulation sim(c, model, "av2", kModel);
  sim.initialize();
  ASSERT_EQ(sim.advanceTo(3.05), sail::RunStatus::Completed);
  const SimTK::State& s = sim.getState();
  sail::Checkpoint ck;
  ck.controller = "av2";
  ck.state = sail::saveState(s);
  ck.nextStepSize = 0.01;
  // Three sail variables (vane angles, commanded forces, vane health) and the controller memory.
  EXPECT_EQ(ck.state.discrete.size(), 4u);
  const fs::path file = dir / "checkpoint.json";
  sail::writeCheckpoint(file.string(), ck);
  const sail::Checkpoint back = sail::readCheckpoint(file.string());

  sail::Simulation other(c, model, "av2", kModel);
  SimTK::State r = other.getSystem().realizeTopology();
  sail::restoreState(back.state, r, file.string());
  EXPECT_EQ(std::memcmp(&r.getTime(), &s.getTime(), sizeof(double)), 0);
  ASSERT_EQ(r.getNY(), s.getNY());
  for (int i = 0; i < s.getNY(); ++i) EXPECT_EQ(r.getY()[i], s.getY()[i]) << "y[" << i << "]";
  // Through the components' own accessors (independent of the checkpoint's enumeration).
  EXPECT_EQ(other.getSail().getVaneAngles(r), sim.getSail().getVaneAngles(s));
  EXPECT_EQ(other.getSail().getCommandedForces(r), sim.getSail().getCommandedForces(s));
  const SimTK::Vector m1 = sim.getController()->getMemory(s),
                      m2 = other.getController()->getMemory(r);
  ASSERT_EQ(m1.size(), m2.size());
  for (int i = 0; i < m1.size(); ++i)  // NaN-safe bitwise comparison
    EXPECT_EQ(std::memcmp(&m1[i], &m2[i], sizeof(double)), 0) << "memory[" << i << "]";
  EXPECT_GT(sim.getController()->getNumUpdates(r), 30);  // the memory is not the initial one
  const sail::SavedState again = sail::saveState(r);
  EXPECT_EQ(again.configuration, ck.state.configuration);

  // A State of a different system is refused, naming the file.
  sail::Simulation none(config(kNone), model, "none", kModel);
  SimTK::State wrong = none.getSystem().realizeTopology();
  try {
    sail::restoreState(back.state, wrong, file.string());
    FAIL() << "a State of another system was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr(file.string()));
  }
}

TEST(Checkpoint, ResumedAv2RunIsIdentical) { checkResumeIsIdentical(kAv2, "av2"); }

TEST(Checkpoint, ResumedUncontrolledRunIsIdentical) { checkResumeIsIdentical(kNone, "none"); }

// Issue 25: the vane actuator's state and the actuation totals (summary.json "actuation") are
// continued bit for bit, with a centre-of-mass offset and a slew limit on.
TEST(Checkpoint, ResumedActuatedRunIsIdentical) {
  checkResumeIsIdentical(
      "controllers: [av1]\nvane_actuator: {enabled: true, bandwidth_hz: 0.5}\n"
      "allocation: {slew_rate_limit_deg_s: 2}\ncm_offset: {b1_m: 0.2, b2_m: -0.1}\n"
      "dynamics: {initial_modal_rate: 0.002}\n",
      "av1");
}

// What --resume refuses, and that a resume which does not get further leaves the run alone.
TEST(Checkpoint, Refusals) {
  const sail::test::ScratchDir dir;
  // The model is copied so that it can be changed afterwards.
  const fs::path model = dir / "model.h5";
  fs::copy_file(kModel, model);
  const sail::ScenarioConfig c = config(kNone, model.string());
  auto refused = [&](const sail::ScenarioConfig& cfg, const fs::path& runDir) -> std::string {
    try {
      sail::resumeRun(cfg, runDir.string());
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    ADD_FAILURE() << "resume of " << runDir << " was not refused";
    return "";
  };

  // A completed run.
  ASSERT_EQ(run(c, dir / "done").status, sail::RunStatus::Completed);
  EXPECT_THAT(refused(c, dir / "done" / "none"), HasSubstr("completed"));
  // Not a run folder.
  EXPECT_THAT(refused(c, dir / "nothing"), HasSubstr("no summary.json"));

  // An interrupted run without checkpoints.
  const sail::ScenarioConfig off =
      config(kNone, model.string(), {{"output.checkpoint_interval_s", "0"}});
  ASSERT_EQ(run(off, dir / "off", 5).status, sail::RunStatus::Interrupted);
  EXPECT_THAT(refused(off, dir / "off" / "none"), HasSubstr("no checkpoint.json"));

  // An interrupted run with a checkpoint, resumed with another scenario or another model.
  ASSERT_EQ(run(c, dir / "part", 5).status, sail::RunStatus::Interrupted);
  const fs::path runDir = dir / "part" / "none";
  const auto before = snapshot(runDir);
  const std::string other = refused(config(kNone, model.string(), {{"gains.k", "4"}}), runDir);
  EXPECT_THAT(other, HasSubstr("another scenario"));
  EXPECT_THAT(other, HasSubstr("checkpoint.json"));

  // A resume interrupted at its own start gets no further: the run stays as it was.
  const sail::Checkpoint ck = sail::readCheckpoint((runDir / sail::kCheckpointFile).string());
  const sail::RunSummary again = resume(c, runDir, ck.state.time);
  EXPECT_EQ(again.status, sail::RunStatus::Interrupted);
  EXPECT_EQ(snapshot(runDir), before);

  {  // The model file changed since.
    std::ofstream out(model, std::ios::app | std::ios::binary);
    out << "changed";
  }
  const std::string changed = refused(c, runDir);
  EXPECT_THAT(changed, HasSubstr("another model file"));
  EXPECT_THAT(changed, HasSubstr(model.string()));
  EXPECT_EQ(snapshot(runDir), before);  // refusals write nothing
}

namespace {

// \p text with one hex digit of the first mantissa in state.u changed (a bit of the angular
// velocity at the restart point): still JSON, still a valid hex float, another number.
std::string withOneHexDigitChanged(std::string text) {
  const std::size_t u = text.find("\"u\":");
  EXPECT_NE(u, std::string::npos);
  const std::size_t p = text.find("\"0x1.", u);
  EXPECT_NE(p, std::string::npos);
  char& digit = text[p + 5];
  EXPECT_TRUE(std::isxdigit(static_cast<unsigned char>(digit))) << text.substr(p, 24);
  digit = digit == '3' ? '4' : '3';
  return text;
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const std::size_t p = text.find(from);
  EXPECT_NE(p, std::string::npos) << from;
  if (p != std::string::npos) text.replace(p, from.size(), to);
  return text;
}

}  // namespace

// Issue 27 item 8: one hex digit changed in checkpoint.json used to resume and complete with
// another answer. The checkpoint carries the checksum of its content; a changed one is refused
// (also by sail_run: exit 2), naming the file and both checksums, and the folder stays as it was.
TEST(Checkpoint, DamagedCheckpointIsRefused) {
  const sail::test::ScratchDir dir;
  const sail::ScenarioConfig c = config(kNone);
  ASSERT_EQ(run(c, dir / "part", 10).status, sail::RunStatus::Interrupted);
  const fs::path runDir = dir / "part" / "none", file = runDir / sail::kCheckpointFile;
  const std::string original = readText(file);
  const nlohmann::json j = nlohmann::json::parse(original);
  EXPECT_EQ(j["format_version"], 2);
  EXPECT_EQ(j["scenario"], "ckpt");
  const std::string checksum = j.value("checksum", "");
  EXPECT_THAT(checksum, ::testing::StartsWith("fnv1a64:"));

  // The checksum is of the content, not of the layout: the same document indented otherwise
  // reads the same.
  writeText(dir / "relaid.json", j.dump(4));
  const sail::Checkpoint relaid = sail::readCheckpoint((dir / "relaid.json").string());
  const sail::Checkpoint intact = sail::readCheckpoint(file.string());
  EXPECT_TRUE(intact.verified);
  EXPECT_EQ(relaid.state.u, intact.state.u);

  const fs::path yaml = dir / "ckpt.yaml";
  writeText(yaml, scenarioText(kNone));
  auto expectRefused = [&](const std::string& damaged, const std::string& what) {
    SCOPED_TRACE(what);
    writeText(file, damaged);
    const auto before = snapshot(runDir);
    const std::string m = resumeRefusal(c, runDir);
    EXPECT_THAT(m, HasSubstr(file.string()));
    EXPECT_THAT(m, HasSubstr("key 'checksum': the file records " + checksum +
                             " but its content gives fnv1a64:"));
    EXPECT_THAT(m, HasSubstr("changed or damaged"));
    EXPECT_EQ(snapshot(runDir), before);
    EXPECT_EQ(sailRun(q(yaml) + " --no-render --resume " + q(runDir), dir / "cli.txt"), 2);
    const std::string log = readText(dir / "cli.txt");
    EXPECT_THAT(log, HasSubstr(file.string() + ": key 'checksum'"));
    EXPECT_EQ(snapshot(runDir), before);
  };
  expectRefused(withOneHexDigitChanged(original), "one hex digit of state.u");
  expectRefused(replaced(original, "\"csv_rows\": " + std::to_string(intact.csvRows),
                         "\"csv_rows\": " + std::to_string(intact.csvRows - 1)),
                "csv_rows");
  // Claiming the format without checksum does not get past the check either.
  expectRefused(replaced(original, "\"format_version\": 2", "\"format_version\": 1"),
                "format_version 2 -> 1");
  // A version 2 file without its checksum.
  {
    nlohmann::json k = j;
    k.erase("checksum");
    writeText(file, k.dump(1));
    EXPECT_THAT(resumeRefusal(c, runDir), HasSubstr("key 'checksum': missing"));
  }

  // The intact file resumes and completes.
  writeText(file, original);
  const sail::RunSummary r = resume(c, runDir);
  EXPECT_EQ(r.status, sail::RunStatus::Completed) << r.reason;
}

// Checkpoints written before the checksum existed (format_version 1, no "checksum" and no
// "scenario") still resume bit for bit, with a warning that they cannot be verified.
TEST(Checkpoint, FormatOneCheckpointResumesWithAWarning) {
  const sail::test::ScratchDir dir;
  const sail::ScenarioConfig c = config(kNone);
  ASSERT_EQ(run(c, dir / "full").status, sail::RunStatus::Completed);
  ASSERT_EQ(run(c, dir / "part", kT / 2).status, sail::RunStatus::Interrupted);
  const fs::path runDir = dir / "part" / "none", file = runDir / sail::kCheckpointFile;
  nlohmann::json j = readJson(file);
  j.erase("checksum");
  j.erase("scenario");
  j["format_version"] = 1;
  j["format"] = "sailsim checkpoint (docs/checkpoints.md); doubles are C99 hex floats";
  writeText(file, j.dump(1) + "\n");
  EXPECT_FALSE(sail::readCheckpoint(file.string()).verified);

  ::testing::internal::CaptureStderr();
  const sail::RunSummary r = resume(c, runDir);
  const std::string err = ::testing::internal::GetCapturedStderr();
  ASSERT_EQ(r.status, sail::RunStatus::Completed) << r.reason;
  EXPECT_THAT(err, HasSubstr("warning: " + file.string() +
                             " was written before checkpoints "
                             "carried a checksum"));
  EXPECT_EQ(readText(dir / "full" / "none" / "timeseries.csv"),
            readText(runDir / "timeseries.csv"));
  // Other versions are refused, naming the supported ones.
  j["format_version"] = 7;
  writeText(dir / "v7.json", j.dump(1));
  try {
    sail::readCheckpoint((dir / "v7.json").string());
    ADD_FAILURE() << "version 7 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(),
                HasSubstr("key 'format_version': value 7 is not a supported version (1 or 2)"));
  }
}

// Issue 27 item 9: av1's checkpoint copied into the attitude folder resumed as a "completed"
// attitude run that was av1's. The checkpoint's controller, the folder (its name and its
// summary.json) and the scenario's name must agree; the message names all three.
TEST(Checkpoint, CheckpointOfAnotherRunIsRefused) {
  const sail::test::ScratchDir dir;
  const sail::ScenarioConfig av1 = config("controllers: [av1]\n");
  const sail::ScenarioConfig att = config("controllers: [attitude]\n");
  const fs::path out = dir / "out";
  ASSERT_EQ(run(av1, out, 5).status, sail::RunStatus::Interrupted);
  ASSERT_EQ(run(att, out, 5).status, sail::RunStatus::Interrupted);
  ASSERT_TRUE(fs::exists(out / "av1" / sail::kCheckpointFile));
  const fs::path attDir = out / "attitude";

  // av1's checkpoint in the attitude folder.
  fs::copy_file(out / "av1" / sail::kCheckpointFile, attDir / sail::kCheckpointFile,
                fs::copy_options::overwrite_existing);
  const auto before = snapshot(attDir);
  const std::string m = resumeRefusal(att, attDir);
  EXPECT_THAT(m, HasSubstr((attDir / sail::kCheckpointFile).string()));
  EXPECT_THAT(m, HasSubstr("the checkpoint is of controller 'av1', scenario 'ckpt'"));
  EXPECT_THAT(m,
              HasSubstr("the folder " + attDir.string() +
                        " is the run folder of controller "
                        "'attitude' (its summary.json: controller 'attitude', scenario 'ckpt')"));
  EXPECT_THAT(m, HasSubstr("the scenario file ckpt.yaml is scenario 'ckpt'"));
  EXPECT_THAT(m, HasSubstr((out / "av1").string()));
  EXPECT_EQ(snapshot(attDir), before);
  const fs::path yaml = dir / "ckpt.yaml";
  writeText(yaml, scenarioText("controllers: [attitude]\n"));
  EXPECT_EQ(sailRun(q(yaml) + " --no-render --resume " + q(attDir), dir / "cli.txt"), 2);
  EXPECT_THAT(readText(dir / "cli.txt"), HasSubstr("the checkpoint is of controller 'av1'"));
  EXPECT_EQ(snapshot(attDir), before);

  // The whole av1 folder copied in place of the attitude one: summary.json and checkpoint say
  // av1, the folder's name says attitude.
  fs::remove_all(attDir);
  fs::copy(out / "av1", attDir, fs::copy_options::recursive);
  const auto copied = snapshot(attDir);
  EXPECT_THAT(resumeRefusal(att, attDir),
              HasSubstr("(its summary.json: controller 'av1', scenario 'ckpt')"));
  EXPECT_EQ(snapshot(attDir), copied);

  // The right folder with a scenario of another name (every other key the same).
  const sail::ScenarioConfig renamed = config("controllers: [av1]\n", kModel, {}, "other");
  const auto av1Before = snapshot(out / "av1");
  const std::string n = resumeRefusal(renamed, out / "av1");
  EXPECT_THAT(n, HasSubstr("the checkpoint is of controller 'av1', scenario 'ckpt'"));
  EXPECT_THAT(n, HasSubstr("is scenario 'other'"));
  EXPECT_EQ(snapshot(out / "av1"), av1Before);
}

// A run with faults on both sides of the checkpoint (a stuck vane and an attitude bias before
// it, a lost vane after it) resumes bit for bit: the vane health is in the State, the injector
// and the sensor faults keep no memory.
TEST(Checkpoint, ResumedRunWithFaultsIsIdentical) {
  checkResumeIsIdentical(
      "controllers: [av1]\nfaults: [{kind: stuck, vane: 2, time_s: 4}, {kind: lost, vane: 3, "
      "time_s: 12}, {kind: attitude_bias, time_s: 5, bias_deg: [0.1, 0, 0]}]\n",
      "av1");
}
