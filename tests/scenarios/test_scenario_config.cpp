// Scenario file validation: defaults, every rule's message, overrides, path resolution.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "sail/common/errors.h"
#include "sail/common/yaml_checks.h"
#include "sail/geometry/constants.h"
#include "sail/scenarios/scenario_config.h"
#include "sail/scenarios/scenario_faults.h"

using sail::parseScenario;
using ::testing::AllOf;
using ::testing::HasSubstr;

namespace {

const char* kMinimal = "model: {sail: sails/s.yaml}\n";

sail::ScenarioConfig parse(const std::string& text, const std::vector<sail::Override>& ov = {}) {
  return parseScenario(text, "test.yaml", "/base", ov);
}

// Expects parse() to throw std::invalid_argument whose message contains every piece.
void expectError(const std::string& text, const std::vector<std::string>& pieces,
                 const std::vector<sail::Override>& ov = {}) {
  try {
    parse(text, ov);
    ADD_FAILURE() << "no error for:\n" << text;
  } catch (const std::invalid_argument& e) {
    for (const auto& p : pieces) EXPECT_THAT(e.what(), HasSubstr(p)) << "for:\n" << text;
  }
}

}  // namespace

TEST(ScenarioConfig, DefaultsAreThePaperManeuver) {
  const auto c = parse(kMinimal);
  EXPECT_EQ(c.sailFile, "/base/sails/s.yaml");
  EXPECT_EQ(c.controllers, (std::vector<sail::RunController>{sail::ControllerType::Attitude,
                                                             sail::ControllerType::Av1,
                                                             sail::ControllerType::Av2}));
  EXPECT_DOUBLE_EQ(c.k, 5.0);
  EXPECT_DOUBLE_EQ(c.kPrime, 2500.0);
  EXPECT_LT(c.kV, 0.0);  // "auto": k'/(2 L_b^2) once the model is known
  EXPECT_DOUBLE_EQ(c.w1, 0.5);
  EXPECT_DOUBLE_EQ(c.w2, 0.5);
  EXPECT_DOUBLE_EQ(c.pressure, 4.56e-6);
  EXPECT_NEAR(c.targetEuler[0], sail::kPi / 3, 1e-15);
  EXPECT_NEAR(c.targetEuler[1], -sail::kPi / 3, 1e-15);
  EXPECT_NEAR(c.targetEuler[2], -sail::kPi / 4, 1e-15);
  EXPECT_DOUBLE_EQ(c.controlRateHz, 10.0);
  EXPECT_EQ(c.modes, 100);
}

TEST(ScenarioConfig, DegreesInFileRadiansInCode) {
  const auto c =
      parse(std::string(kMinimal) +
            "attitude: {target_euler_deg: [90, 0, -180], initial_rate_deg_s: [1, 0, 0]}\n");
  EXPECT_NEAR(c.targetEuler[0], sail::kPi / 2, 1e-15);
  EXPECT_NEAR(c.targetEuler[2], -sail::kPi, 1e-15);
  EXPECT_NEAR(c.initialRate_B[0], sail::kPi / 180, 1e-15);
}

TEST(ScenarioConfig, UnknownKeysAreRejectedWithASuggestion) {
  expectError(std::string(kMinimal) + "gains: {kp: 3}\n",
              {"test.yaml", "gains.kp", "unknown key", "did you mean 'gains.k'"});
  expectError(std::string(kMinimal) + "simulaton: {duration_s: 3}\n",
              {"'simulaton'", "did you mean 'simulation'"});
}

TEST(ScenarioConfig, OutOfRangeValuesNameKeyValueAndRange) {
  expectError(std::string(kMinimal) + "gains: {k: -5}\n",
              {"test.yaml", "key 'gains.k'", "-5", "valid range (0, 1000000000]", "N m"});
  expectError(std::string(kMinimal) + "simulation: {duration_s: 0}\n",
              {"key 'simulation.duration_s' = 0 [s]", "(0, 100000000]"});
  expectError(std::string(kMinimal) + "allocation: {w1: 1.5}\n",
              {"allocation.w1", "1.5", "[0, 1]"});
  expectError(std::string(kMinimal) + "control: {rate_hz: .nan}\n", {"control.rate_hz", "nan"});
  expectError(std::string(kMinimal) + "frames: {width: 5}\n", {"frames.width", "5", "[16, 8192]"});
  expectError(std::string(kMinimal) + "attitude: {target_euler_deg: [1, 2]}\n",
              {"attitude.target_euler_deg", "list of 3 numbers"});
  expectError(std::string(kMinimal) + "sun: {direction_I: [0, 0, 0]}\n",
              {"sun.direction_I", "zero vector"});
}

TEST(ScenarioConfig, WrongTypesAndChoices) {
  expectError(std::string(kMinimal) + "gains: {k: five}\n", {"gains.k", "'five'", "not a number"});
  expectError("model: {sail: a.yaml, modes: 2.5}\n", {"model.modes", "not an integer"});
  expectError(std::string(kMinimal) + "simulation: {integrator: rk_mersen}\n",
              {"simulation.integrator", "'rk_mersen'", "did you mean 'rk_merson'"});
  expectError(std::string(kMinimal) + "controllers: [attitude, av3]\n",
              {"controllers", "'av3'", "attitude, av1, av2"});
  expectError(std::string(kMinimal) + "output: {plots: maybe}\n",
              {"output.plots", "not a boolean"});
}

TEST(ScenarioConfig, ModelMustBeExactlyOneOfFileOrSail) {
  expectError("name: x\n", {"key 'model'", "exactly one of"});
  expectError("model: {file: a.h5, sail: b.yaml}\n", {"key 'model'", "exactly one of"});
  expectError("model: {sail: b.yaml, export_modes: 10, modes: 20}\n",
              {"model.modes", "20", "exceeds model.export_modes = 10"});
}

// Issue 24: a path in the file is relative to the file's folder, one given as an override
// (--set, Python) to the working directory; model.file replaces the file's model.sail (and
// the reverse); null removes a key; the origin of the path is kept for messages.
TEST(ScenarioConfig, ModelPathsFromTheFileAndFromOverrides) {
  const std::string file = "model: {sail: ../sails/s.yaml, cache_dir: c}\n";
  const auto inFile = parse(file);
  EXPECT_EQ(inFile.sailFile, "/sails/s.yaml");  // baseDir "/base"
  EXPECT_EQ(inFile.cacheDir, "/base/c");
  EXPECT_THAT(inFile.modelOrigin, AllOf(HasSubstr("key 'model.sail' = '../sails/s.yaml'"),
                                        HasSubstr("in test.yaml, relative to its folder /base")));
  const auto set = parse(file, {sail::parseOverride("model.file=exported/m20.h5"),
                                sail::parseOverride("model.cache_dir=here/cache")});
  EXPECT_EQ(set.modelFile, "exported/m20.h5");  // the working directory's, as given
  EXPECT_EQ(set.sailFile, "");                  // replaced by model.file
  EXPECT_EQ(set.cacheDir, "here/cache");
  EXPECT_THAT(set.modelOrigin, AllOf(HasSubstr("key 'model.file' = 'exported/m20.h5'"),
                                     HasSubstr("relative to the working directory")));
  // And the reverse; a later override wins.
  const auto back =
      parse("model: {file: a.h5}\n", {{"model.file", "b.h5"}, {"model.sail", "s.yaml"}});
  EXPECT_EQ(back.sailFile, "s.yaml");
  EXPECT_EQ(back.modelFile, "");
  // null (or nothing) removes the key: then the other one must be given.
  const auto removed = parse("model: {file: a.h5, sail: s.yaml}\n", {{"model.sail", "null"}});
  EXPECT_EQ(removed.modelFile, "/base/a.h5");
  EXPECT_EQ(parse(std::string(kMinimal) + "gains: {k: 7}\n", {{"gains.k", ""}}).k, 5.0);
  expectError(kMinimal, {"key 'model'", "neither is given", "--set model.file=X replaces"},
              {{"model.sail", "~"}});
  // An absolute path stays as it is, from either place.
  EXPECT_EQ(parse("model: {file: /m/a.h5}\n").modelFile, "/m/a.h5");
  EXPECT_EQ(parse(kMinimal, {{"model.sail", "/x/../y/s.yaml"}}).sailFile, "/y/s.yaml");
}

TEST(ScenarioConfig, MalformedYamlIsAClearError) {
  expectError("model: {sail: [unclosed\n", {"test.yaml", "not valid YAML"});
  expectError("- just\n- a list\n", {"test.yaml", "top level must be a mapping"});
}

// Issue 10 item 11: duplicate keys are an error naming both lines (yaml-cpp keeps the first).
TEST(ScenarioConfig, DuplicateKeysNameBothLines) {
  expectError(
      "name: a\nmodel: {sail: s.yaml}\nsimulation:\n  duration_s: 10\n  duration_s: 20\n",
      {"test.yaml", "duplicate key 'simulation.duration_s' at line 5", "first given at line 4"});
  expectError("model: {sail: s.yaml}\nname: a\nname: b\n",
              {"duplicate key 'name' at line 3 (first given at line 2)"});
  expectError("model: {sail: s.yaml, sail: t.yaml}\n",
              {"duplicate key 'model.sail' at line 1 (first given at line 1)"});
  // Keys inside a list of mappings are compared per mapping, not across the list; an alias
  // is not expanded; the same key under two parents is fine.
  EXPECT_NO_THROW(sail::checkYamlDuplicateKeys("l: [{a: 1}, {a: 2}]\n", "x"));
  EXPECT_NO_THROW(sail::checkYamlDuplicateKeys("a: &x {b: 1}\nc: *x\nd: {b: 2}\n", "x"));
  try {
    sail::checkYamlDuplicateKeys("l:\n  - {a: 1}\n  - {b: 1, b: 2}\n", "x.yaml");
    ADD_FAILURE() << "no error";
  } catch (const sail::InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("x.yaml: duplicate key 'l[1].b' at line 3"));
  }
  // A complex key (a mapping as key) used to escape as a yaml-cpp exception (fuzz/ found it).
  expectError("model: {sail: s.yaml}\nsimulation:\n? duration_s: 4000\n",
              {"test.yaml", "keys must be plain names", "got a mapping as a key at line 3"});
  // Invalid YAML is left to the caller's parser.
  EXPECT_NO_THROW(sail::checkYamlDuplicateKeys("a: [1, 2\n", "x"));
}

TEST(ScenarioConfig, OverridesApplyBeforeValidation) {
  const auto c =
      parse(kMinimal,
            {sail::parseOverride("gains.k=4"), sail::parseOverride("controllers=[av2]"),
             sail::parseOverride("simulation.duration_s=12.5"), sail::parseOverride("name=quick")});
  EXPECT_DOUBLE_EQ(c.k, 4.0);
  EXPECT_EQ(c.controllers, std::vector<sail::RunController>{sail::ControllerType::Av2});
  EXPECT_DOUBLE_EQ(c.duration, 12.5);
  EXPECT_EQ(c.name, "quick");
  expectError(kMinimal, {"--set gains.kk", "did you mean 'gains.k'"}, {{"gains.kk", "1"}});
  expectError(kMinimal, {"gains.k", "-1", "valid range"}, {{"gains.k", "-1"}});
  EXPECT_THROW(sail::parseOverride("novalue"), std::invalid_argument);
  EXPECT_THROW(sail::parseOverride("=3"), std::invalid_argument);
}

TEST(ScenarioConfig, MissingFileIsAClearError) {
  try {
    sail::loadScenario("/nonexistent/dir/scenario.yaml");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(),
                AllOf(HasSubstr("/nonexistent/dir/scenario.yaml"), HasSubstr("cannot open")));
  }
}

// Choices are enums parsed once, here (sail/common/choices.h): the names map to the values,
// and a near miss gets "did you mean".
TEST(ScenarioConfig, ChoicesAreEnumsWithDidYouMean) {
  const std::string m = kMinimal;
  EXPECT_EQ(parse(m).camera, sail::CameraMode::ChaseBody);
  EXPECT_EQ(parse(m + "frames: {camera: track}\n").camera, sail::CameraMode::TrackBody);
  EXPECT_EQ(parse(m + "frames: {camera: fixed}\n").camera, sail::CameraMode::FixedInGround);
  EXPECT_EQ(parse(m + "frames: {camera: body}\n").camera, sail::CameraMode::FollowBody);
  EXPECT_EQ(parse("model: {sail: s.yaml, select: participation}\n").exportSelect,
            sail::ExportSelection::Participation);
  expectError(m + "frames: {camera: chace}\n",
              {"test.yaml: key 'frames.camera': 'chace' is not one of chase, track, fixed, body; "
               "did you mean 'chase'?"});
  expectError("model: {sail: s.yaml, select: participaton}\n",
              {"key 'model.select'", "did you mean 'participation'?"});
  // Far from every name: the valid names, no guess.
  try {
    parse(m + "frames: {camera: orbit}\n");
    ADD_FAILURE() << "no exception";
  } catch (const sail::InputError& e) {
    EXPECT_EQ(std::string(e.what()).find("did you mean"), std::string::npos) << e.what();
  }
}

// Issue 10 item 8: work bounds at validation, with the number of rows/frames named.
TEST(ScenarioConfig, OutputRowsAndFramesAreBounded) {
  expectError(
      std::string(kMinimal) + "simulation: {duration_s: 50}\noutput: {interval_s: 1.0e-9}\n",
      {"output.interval_s", "would produce 5e+10 output rows", "limit of 1e+08"});
  expectError(std::string(kMinimal) +
                  "simulation: {duration_s: 100}\nframes: {enabled: true, interval_s: 1.0e-6}\n",
              {"frames.interval_s", "would produce 1e+08 frames", "limit of 10000"});
  // Frames not enabled: their interval is not a bound; and the paper maneuver is far inside.
  EXPECT_NO_THROW(parse(std::string(kMinimal) + "frames: {interval_s: 1.0e-6}\n"));
  EXPECT_NO_THROW(parse(std::string(kMinimal) +
                        "simulation: {duration_s: 6000}\noutput: {interval_s: 0.01}\n"));
}

// Issue 10 item 12: duplicate controllers and a zero gain are refused naming the key.
TEST(ScenarioConfig, DuplicateControllersAndZeroGainAreRefused) {
  expectError(std::string(kMinimal) + "controllers: [av1, av1]\n",
              {"controllers", "'av1' is listed twice"});
  expectError(std::string(kMinimal) + "gains: {k: 0}\n", {"gains.k", "= 0", "(0, 1000000000]"});
}

// output.checkpoint_interval_s (docs/checkpoints.md): 0 or absent = off, else [1, 1e8] s; not
// with frames rendered during the run (those are not resumable).
TEST(ScenarioConfig, CheckpointInterval) {
  EXPECT_EQ(parse(kMinimal).checkpointInterval, 0.0);
  EXPECT_EQ(
      parse(std::string(kMinimal) + "output: {checkpoint_interval_s: 0}\n").checkpointInterval,
      0.0);
  EXPECT_EQ(
      parse(std::string(kMinimal) + "output: {checkpoint_interval_s: 600}\n").checkpointInterval,
      600.0);
  expectError(std::string(kMinimal) + "output: {checkpoint_interval_s: -1}\n",
              {"test.yaml", "output.checkpoint_interval_s", "-1", "[0, 100000000]"});
  expectError(std::string(kMinimal) + "output: {checkpoint_interval_s: 0.5}\n",
              {"output.checkpoint_interval_s", "0.5", "0 (off) or [1, 1e+08] s"});
  expectError(std::string(kMinimal) + "output: {checkpoint_interval_s: often}\n",
              {"output.checkpoint_interval_s", "'often'", "not a number"});
  expectError(
      std::string(kMinimal) + "output: {checkpoint_interval_s: 100}\nframes: {enabled: true}\n",
      {"frames.enabled", "checkpoint_interval_s = 100", "not resumable"});
}

// Issue 14 item 5: controller names come from one table and are parsed once, in the loader,
// into RunController (std::nullopt = "none"); everything after the loader works with the enum.
TEST(ScenarioConfig, ControllerNamesAreParsedOnceFromOneTable) {
  const std::vector<std::string>& names = sail::runControllerNames();
  ASSERT_EQ(names.size(), sail::controllerTypeNames().size() + 1);
  EXPECT_EQ(names.back(), "none");
  std::vector<sail::RunController> parsed;
  for (const std::string& n : names) {
    const sail::RunController rc = sail::parseRunController(n);
    EXPECT_EQ(sail::toString(rc), n);  // prints back as the name it was parsed from
    for (const auto& earlier : parsed) EXPECT_NE(rc, earlier) << n << " parses like another name";
    parsed.push_back(rc);
  }
  EXPECT_FALSE(sail::parseRunController("none").has_value());
  for (const auto& [type, name] : sail::controllerTypeNames()) {
    EXPECT_EQ(sail::parseControllerType(name), type);
    EXPECT_EQ(sail::toString(type), name);
  }
  // The scenario's list, in file order, as enums.
  const sail::ScenarioConfig c =
      parse(std::string(kMinimal) + "controllers: [av2, none, attitude]\n");
  EXPECT_EQ(c.controllers,
            (std::vector<sail::RunController>{sail::ControllerType::Av2, std::nullopt,
                                              sail::ControllerType::Attitude}));
  // A bad name names every valid one, both in a file and at the C++ edge.
  expectError(std::string(kMinimal) + "controllers: pid\n",
              {"controllers", "'pid'", "attitude, av1, av2, none"});
  EXPECT_THROW(sail::parseRunController("pid"), sail::InputError);
  try {
    sail::parseRunController("Av1");
    ADD_FAILURE() << "'Av1' (wrong case) was accepted";
  } catch (const sail::InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("attitude, av1, av2, none"));
  }
  EXPECT_THROW(sail::parseControllerType("none"), sail::InputError);  // not a law
}

// The scenario's name is a folder name: no '/', no control character.
TEST(ScenarioConfig, NameIsAFolderName) {
  expectError(std::string(kMinimal) + "name: a/b\n", {"name", "'a/b'", "without '/'"});
  expectError(std::string(kMinimal) + "name: \"a\\rb\"\n", {"name", "without control characters"});
  expectError(std::string(kMinimal) + "name: \"a\\tb\"\n", {"name", "without control characters"});
  EXPECT_EQ(parse(std::string(kMinimal) + "name: \"my run 2\"\n").name, "my run 2");
}

// simulation.integrator (issue 28): absent, a run controlled at >= 5 Hz gets rk3 and any other
// run rk_merson; a given integrator is honoured either way.
TEST(ScenarioConfig, IntegratorDefaultDependsOnControlAndAGivenOneIsHonoured) {
  const auto d = parse(kMinimal);
  EXPECT_FALSE(d.integrator.has_value());
  EXPECT_EQ(sail::integratorSetting(d), "default");
  EXPECT_EQ(sail::runIntegrator(d, true), sail::IntegratorType::Rk3);
  EXPECT_EQ(sail::runIntegrator(d, false), sail::IntegratorType::RkMerson);
  // Below 5 Hz RK3 would take several steps per interval: controlled runs keep rk_merson.
  const auto slow = parse(std::string(kMinimal) + "control: {rate_hz: 2}\n");
  EXPECT_EQ(sail::runIntegrator(slow, true), sail::IntegratorType::RkMerson);
  const auto five = parse(std::string(kMinimal) + "control: {rate_hz: 5}\n");
  EXPECT_EQ(sail::runIntegrator(five, true), sail::IntegratorType::Rk3);
  for (const std::string name : {"rk_merson", "rk3", "rk_feldberg", "cpodes", "verlet"}) {
    const auto c = parse(std::string(kMinimal) + "simulation: {integrator: " + name + "}\n");
    ASSERT_TRUE(c.integrator.has_value()) << name;
    EXPECT_EQ(sail::toString(*c.integrator), name);
    EXPECT_EQ(sail::integratorSetting(c), name);
    EXPECT_EQ(sail::runIntegrator(c, true), *c.integrator) << name;
    EXPECT_EQ(sail::runIntegrator(c, false), *c.integrator) << name;
  }
  const auto o = parse(kMinimal, {{"simulation.integrator", "rk_merson"}});
  EXPECT_EQ(sail::runIntegrator(o, true), sail::IntegratorType::RkMerson);
  expectError(std::string(kMinimal) + "simulation: {integrator: rk5}\n",
              {"test.yaml", "simulation.integrator", "'rk5'", "rk_merson, rk3, rk_feldberg"});
}

// `rk4` was the name of Simbody's Runge-Kutta-Feldberg integrator: it still works for one
// release, as rk_feldberg, with a warning naming the file, the key and the new name.
TEST(ScenarioConfig, Rk4IsADeprecatedSpellingOfRkFeldberg) {
  ::testing::internal::CaptureStderr();
  const auto c = parse(std::string(kMinimal) + "simulation: {integrator: rk4}\n");
  const std::string err = ::testing::internal::GetCapturedStderr();
  ASSERT_TRUE(c.integrator.has_value());
  EXPECT_EQ(*c.integrator, sail::IntegratorType::RkFeldberg);
  EXPECT_EQ(sail::toString(*c.integrator), "rk_feldberg");
  EXPECT_THAT(err, AllOf(HasSubstr("test.yaml"), HasSubstr("simulation.integrator"),
                         HasSubstr("'rk4' is deprecated"), HasSubstr("'rk_feldberg'")));
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(sail::parseIntegratorType("rk4"), sail::IntegratorType::RkFeldberg);
  EXPECT_THAT(::testing::internal::GetCapturedStderr(), HasSubstr("'rk4' is deprecated"));
  const auto& names = sail::integratorNames();
  EXPECT_EQ(std::find(names.begin(), names.end(), "rk4"), names.end());  // not advertised
}

// faults: (issue 25 item 2): parsed into FaultSpec in radians, echoed; bad specifications name
// the entry, the key, the value and the valid range.
TEST(ScenarioConfig, FaultsAreParsedAndEchoed) {
  const auto c = parse(std::string(kMinimal) +
                       "simulation: {duration_s: 5000}\n"
                       "faults:\n"
                       "  - {vane: 2, kind: stuck, time_s: 3000}\n"
                       "  - {vane: 1, kind: stuck_at, time_s: 0, angles_deg: [30, -90]}\n"
                       "  - {vane: 3, kind: axis_stuck, axis: 2, time_s: 10}\n"
                       "  - {vane: 4, kind: lost, time_s: 4999}\n"
                       "  - {kind: rate_dropout, time_s: 100}\n"
                       "  - {kind: attitude_bias, time_s: 200, bias_deg: [0.1, 0, -0.2]}\n");
  ASSERT_EQ(c.faults.size(), 6u);
  EXPECT_EQ(c.faults[0].kind, sail::FaultKind::Stuck);
  EXPECT_EQ(c.faults[0].vane, 2);
  EXPECT_EQ(c.faults[0].time, 3000.0);
  EXPECT_DOUBLE_EQ(c.faults[1].angles[1], -sail::kPi / 2);
  EXPECT_EQ(c.faults[2].axis, 2);
  EXPECT_EQ(sail::healthOf(c.faults[2]), sail::VaneHealth::Axis2Stuck);
  EXPECT_EQ(c.faults[4].vane, 0);
  EXPECT_DOUBLE_EQ(c.faults[5].bias[2], -0.2 * sail::kDegToRad);
  const nlohmann::json j = sail::faultsJson(c.faults);
  EXPECT_DOUBLE_EQ(j[1]["angles_deg"][0].get<double>(), 30.0);
  EXPECT_EQ(j[5]["kind"], "attitude_bias");
  EXPECT_FALSE(j[4].contains("vane"));
  EXPECT_TRUE(parse(kMinimal).faults.empty());
}

TEST(ScenarioConfig, BadFaultSpecificationsAreClearErrors) {
  const std::string b = std::string(kMinimal) + "simulation: {duration_s: 5000}\nfaults: ";
  expectError(b + "[{vane: 5, kind: stuck, time_s: 3000}]", {"faults[0].vane", "5", "[1, 4]"});
  expectError(b + "[{vane: 0, kind: lost, time_s: 3000}]", {"faults[0].vane", "0", "[1, 4]"});
  expectError(b + "[{vane: 2, kind: stuk, time_s: 3000}]",
              {"faults[0].kind", "'stuk'", "stuck, stuck_at", "did you mean 'stuck'"});
  expectError(b + "[{vane: 2, kind: stuck, time_s: 5000}]",
              {"faults[0].time_s", "5000", "outside the run", "[0, 5000)"});
  expectError(b + "[{vane: 2, kind: stuck, time_s: -1}]", {"faults[0].time_s", "-1"});
  expectError(b + "[{vane: 2, kind: stuck_at, time_s: 1, angles_deg: [30, 95]}]",
              {"faults[0].angles_deg[1]", "95", "[-90, 90]"});
  expectError(b + "[{vane: 2, kind: stuck_at, time_s: 1}]",
              {"faults[0].angles_deg", "missing", "kind, vane, time_s, angles_deg"});
  expectError(b + "[{vane: 2, kind: stuck, time_s: 1}, {vane: 1, time_s: 2}]",
              {"faults[1].kind", "missing"});
  expectError(b + "[{kind: lost, time_s: 1}]", {"faults[0].vane", "missing"});
  expectError(b + "[{vane: 2, kind: lost}]", {"faults[0].time_s", "missing"});
  expectError(b + "[{vane: 2, kind: axis_stuck, time_s: 1, axis: 3}]",
              {"faults[0].axis", "3", "[1, 2]"});
  expectError(b + "[{vane: 2, kind: stuck, time_s: 1, angles_deg: [1, 2]}]",
              {"faults[0].angles_deg", "unknown key for kind stuck"});
  expectError(b + "[{vane: 2, kind: rate_dropout, time_s: 1}]",
              {"faults[0].vane", "unknown key for kind rate_dropout"});
  expectError(b + "[{vane: 2, kind: stuck, time_s: 1}, {vane: 2, kind: lost, time_s: 9}]",
              {"fault 1 (lost)", "vane 2 has a fault already"});
  expectError(b + "[{kind: attitude_bias, time_s: 1, bias_deg: [1, 2]}]",
              {"faults[0].bias_deg", "list of 3"});
  expectError(b + "{vane: 2, kind: stuck, time_s: 1}", {"'faults'", "must be a list"});
  expectError(b + "[3]", {"faults[0]", "must be a mapping"});
}

// Issue 25: the vane actuator and the centre-of-mass offset blocks.
TEST(ScenarioConfig, ActuatorAndOffsetKeys) {
  const sail::ScenarioConfig d = parse(kMinimal);
  EXPECT_FALSE(d.actuator.enabled);  // default: kinematic vanes
  EXPECT_FALSE(d.cmOffset.any());
  const sail::ScenarioConfig c =
      parse(std::string(kMinimal) +
            "vane_actuator: {enabled: true, gear_ratio: 80, bandwidth_hz: 2}\n"
            "cm_offset: {b1_m: 0.1, b2_m: -0.05, billow_m: 0.4}\n");
  EXPECT_TRUE(c.actuator.enabled);
  EXPECT_EQ(c.actuator.gearRatio, 80);
  EXPECT_EQ(c.actuator.bandwidthHz, 2);
  EXPECT_EQ(c.cmOffset.inPlane_B, Eigen::Vector2d(0.1, -0.05));
  EXPECT_EQ(c.cmOffset.billow, 0.4);
  expectError(std::string(kMinimal) + "vane_actuator: {gear_ratio: 0}\n",
              {"test.yaml", "vane_actuator.gear_ratio", "0", "(0, 10000000]"});
  expectError(
      std::string(kMinimal) + "vane_actuator: {bandwith_hz: 1}\n",
      {"vane_actuator.bandwith_hz", "unknown key", "did you mean 'vane_actuator.bandwidth_hz'"});
  expectError(std::string(kMinimal) + "cm_offset: {b2_m: x}\n",
              {"cm_offset.b2_m", "'x'", "not a number"});
  expectError(std::string(kMinimal) + "cm_offset: {in_plane_m: [0.1, 0]}\n",
              {"cm_offset.in_plane_m", "unknown key", "b1_m"});
  expectError(std::string(kMinimal) + "cm_offset: {billow_m: 1000}\n",
              {"cm_offset.billow_m", "1000", "[-100, 100]"});
}
