#include "sail/scenarios/scenario_runner.h"

#include <Simbody.h>
#include <signal.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "actuation_output.h"
#include "sail/common/checksum.h"
#include "sail/common/errors.h"
#include "sail/common/version.h"
#include "sail/controllers/control.h"
#include "sail/controllers/controllers.h"
#include "sail/geometry/constants.h"
#include "sail/modal_model/modal_model.h"
#include "sail/render/frame_reporter.h"
#include "sail/render/sail_view.h"
#include "sail/render/state_history.h"
#include "sail/scenarios/checkpoint.h"
#include "sail/scenarios/heliocentric.h"
#include "sail/scenarios/model_cache.h"
#include "sail/scenarios/model_checks.h"
#include "sail/scenarios/run_folder.h"
#include "sail/scenarios/run_metrics.h"
#include "sail/scenarios/run_output.h"
#include "sail/scenarios/scenario_faults.h"
#include "sail/scenarios/simulation.h"
#include "sail/simbody_sail/flexible_sail.h"

namespace fs = std::filesystem;

namespace sail {
namespace {

extern "C" void onSignal(int) { requestInterrupt(); }

// Installs SIGINT/SIGTERM handlers for its lifetime and restores the previous ones.
class SignalGuard {
 public:
  SignalGuard() {
    struct sigaction sa {};
    sa.sa_handler = onSignal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &oldInt_);
    sigaction(SIGTERM, &sa, &oldTerm_);
  }
  ~SignalGuard() {
    sigaction(SIGINT, &oldInt_, nullptr);
    sigaction(SIGTERM, &oldTerm_, nullptr);
  }
  SignalGuard(const SignalGuard&) = delete;
  SignalGuard& operator=(const SignalGuard&) = delete;

 private:
  struct sigaction oldInt_ {
  }, oldTerm_{};
};

// The orbit columns of a heliocentric run (orbit.*), after the others: distance, the sail
// normal's cone and clock angles, the net SRP force in I and the osculating elements.
const std::vector<std::string>& orbitColumns() {
  static const std::vector<std::string> v{
      "r_AU", "cone_deg", "clock_deg", "thrust_I1_N", "thrust_I2_N", "thrust_I3_N",  "a_AU",
      "e",    "i_deg",    "raan_deg",  "argp_deg",    "nu_deg",      "cmd_error_deg"};
  return v;
}

std::vector<std::string> csvHeader(bool orbit);

std::vector<std::string> csvHeader(const ScenarioConfig& c) { return csvHeader(c.orbit.enabled); }

std::vector<std::string> csvHeader(bool orbit) {
  std::vector<std::string> h{"time_s"};
  for (int a = 1; a <= 2; ++a)
    for (int v = 1; v <= 4; ++v)
      h.push_back("alpha" + std::to_string(a) + "_v" + std::to_string(v) + "_deg");
  auto xyz = [&](const std::string& base, const std::string& unit) {
    for (int i = 1; i <= 3; ++i) h.push_back(base + std::to_string(i) + "_" + unit);
  };
  xyz("hub_vel_e", "m_s");
  xyz("hub_disp_e", "m");
  xyz("cm_vel", "m_s");
  xyz("omega", "deg_s");
  xyz("euler", "deg");
  h.push_back("att_error_deg");
  xyz("b1_vel_e", "m_s");
  xyz("b1_disp_e", "m");
  xyz("s1_vel_e", "m_s");
  xyz("s1_disp_e", "m");
  for (int j = 1; j <= 8; ++j) h.push_back("z_cmd" + std::to_string(j) + "_N");
  for (int j = 1; j <= 8; ++j) h.push_back("z_ach" + std::to_string(j) + "_N");
  h.insert(h.end(), {"E_rigid_J", "E_modal_kinetic_J", "E_strain_J"});
  h.push_back("elastic_energy_J");  // modal kinetic + strain: growth or decay of the vibration
  if (orbit) h.insert(h.end(), orbitColumns().begin(), orbitColumns().end());
  return h;
}

std::vector<std::string> csvComments(const ScenarioConfig& c, const std::string& controller,
                                     const std::string& modelFile, int modes) {
  std::vector<std::string> notes{
      "sailsim scenario '" + c.name + "', controller '" + controller + "', " +
          std::to_string(modes) + " modes, model " + modelFile,
      "frames: B = body (mean axes at the CM), I = inertial; vane angles alpha1, alpha2 per vane",
      "_e columns: elastic part only (modal), in B; cm_vel: rigid CM velocity in B;",
      "omega: angular velocity of B in B; euler: body-fixed x1-x2-x3 angles; att_error: principal",
      "angle of q_e = q_d^-1 q; z_cmd/z_ach: commanded/achieved lateral vane forces (Eq. 5) in "
      "K_i;",
      "energies: rigid kinetic, modal kinetic 0.5|eta'|^2, strain 0.5 eta^T W^2 eta; "
      "elastic_energy_J: modal kinetic + strain",
  };
  if (c.orbit.enabled)
    notes.push_back(
        "orbit (Sun at the origin of I): r_AU distance; cone_deg/clock_deg of the sail normal -b3 "
        "(from the Sun line; clock about it from the orbit normal towards the motion); thrust_I: "
        "net SRP force in I [N]; a_AU, e, i, raan, argp, nu: osculating elements (a < 0, angles 0 "
        "when escaping); cmd_error_deg: angle between the commanded and the actual normal");
  return notes;
}

double principalErrorDeg(const Eigen::Vector4d& q_d, const Eigen::Vector4d& q) {
  const Eigen::Vector4d qe = calcErrorQuaternion(q_d, q);
  return 2.0 * std::acos(std::min(1.0, std::abs(qe[0]))) * kRadToDeg;
}

using Sample = RunSample;  // one sample kept in memory for the summary's metrics

// Checkpoints of one run (checkpoint.h): the last restart point and when the next periodic
// checkpoint is due. Off when interval == 0.
struct CheckpointBook {
  double interval = 0;               // [s] output.checkpoint_interval_s
  double nextTime = 0;               // [s] the next periodic checkpoint is due at this time
  std::optional<Checkpoint> latest;  // the last restart point (samples not yet copied)
  std::optional<SavedState> layout;  // the State's variables, filled once by saveState()
  bool due = false;                  // latest is a periodic checkpoint not yet written
  double writtenTime = -1;           // [s] time of the checkpoint last written (-1: none)
  std::string modelFile, modelChecksum, scenarioChecksum, scenarioName;
  // A resumed run: what it started from (nullptr for a fresh run).
  const Checkpoint* resumedFrom = nullptr;
};

// The files of one run while it is written, and whether a write to them failed.
struct RunFiles {
  std::unique_ptr<CsvSeries> csv;
  std::unique_ptr<StateHistoryWriter> states;
  std::vector<Sample> samples;
  bool statesBroken = false;     // a write to states.h5 failed: never publish it
  double outputWallTime = 0;     // [s] recording rows during the run
  double renderingWallTime = 0;  // [s] frames during the run
  double skipRowsUntil = -std::numeric_limits<double>::infinity();  // [s] rows <= it exist (resume)
  CheckpointBook checkpoints;
};

// " (No space left on device)" when the last failure was the disk's, for messages of
// libraries that do not report errno (HDF5).
std::string diskReason(const std::string& dir, int err) {
  struct statvfs v {};
  const bool full = ::statvfs(dir.c_str(), &v) == 0 && v.f_bavail == 0;
  if (err == ENOSPC || err == EDQUOT || full) return std::string(": ") + std::strerror(ENOSPC);
  if (err == EIO) return std::string(": ") + std::strerror(EIO);
  return "";
}

// Samples the run at the output interval: one CSV row and one states.h5 row per sample.
class Recorder : public SimTK::PeriodicEventReporter {
 public:
  Recorder(double interval, const Simulation& sim, RunFiles* files)
      : SimTK::PeriodicEventReporter(interval),
        sim_(sim),
        sail_(sim.getSail()),
        orbit_(sim.getConfig().orbit.enabled),
        files_(files),
        header_(csvHeader(orbit_)) {}

  void handleEvent(const SimTK::State& s) const override {
    if (checkInterrupt(s.getTime())) throw RunInterrupted(s.getTime());
    // A resumed run starts at its restart point, where the row of that time may exist.
    if (s.getTime() <= files_->skipRowsUntil) return;
    const auto start = std::chrono::steady_clock::now();
    record(s);
    files_->outputWallTime +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }

  void record(const SimTK::State& s) const {
    sail_.getBody().getMatterSubsystem().getSystem().realize(s, SimTK::Stage::Velocity);
    const SailOutputs o = sail_.calcOutputs(s);
    const std::vector<double> row = makeRow(s, o);
    for (size_t i = 0; i < row.size(); ++i)
      if (!std::isfinite(row[i])) {
        std::ostringstream m;
        m << "the state became non-finite at t = " << s.getTime() << " s: " << header_[i] << " is "
          << row[i];
        throw NumericalFailure(m.str());
      }
    files_->csv->append(row);
    files_->samples.push_back({s.getTime(), row[kErrColumn], o.ud_b1_B.norm(), o.ud_s1_B.norm(),
                               o.rigidKinetic + o.modalKinetic + o.modalStrain});
    if (!files_->states) return;
    try {
      errno = 0;
      files_->states->append(captureStateRecord(sail_, s));
    } catch (const std::exception& e) {
      const int err = errno;
      files_->statesBroken = true;
      const std::string path = files_->states->path();
      throw sail::IoError(std::string(e.what()) +
                          diskReason(fs::path(path).parent_path().string(), err));
    }
  }

 private:
  static constexpr size_t kErrColumn = 1 + 8 + 15;  // att_error_deg

  std::vector<double> makeRow(const SimTK::State& s, const SailOutputs& o) const {
    const LateralForces zc = sail_.getCommandedForces(s);
    std::vector<double> row{s.getTime()};
    for (int a = 0; a < 2; ++a)
      for (int v = 0; v < 4; ++v) row.push_back(o.alpha[2 * v + a] * kRadToDeg);
    auto put = [&](const Eigen::Vector3d& x, double scale = 1.0) {
      for (int i = 0; i < 3; ++i) row.push_back(x[i] * scale);
    };
    put(o.ud_hub_B);
    put(o.u_hub_B);
    put(o.v_IB_B);
    put(o.w_IB_B, kRadToDeg);
    put(o.euler123, kRadToDeg);
    const Eigen::Vector4d q_d = sim_.getTargetQuaternion(s);
    row.push_back(principalErrorDeg(q_d, o.q_IB));
    put(o.ud_b1_B);
    put(o.u_b1_B);
    put(o.ud_s1_B);
    put(o.u_s1_B);
    for (int j = 0; j < 8; ++j) row.push_back(zc[j]);
    for (const int col : sail_.getModel()->lateral_columns) row.push_back(o.vaneForces_K[col]);
    row.insert(row.end(), {o.rigidKinetic, o.modalKinetic, o.modalStrain});
    row.push_back(o.modalKinetic + o.modalStrain);  // elastic_energy_J
    if (orbit_) appendOrbitColumns(o, q_d, row);
    return row;
  }

  void appendOrbitColumns(const SailOutputs& o, const Eigen::Vector4d& q_d,
                          std::vector<double>& row) const {
    const double mu = sim_.getConfig().orbit.mu;
    const Eigen::Matrix3d R_IB = calcRotationFromQuaternion(o.q_IB);
    const mission::CartesianState st{o.p_IB_I, R_IB * o.v_IB_B};
    const Eigen::Vector3d n_I = -R_IB.col(2);  // the thrust-side normal of the undeformed sail
    const Eigen::Vector2d cc = coneClockOf(n_I, st);
    const Eigen::Vector3d F_I = R_IB * o.force_B;
    row.insert(row.end(), {st.r.norm() / mission::kAu, cc[0] * kRadToDeg, cc[1] * kRadToDeg, F_I[0],
                           F_I[1], F_I[2]});
    mission::OrbitElements el;
    if (mission::specificEnergy(st, mu) < 0) {
      el = mission::elementsFromState(st, mu);
    } else {  // escaping: a < 0 (hyperbolic) or infinite; the angles are not recorded
      const Eigen::Vector3d h = st.r.cross(st.v);
      el.a = -mu / (2 * mission::specificEnergy(st, mu));
      el.e = (st.v.cross(h) / mu - st.r.normalized()).norm();
      el.i = el.raan = el.argp = el.nu = 0;
    }
    row.insert(row.end(), {el.a / mission::kAu, el.e, el.i * kRadToDeg, el.raan * kRadToDeg,
                           el.argp * kRadToDeg, el.nu * kRadToDeg});
    // The command's own cone angle error: the angle between the commanded and actual normals.
    const Eigen::Vector3d n_d = -calcRotationFromQuaternion(q_d).col(2);
    row.push_back(std::acos(std::clamp(n_d.dot(n_I), -1.0, 1.0)) * kRadToDeg);
  }

  const Simulation& sim_;
  const FlexibleSail& sail_;
  bool orbit_;
  RunFiles* files_;  // owned by the run, outlives the System
  std::vector<std::string> header_;
};

nlohmann::json modeConvergenceJson(const ModeConvergenceSummary& m) {
  return {{"converged", m.converged}, {"not_converged", m.notConverged},
          {"source", m.source},       {"family", m.family},
          {"mesh_levels", m.levels},  {"criterion", m.criterion}};
}

nlohmann::json faultOutcomeJson(const FaultOutcome& f) {
  return {{"fault_time_s", f.faultTime},
          {"final_attitude_error_deg", f.finalErrorDeg},
          {"reaches_target", f.reachesTarget},
          {"target_tolerance_deg", kFaultTargetToleranceDeg},
          {"peak_attitude_error_after_fault_deg", f.peakErrorAfterFaultDeg},
          {"b1_tip_velocity_rms_after_fault_m_s", f.vibrationRmsAfterFault},
          {"b1_tip_velocity_rms_end_m_s", f.vibrationRmsEnd},
          {"damps", f.damps},
          {"definition",
           "W = (t_end - fault_time_s) / 5; rms_after_fault over [fault_time_s, fault_time_s + "
           "W], rms_end over the last W; damps: rms_end < 0.5 rms_after_fault; reaches_target: "
           "final error < target_tolerance_deg"}};
}

void writeSummary(const RunSummary& r, const ScenarioConfig& c, const std::string& modelFile,
                  const std::string& dir) {
  nlohmann::json j;
  j["scenario"] = c.name;
  j["controller"] = r.controller;
  j["status"] = toString(r.status);
  if (!r.reason.empty()) j["reason"] = r.reason;
  j["model_file"] = modelFile;
  if (r.resumes > 0) j["resumes"] = r.resumes;  // continued from a checkpoint this many times
  j["modes"] = r.modes;
  if (r.modeConvergence) j["mode_convergence"] = modeConvergenceJson(*r.modeConvergence);
  j["sim_time_s"] = r.simTime;
  j["wall_time_s"] = r.wallTime;
  j["sim_seconds_per_wall_second"] = r.wallTime > 0 ? r.simTime / r.wallTime : 0.0;
  j["final_attitude_error_deg"] = r.finalAttitudeErrorDeg;
  // null when it never settled (still more than 1 deg off at the end), not the run's length.
  j["settled"] = r.settled;
  j["settling_time_s"] =
      r.settled && std::isfinite(r.settlingTime) ? nlohmann::json(r.settlingTime) : nullptr;
  j["peak_vane_rate_deg_s"] = r.peakVaneRateDegS;
  j["peak_vane_angle_rate_deg_s"] = r.peakVaneAngleRateDegS;
  j["mean_vane_rate_deg_s"] = r.meanVaneRateDegS;
  j["vane_rate_definition"] =
      "rotation rate of the vane plane between successive commands, acos(|n_k.n_k-1|)/dt "
      "(angle_rate: max |d alpha|/dt, which counts seam re-parameterisations as 180 deg jumps)";
  j["residual_vibration"] = {{"b1_tip_velocity_rms_m_s", r.b1TipVelocityRms},
                             {"s1_velocity_rms_m_s", r.s1VelocityRms},
                             {"window", "last 20 % of the run, elastic velocity magnitude"}};
  if (!c.faults.empty()) {
    j["faults"] = faultsJson(c.faults);
    j["fault_handling"] =
        "vane faults act on the physical vane at time_s (FlexibleSail vane health); the "
        "controller knows them from its next update (assumed perfect detection) and reallocates "
        "the torque over the healthy vanes; sensor faults act on the measurements";
    if (r.faultOutcome) j["fault_outcome"] = faultOutcomeJson(*r.faultOutcome);
  }
  if (r.energyDriftMeaningful)
    j["energy_drift_rel"] = r.energyDriftRel;
  else
    j["energy_drift_rel"] = nullptr;
  // Issue 25 items 3, 4: what moving the vanes cost, the pointing and the steady offset.
  if (r.controller != "none") j["actuation"] = actuationJson(r.actuation, c);
  j["pointing_error_deg"] = pointingJson(r.pointing);
  if (c.cmOffset.any()) j["cm_offset"] = cmOffsetJson(c.cmOffset);
  j["gains"] = {{"k_N_m", c.k}, {"k_prime_N_m_s_rad", c.kPrime}, {"k_v_N_s_m", r.kV}};
  j["control_rate_hz"] = c.controlRateHz;
  j["integrator"] = toString(r.integrator);
  j["accuracy"] = c.accuracy;
  j["target_euler_deg"] = {c.targetEuler[0] * kRadToDeg, c.targetEuler[1] * kRadToDeg,
                           c.targetEuler[2] * kRadToDeg};
  const RunStatistics& st = r.statistics;
  j["software"] = {{"version", projectVersion()}, {"git_revision", gitRevision()}};
  j["timeseries"] = {{"file", "timeseries.csv"},
                     {"columns", csvHeader(c).size()},
                     {"notes", csvComments(c, r.controller, modelFile, r.modes)}};
  j["integrator_statistics"] = {
      {"steps_taken", st.stepsTaken},
      {"steps_attempted", st.stepsAttempted},
      {"error_test_failures", st.errorTestFailures},
      {"realizations", st.realizations},
      {"events_handled", st.eventsHandled},
      {"controller_updates", st.controllerUpdates},
      {"wall_time_s",
       {{"integration", st.integrationWallTime},
        {"control", st.controlWallTime},
        {"output", st.outputWallTime},
        {"rendering", st.renderingWallTime},
        {"definition",
         "integration: advancing the State (Simbody's integrator, event machinery, force "
         "evaluations) without the three others; control: the controller's updates; output: "
         "CSV/states.h5 rows, then publishing files, summary and plots; rendering: frames "
         "during the run"}}}};
  writeFileAtomically(dir + "/summary.json", j.dump(2) + "\n");
}

// Frames rendered during the run, with a caption; stops at an interrupt request.
class CaptionedFrames : public FrameReporter {
 public:
  using FrameReporter::FrameReporter;
  void handleEvent(const SimTK::State& s) const override {
    if (checkInterrupt(s.getTime())) throw RunInterrupted(s.getTime());
    const auto start = std::chrono::steady_clock::now();
    FrameReporter::handleEvent(s);
    if (wallTime)
      *wallTime += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  double* wallTime = nullptr;  // [s] time spent rendering, owned by the run
};

void addFrameReporter(Simulation& sim, const std::string& outDir, double* wallTime) {
  const ScenarioConfig& c = sim.getConfig();
  const FlexibleSail& sail = sim.getSail();
  Camera cam = Camera::makeSailView(calcSailSide(sail.getModel()), c.camera,
                                    sim.getBody().getMobilizedBodyIndex());
  cam.setImageSize(c.frameWidth, c.frameHeight);
  // Smooth per-vertex membrane colours, the legend and the inertial triad (render/).
  auto* frames = new CaptionedFrames(sim.getSystem(), c.frameInterval, outDir + "/frames", cam,
                                     makeSailRenderOptions(sail, MembraneColoring::Smooth));
  frames->setExtraFunction([&sail](const SimTK::State& st) {
    return makeSailExtras(sail, st, MembraneColoring::Smooth);
  });
  frames->wallTime = wallTime;
  const std::string name = c.name, controller = sim.getControllerName();
  frames->setOverlayFunction([&sail, controller, name](const SimTK::State& st) {
    Overlay ov;
    const SailOutputs o = sail.calcOutputs(st);
    std::ostringstream l1, l2;
    l1 << std::fixed << std::setprecision(0) << "t = " << st.getTime() << " s   " << name << " / "
       << controller;
    l2 << std::fixed << std::setprecision(1) << "Euler x1-x2-x3 = (" << o.euler123[0] * kRadToDeg
       << ", " << o.euler123[1] * kRadToDeg << ", " << o.euler123[2] * kRadToDeg << ") deg";
    ov.caption = {l1.str(), l2.str()};
    ov.legend = makeDisplacementLegend(sail, st, MembraneColoring::Smooth);
    ov.triad = makeInertialTriad(sail, st);
    return ov;
  });
  sim.addEventReporter(frames);
}

// The data rows a resumed run starts with: the first \p rows rows of \p oldCsv, verbatim.
void copyCsvRows(const std::string& oldCsv, int rows, const std::vector<std::string>& header,
                 CsvSeries& csv) {
  std::ifstream in(oldCsv);
  if (!in) throw sail::InputError(oldCsv + ": cannot open (the checkpoint needs its rows)");
  std::string expected;
  for (size_t i = 0; i < header.size(); ++i) expected += (i ? "," : "") + header[i];
  std::string line;
  bool sawHeader = false;
  int copied = 0;
  while (copied < rows && std::getline(in, line)) {
    if (!line.empty() && line[0] == '#') continue;
    if (!sawHeader) {
      if (line != expected)
        throw sail::InputError(oldCsv + ": the header differs from this version's columns");
      sawHeader = true;
      continue;
    }
    csv.appendLine(line);
    ++copied;
  }
  if (copied < rows)
    throw sail::InputError(oldCsv + ": " + std::to_string(copied) +
                           " data rows, the "
                           "checkpoint needs the first " +
                           std::to_string(rows));
}

void addRecorder(Simulation& sim, const std::string& modelFile, const std::string& outDir,
                 const std::string& controller, RunFiles& files, const std::string& resumeDir) {
  const ScenarioConfig& c = sim.getConfig();
  // No comment lines: a plain pandas.read_csv / Octave csvread reads the file; what they said
  // is in summary.json ("timeseries").
  files.csv = std::make_unique<CsvSeries>(outDir + "/timeseries.csv", csvHeader(c));
  const Checkpoint* ck = files.checkpoints.resumedFrom;
  if (ck) {
    // A published run has timeseries.csv; the staging folder of a killed one the .partial.
    std::string old = resumeDir + "/timeseries.csv";
    if (!fs::exists(old)) old += ".partial";
    copyCsvRows(old, ck->csvRows, csvHeader(c), *files.csv);
  }
  if (c.writeStates) {
    StateHistoryInfo info;
    info.modelFile = fs::absolute(modelFile).string();
    info.modes = c.modes;
    info.controller = controller;
    info.scenario = c.name;
    files.states = std::make_unique<StateHistoryWriter>(outDir + "/states.h5", info);
    if (ck && ck->stateRows > 0) {
      const StateHistory old = readStateHistory(resumeDir + "/states.h5");
      if (old.numRows() < ck->stateRows)
        throw sail::InputError(resumeDir + "/states.h5: " + std::to_string(old.numRows()) +
                               " rows, the checkpoint needs the first " +
                               std::to_string(ck->stateRows));
      for (int i = 0; i < ck->stateRows; ++i) files.states->append(old.row(i));
    }
  }
  if (ck) {
    files.samples = ck->samples;
    if (!ck->samples.empty()) files.skipRowsUntil = ck->samples.back().t;
  }
  sim.addEventReporter(new Recorder(c.outputInterval, sim, &files));
}

// Integrator statistics of this process plus those of the run before its checkpoint.
RunStatistics currentStatistics(const Simulation& sim, const RunFiles& files) {
  RunStatistics st;
  if (const Checkpoint* ck = files.checkpoints.resumedFrom) st = ck->statistics;
  if (sim.isInitialized()) {
    const SimTK::Integrator& integ = sim.getIntegrator();
    st.stepsTaken += integ.getNumStepsTaken();
    st.stepsAttempted += integ.getNumStepsAttempted();
    st.errorTestFailures += integ.getNumErrorTestFailures();
    st.realizations += integ.getNumRealizations();
  }
  st.eventsHandled += sim.getSystem().getNumHandleEventCalls();
  return st;
}

// At a restart point (the State before the controller update at its time): remembers it as
// the latest checkpoint, due for writing when a checkpoint interval has passed.
void onRestartPoint(const Simulation& sim, const SimTK::State& s, RunSummary& r, RunFiles& files,
                    double wallOffset, std::chrono::steady_clock::time_point wallStart) {
  CheckpointBook& b = files.checkpoints;
  Checkpoint ck;
  ck.controller = r.controller;
  ck.scenarioChecksum = b.scenarioChecksum;
  ck.scenarioName = b.scenarioName;
  ck.modelChecksum = b.modelChecksum;
  ck.modelFile = b.modelFile;
  // The State's layout once, then only its values (a copy at every controller update).
  if (!b.layout) b.layout = saveState(s);
  updateSavedState(s, *b.layout);
  ck.state.time = b.layout->time;  // the configuration list is added when written
  ck.state.q = b.layout->q;
  ck.state.u = b.layout->u;
  ck.state.z = b.layout->z;
  ck.state.discrete = b.layout->discrete;
  ck.nextStepSize = sim.getIntegrator().getPredictedNextStepSize();
  ck.csvRows = files.csv ? files.csv->rows() : 0;
  ck.stateRows = files.states ? files.states->numRows() : 0;
  ck.vaneStats = sim.getVaneRateStats();
  ck.statistics = currentStatistics(sim, files);
  ck.statistics.controlWallTime = sim.getVaneRateStats().controlWallTime;
  ck.statistics.outputWallTime = files.outputWallTime;
  ck.statistics.renderingWallTime = files.renderingWallTime;
  ck.wallTime = wallOffset +
                std::chrono::duration<double>(std::chrono::steady_clock::now() - wallStart).count();
  ck.statistics.integrationWallTime = ck.wallTime;  // the whole advance so far (as integrate())
  ck.resumes = r.resumes;
  const double t = s.getTime();
  if (t >= b.nextTime) {
    b.due = true;
    b.nextTime = (std::floor(t / b.interval) + 1) * b.interval;
  }
  ck.nextCheckpointTime = b.nextTime;
  b.latest = std::move(ck);
}

// Writes the latest restart point as <dir>/checkpoint.json (atomically). A failed write
// leaves the previous checkpoint; the run goes on (the message says so).
void writeLatestCheckpoint(RunFiles& files, const std::string& dir) {
  CheckpointBook& b = files.checkpoints;
  b.due = false;
  if (!b.latest || b.latest->state.time == b.writtenTime) return;
  Checkpoint& ck = *b.latest;
  ck.samples.assign(files.samples.begin(), files.samples.begin() + ck.csvRows);
  if (b.layout) ck.state.configuration = b.layout->configuration;
  try {
    // The rows the checkpoint counts are in the files before it exists, so that a run killed
    // later (SIGKILL) can be resumed from its staging folder (the page cache outlives the
    // process; no fsync: a power loss is not covered).
    if (files.csv) files.csv->flush();
    if (files.states) files.states->flush();
    writeCheckpoint(dir + "/" + kCheckpointFile, ck);
    b.writtenTime = ck.state.time;
  } catch (const std::exception& e) {
    std::cerr << "warning: checkpoint at t = " << ck.state.time << " s not written (" << e.what()
              << "); the previous checkpoint stays\n";
  }
  ck.samples.clear();
}

// Advances to the scenario's duration in chunks (progress bar, interrupt checks between
// chunks; the Simulation also notices an interrupt inside the integrator loop).
void integrate(Simulation& sim, RunSummary& r, RunFiles& files, const std::string& dir,
               const RunHooks& hooks) {
  const ScenarioConfig& c = sim.getConfig();
  const auto start = std::chrono::steady_clock::now();
  std::unique_ptr<ProgressBar> bar;
  if (!hooks.quiet) bar = std::make_unique<ProgressBar>("  " + r.controller, c.duration);
  const double chunk = std::max(c.outputInterval, std::min(50.0, c.duration / 200.0));
  double t = sim.time();
  // Chunk ends on a fixed grid k * chunk, also for a run resumed at some t: where a chunk
  // ends matters to the integrator (a chunk end a rounding error before a controller update
  // costs an extra step), so a resumed run must stop where the original did.
  long k = static_cast<long>(std::floor(t / chunk)) + 1;
  while (t < c.duration - 1e-9) {
    const double next = std::min(c.duration, static_cast<double>(k++) * chunk);
    const RunStatus status = sim.advanceTo(next);
    if (files.checkpoints.due) writeLatestCheckpoint(files, dir);
    if (status == RunStatus::Interrupted) {
      r.status = RunStatus::Interrupted;
      r.reason = "signal received at t = " + sail::formatNumber(sim.time()) + " s";
      break;
    }
    t = sim.time();
    if (bar) bar->update(t);
    if (hooks.progress) hooks.progress(t);
  }
  r.simTime = sim.time();
  r.statistics.integrationWallTime =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (r.status == RunStatus::Running) r.status = RunStatus::Completed;
  if (bar) bar->finish(r.simTime, toString(r.status));
}

// Integrator statistics and the wall-time split (integrate() measured the whole advance).
void collectStatistics(const Simulation& sim, const RunFiles& files, RunStatistics& st) {
  const double advance = st.integrationWallTime;
  st = currentStatistics(sim, files);
  const Checkpoint* ck = files.checkpoints.resumedFrom;
  const VaneRateStats& vs = sim.getVaneRateStats();
  st.controllerUpdates = vs.updates;
  st.controlWallTime = vs.controlWallTime;  // restored from the checkpoint, then accumulated
  st.outputWallTime = files.outputWallTime + (ck ? ck->statistics.outputWallTime : 0.0);
  st.renderingWallTime = files.renderingWallTime + (ck ? ck->statistics.renderingWallTime : 0.0);
  // The advance included the events; what remains is the integration proper.
  const double before = ck ? ck->statistics.integrationWallTime : 0.0;
  st.integrationWallTime = std::max(
      0.0, before + advance - st.controlWallTime - st.outputWallTime - st.renderingWallTime);
}

void simulate(const ScenarioConfig& c, const ModalModel& fileModel, const std::string& modelFile,
              const std::string& outDir, const RunController& controller, RunSummary& r,
              RunFiles& files, const RunHooks& hooks, const std::string& resumeDir) {
  Simulation sim(c, fileModel, controller, modelFile);
  r.modes = c.modes;
  r.kV = sim.getEffectiveKv();
  if (c.frames) addFrameReporter(sim, outDir, &files.renderingWallTime);
  addRecorder(sim, modelFile, outDir, r.controller, files, resumeDir);
  if (hooks.configure) hooks.configure(sim);
  const Checkpoint* ck = files.checkpoints.resumedFrom;
  if (c.checkpointInterval > 0) {
    const double wallOffset = ck ? ck->wallTime : 0.0;
    const auto wallStart = std::chrono::steady_clock::now();
    sim.setRestartPointListener(
        [&sim, &r, &files, wallOffset, wallStart](const SimTK::State& s) {
          onRestartPoint(sim, s, r, files, wallOffset, wallStart);
        },
        c.checkpointInterval);
  }
  if (ck) {
    const std::string source = resumeDir + "/" + kCheckpointFile;
    sim.initializeFrom([&](SimTK::State& s) { restoreState(ck->state, s, source); },
                       ck->nextStepSize, ck->vaneStats);
    files.checkpoints.writtenTime = ck->state.time;  // not written again at that time
  } else {
    sim.initialize();
  }
  r.integrator = sim.getIntegratorType();  // after hooks.configure, which may add a handler
  try {
    integrate(sim, r, files, outDir, hooks);
  } catch (...) {
    collectStatistics(sim, files, r.statistics);
    throw;
  }
  collectStatistics(sim, files, r.statistics);
  r.energyDriftMeaningful = sim.isUnforced() && !hooks.configure;
  const VaneRateStats& vs = sim.getVaneRateStats();
  r.peakVaneRateDegS = vs.peakPlaneRate * kRadToDeg;
  r.peakVaneAngleRateDegS = vs.peakAngleRate * kRadToDeg;
  if (vs.updates > 1) r.meanVaneRateDegS = vs.sumPlaneRate / (vs.updates - 1) * kRadToDeg;
  r.actuation = vs.actuation;
}

// Closes the outputs: a file whose writes all succeeded is kept; a file with a failed write
// (full disk, I/O error) is removed, so no torn row or unwritten rows are ever published.
void closeOutputs(RunSummary& r, RunFiles& files, const std::string& dir) {
  auto fail = [&](const std::string& what) {
    r.status = RunStatus::Failed;
    if (r.reason.find(what) == std::string::npos)
      r.reason += std::string(r.reason.empty() ? "" : "; ") + what;
  };
  if (files.csv) {
    try {
      if (files.csv->broken())
        files.csv->discard();
      else
        files.csv->publish();
    } catch (const std::exception& e) {
      files.csv->discard();
      fail(std::string("output: ") + e.what());
    }
  }
  if (files.states) {
    std::string error;
    try {
      errno = 0;
      files.states->close();
    } catch (const std::exception& e) {
      error = e.what() + diskReason(dir, errno);
    } catch (...) {
      error = files.states->path() + ": cannot close (HDF5 error)" + diskReason(dir, errno);
    }
    if (!error.empty()) fail("output: " + error);
    if (!error.empty() || files.statesBroken) {
      std::error_code ec;
      fs::remove(files.states->path(), ec);
    }
  }
  if (r.status == RunStatus::Failed && files.csv && fs::exists(dir + "/timeseries.csv") &&
      files.statesBroken) {
    // The CSV stays (all its rows are whole); states.h5 was removed: say so.
    r.reason += " (states.h5 removed)";
  }
}

double firstFaultTime(const std::vector<FaultSpec>& faults) {
  double t = HUGE_VAL;
  for (const FaultSpec& f : faults) t = std::min(t, f.time);
  return t;
}

std::vector<double> faultTimes(const std::vector<FaultSpec>& faults) {
  std::vector<double> t;
  for (const FaultSpec& f : faults) t.push_back(f.time);
  return t;
}

// The figure title's fault part: " | faults (dashed lines): vane 2 stuck at 3000 s; reaches
// target: yes, damps: no".
std::string faultCaption(const ScenarioConfig& c, const RunSummary& r) {
  if (c.faults.empty()) return "";
  std::string s = " | faults (dashed lines):";
  for (const FaultSpec& f : c.faults)
    s += std::string(" ") + (isVaneFault(f.kind) ? "vane " + std::to_string(f.vane) + " " : "") +
         faultKinds().name(f.kind) + " at " + formatNumber(f.time) + " s;";
  if (r.faultOutcome)
    s += std::string(" reaches target: ") + (r.faultOutcome->reachesTarget ? "yes" : "no") +
         ", damps: " + (r.faultOutcome->damps ? "yes" : "no");
  return s;
}

// plots/actuation.png of a controlled run (actuation_output.h): a figure that failed makes the
// run failed, as the run figure.
void plotActuation(const ScenarioConfig& c, RunSummary& r, const std::string& dir) {
  if (!c.plots || r.controller == "none" || r.actuation.updates == 0) return;
  std::error_code ec;
  fs::create_directories(dir + "/plots", ec);
  if (ec) return;  // the run figure above reports a folder that cannot be made
  const FigureOutcome fig =
      plotActuationFigure(r.actuation, "Scenario " + c.name + ": actuation, " + r.controller,
                          dir + "/plots/actuation.png");
  if (!fig.failed()) return;
  if (r.status == RunStatus::Completed) r.status = RunStatus::Failed;
  r.reason += std::string(r.reason.empty() ? "" : "; ") +
              "output: plots/actuation.png: " + fig.message.substr(fig.message.rfind(": ") + 2);
}

// Writes metrics, the outputs, summary.json and the plots into \p dir (the staging folder).
// Returns false if summary.json could not be written (then nothing is to be published).
bool finishRun(const ScenarioConfig& c, const std::string& modelFile, RunSummary& r,
               RunFiles& files, const std::string& dir) {
  const auto start = std::chrono::steady_clock::now();
  fillRunMetrics(r, files.samples);
  if (!c.faults.empty()) fillFaultOutcome(r, files.samples, firstFaultTime(c.faults));
  r.pointing = calcPointingStats(files.samples);
  // An interrupted run stops between two rows; its files end at the last row.
  if (!files.samples.empty())
    r.simTime = r.status == RunStatus::Interrupted ? files.samples.back().t
                                                   : std::max(r.simTime, files.samples.back().t);
  closeOutputs(r, files, dir);
  // Closing and publishing the data files counts as output and belongs to the run's wall
  // time; the summary is written next, the plots after it (outside both).
  const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  r.statistics.outputWallTime += dt;
  r.wallTime += dt;
  // The figure before the summary, so that the summary can say it failed: a figure gnuplot
  // could not write whole (a full disk) is a failed output like a CSV write that failed; the
  // data files stay (they are whole), the figure is not published.
  if (c.plots && files.csv && !files.csv->broken() && files.csv->rows() > 1 &&
      fs::exists(dir + "/timeseries.csv")) {
    std::error_code ec;
    fs::create_directories(dir + "/plots", ec);
    const std::string png = dir + "/plots/figure_" + r.controller + ".png";
    const FigureOutcome fig =
        ec ? FigureOutcome{FigureStatus::Failed, png,
                           "figure " + png + " failed: cannot create " + dir +
                               "/plots: " + ec.message()}
           : plotRunFigure(
                 dir + "/timeseries.csv", png,
                 "Scenario " + c.name + ": controller " + r.controller + " (" +
                     std::to_string(c.modes) + " modes)" + faultCaption(c, r),
                 {c.slewRateLimit * kRadToDeg, r.peakVaneRateDegS > 0 ? r.peakVaneRateDegS : -1.0,
                  faultTimes(c.faults)});
    if (fig.failed()) {
      // Named by its published place, not the staging folder's.
      std::string msg = fig.message;
      const std::string stage = dir + "/", published = r.outDir + "/";
      for (std::size_t at; (at = msg.find(stage)) != std::string::npos;)
        msg.replace(at, stage.size(), published);
      if (fs::is_empty(dir + "/plots", ec)) fs::remove(dir + "/plots", ec);
      // An interrupted run stays interrupted (it can be resumed); its reason says it too.
      if (r.status == RunStatus::Completed) r.status = RunStatus::Failed;
      r.reason += std::string(r.reason.empty() ? "" : "; ") + "output: " + msg;
    }
  }
  plotActuation(c, r, dir);
  try {
    writeSummary(r, c, modelFile, dir);
  } catch (const std::exception& e) {
    r.status = RunStatus::Failed;
    r.reason += std::string(r.reason.empty() ? "" : "; ") + "summary: " + e.what();
    return false;
  }
  return true;
}

}  // namespace

namespace {

// One run, fresh (resume == nullptr) or continued from \p resume (the checkpoint of the run in
// \p resumeDir). See runSingle and resumeRun.
RunSummary runOne(const ScenarioConfig& c, const ModalModel& fileModel,
                  const std::string& modelFile, const RunController& controller,
                  const std::string& outDir, const RunHooks& hooks, const Checkpoint* resume,
                  const std::string& resumeDir, bool* published = nullptr) {
  if (published) *published = false;
  RunSummary r;
  r.controller = hooks.controllerLabel.empty() ? toString(controller) : hooks.controllerLabel;
  r.outDir = outDir;
  StagedFolder stage(outDir);
  const auto wallStart = std::chrono::steady_clock::now();
  RunFiles files;
  CheckpointBook& book = files.checkpoints;
  book.interval = c.checkpointInterval;
  book.resumedFrom = resume;
  r.resumes = resume ? resume->resumes + 1 : 0;
  try {
    r.modeConvergence = summarizeModeConvergence(fileModel, c.modes, modelFile);
    if (book.interval > 0) {
      book.nextTime = resume ? resume->nextCheckpointTime : book.interval;
      book.scenarioChecksum = scenarioChecksum(c);
      book.scenarioName = c.name;
      book.modelFile = modelFile;
      book.modelChecksum = resume ? resume->modelChecksum : fileChecksum(modelFile);
    }
    simulate(c, fileModel, modelFile, stage.path(), controller, r, files, hooks, resumeDir);
  } catch (const RunInterrupted& e) {
    r.status = RunStatus::Interrupted;
    r.reason = std::string("signal received: ") + e.what();
  } catch (const std::exception& e) {
    r.status = RunStatus::Failed;
    r.reason = e.what();
  } catch (...) {
    r.status = RunStatus::Failed;
    r.reason = "unknown error (a library threw a non-standard exception)";
  }
  if (book.interval > 0) {
    if (r.status == RunStatus::Interrupted) writeLatestCheckpoint(files, stage.path());
    if (r.status == RunStatus::Completed) {  // nothing to resume: no checkpoint
      std::error_code ec;
      fs::remove(stage.path() + "/" + kCheckpointFile, ec);
    }
  }
  r.wallTime = std::chrono::duration<double>(std::chrono::steady_clock::now() - wallStart).count() +
               (resume ? resume->wallTime : 0.0);
  const bool whole = finishRun(c, modelFile, r, files, stage.path());
  if (r.status == RunStatus::Failed && !hooks.quiet)
    std::cerr << "  " << r.controller << ": FAILED: " << r.reason << '\n';
  // A resume replaces the interrupted run only by a better one: completed, or interrupted
  // again at a later checkpoint. Otherwise the interrupted run stays as it was.
  const bool progressed =
      !resume || r.status == RunStatus::Completed ||
      (r.status == RunStatus::Interrupted && book.writtenTime > resume->state.time);
  if (!whole || !progressed) {
    stage.discard();
    if (!whole)
      std::cerr << "error: nothing published in " << outDir << " (" << r.reason << ")\n";
    else
      std::cerr << "error: the resumed run " << toString(r.status) << " before its next "
                << "checkpoint (" << r.reason << "); " << outDir << " is unchanged\n";
    return r;
  }
  try {
    stage.publish();
    if (published) *published = true;
  } catch (const std::exception& e) {
    r.status = RunStatus::Failed;
    r.reason += std::string(r.reason.empty() ? "" : "; ") + e.what();
    std::cerr << "error: " << e.what() << '\n';
  }
  return r;
}

}  // namespace

std::optional<ModeConvergenceSummary> summarizeModeConvergence(const ModalModel& model, int modes,
                                                               const std::string& modelFile) {
  if (!model->convergence) return std::nullopt;
  const ModeConvergence& v = *model->convergence;
  ModeConvergenceSummary s;
  for (int k = 0; k < std::min(modes, model.numModes()); ++k)
    (v.converged[k] ? s.converged : s.notConverged).push_back(k + 1);
  s.family = v.family;
  s.levels.assign(v.mesh_parameter.data(), v.mesh_parameter.data() + v.mesh_parameter.size());
  s.criterion = v.criterion;
  std::ostringstream levels;
  for (size_t i = 0; i < s.levels.size(); ++i) levels << (i ? ", " : "") << s.levels[i];
  s.source = modelFile + ": group /convergence (fem_export --convergence, " + v.family +
             " edges, " + std::to_string(v.levels()) + " meshes: " + levels.str() +
             (v.family == "straight" ? " divisions)" : " m element size)");
  return s;
}

// One controller's run: written into a temporary folder beside <out>/<controller> and
// published as a whole (run_folder.h), whatever its status; if even summary.json cannot be
// written, nothing is published and an older result stays untouched.
RunSummary runSingle(const ScenarioConfig& c, const ModalModel& fileModel,
                     const std::string& modelFile, const RunController& controller,
                     const std::string& outDir, const RunHooks& hooks) {
  return runOne(c, fileModel, modelFile, controller, outDir, hooks, nullptr, "");
}

void checkRunnable(const ScenarioConfig& c, const ModalModel& model, const std::string& modelFile) {
  if (c.modes > model.numModes())
    throw sail::InputError(c.sourceFile + ": key 'model.modes' (or --modes): value " +
                           std::to_string(c.modes) + " exceeds the " +
                           std::to_string(model.numModes()) + " modes in " + modelFile +
                           " (valid range [0, " + std::to_string(model.numModes()) + "])");
  checkModelPlausibility(model, c.modes, modelFile);
}

static void interruptAtFromEnvironment() {
  const char* at = std::getenv("SAIL_INTERRUPT_AT_S");
  if (!at || !*at) return;
  char* end = nullptr;
  const double t = std::strtod(at, &end);
  if (end == at || *end != '\0' || !std::isfinite(t))
    throw sail::InputError(std::string("SAIL_INTERRUPT_AT_S='") + at +
                           "': expected a simulated time in seconds");
  requestInterruptAt(t);
}

void removeEmptyPlotsFolder(const std::string& outDir) {
  std::error_code ec;
  const fs::path plots = fs::path(outDir) / "plots";
  if (fs::is_directory(plots, ec) && fs::is_empty(plots, ec)) fs::remove(plots, ec);
}

FigureOutcome plotControllerComparison(const ScenarioConfig& c,
                                       const std::vector<RunSummary>& results,
                                       const std::string& outDir) {
  const std::string png = outDir + "/plots/comparison.png";
  FigureOutcome none{FigureStatus::Skipped, png, ""};
  if (!c.plots || results.size() < 2) return none;
  std::vector<std::string> csvs, labels;
  for (const auto& r : results)
    if (fs::exists(r.outDir + "/timeseries.csv"))
      csvs.push_back(r.outDir + "/timeseries.csv"), labels.push_back(r.controller);
  if (csvs.size() < 2) return none;
  std::error_code ec;
  fs::create_directories(outDir + "/plots", ec);
  if (ec) {
    return FigureOutcome{
        FigureStatus::Failed, png,
        "figure " + png + " failed: cannot create " + outDir + "/plots: " + ec.message()};
  }
  FigureOutcome fig =
      plotComparisonFigure(csvs, labels, png, "Scenario " + c.name + ": controllers compared");
  removeEmptyPlotsFolder(outDir);  // a figure that failed leaves no empty plots/
  return fig;
}

void removeJobOutputs(const std::string& outDir) {
  // Outputs that derive from all the runs of <out>: once a run is redone they show other runs
  // than the folders beside them (a rerun with other gains, interrupted, used to leave the old
  // comparison video beside the new runs).
  std::error_code ec;
  std::vector<std::string> removed;
  for (const fs::path& p :
       {fs::path(outDir) / "comparison", fs::path(outDir) / "plots" / "comparison.png"})
    if (fs::exists(p, ec) && fs::remove_all(p, ec) > 0 && !ec) removed.push_back(p.string());
  removeEmptyPlotsFolder(outDir);
  if (!removed.empty()) {
    std::cerr << "run: removed the outputs of the earlier runs that the new runs replace:";
    for (const std::string& r : removed) std::cerr << ' ' << r;
    std::cerr << '\n';
  }
}

std::vector<RunSummary> runScenario(const ScenarioConfig& c, const std::string& outDir,
                                    std::vector<std::string>* failedOutputs) {
  SignalGuard guard;
  interruptAtFromEnvironment();
  const std::string modelFile = prepareModelFile(c);
  const ModalModel model = readModalModel(modelFile);
  checkRunnable(c, model, modelFile);
  std::optional<OutputFolderLock> lock;
  if (!outputLockInherited(outDir)) lock.emplace(outDir);  // a parallel parent holds it otherwise
  if (!interruptRequested()) removeJobOutputs(outDir);
  std::vector<RunSummary> results;
  for (const RunController& ctrl : c.controllers) {
    if (interruptRequested()) break;
    const std::string name = toString(ctrl);
    std::cerr << "run: scenario '" << c.name << "', controller '" << name << "', " << c.modes
              << " modes, " << c.duration << " s\n";
    results.push_back(runSingle(c, model, modelFile, ctrl, (fs::path(outDir) / name).string()));
  }
  const FigureOutcome fig = plotControllerComparison(c, results, outDir);
  if (fig.failed()) {
    if (failedOutputs)
      failedOutputs->push_back(fig.message);
    else
      std::cerr << "plots: " << fig.message << '\n';
  }
  return results;
}

namespace {

nlohmann::json readSummary(const std::string& runDir) {
  const std::string path = runDir + "/summary.json";
  std::ifstream in(path);
  if (!in)
    throw sail::InputError("--resume " + runDir +
                           ": not a run folder (no summary.json; give "
                           "<out>/<controller> of an interrupted sail_run)");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw sail::InputError(path + ": not valid JSON (" + std::string(e.what()) + ")");
  }
}

}  // namespace

namespace {

// The staging folder of a run into <parent>/<name> that was killed (SIGKILL, a crashed node)
// after writing a checkpoint: ".<name>.tmp-<pid>" of a process that no longer exists, renamed
// to ".<name>.killed-<pid>" so that the next run's clean-up (StagedFolder) keeps it; or such a
// folder from an earlier attempt. The newest checkpoint wins. "" when there is none. The caller
// holds the parent's lock, so no live run writes there.
std::string findKilledRun(const fs::path& parent, const std::string& name) {
  const std::string tmp = "." + name + ".tmp-", killed = "." + name + ".killed-";
  std::string best;
  fs::file_time_type bestTime{};
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(parent, ec)) {
    std::string leaf = e.path().filename().string();
    fs::path dir = e.path();
    const bool isTmp = leaf.rfind(tmp, 0) == 0, isKilled = leaf.rfind(killed, 0) == 0;
    if (!isTmp && !isKilled) continue;
    const std::string pid = leaf.substr(isTmp ? tmp.size() : killed.size());
    if (pid.empty() || pid.find_first_not_of("0123456789") != std::string::npos) continue;
    if (!fs::exists(dir / kCheckpointFile)) continue;
    if (isTmp) {
      if (::kill(static_cast<pid_t>(std::stol(pid)), 0) == 0 || errno != ESRCH) continue;  // alive
      const fs::path kept = parent / (killed + pid);
      std::error_code rc;
      fs::rename(dir, kept, rc);
      if (rc) continue;
      dir = kept;
    }
    const auto t = fs::last_write_time(dir / kCheckpointFile, ec);
    if (best.empty() || t > bestTime) best = dir.string(), bestTime = t;
  }
  return best;
}

// The interrupted run's own folder as the resume's source; refuses what cannot be resumed.
void checkResumable(const std::string& runDir) {
  const nlohmann::json summary = readSummary(runDir);
  const std::string status = summary.value("status", "");
  if (status == toString(RunStatus::Completed))
    throw sail::InputError("--resume " + runDir +
                           ": the run completed (summary.json status "
                           "'completed'); there is nothing to resume");
  if (status != toString(RunStatus::Interrupted))
    throw sail::InputError("--resume " + runDir + ": summary.json status is '" + status + "' (" +
                           summary.value("reason", std::string("no reason given")) +
                           "); only an interrupted run can be resumed: run it again");
  if (!fs::exists(runDir + "/" + kCheckpointFile))
    throw sail::InputError("--resume " + runDir + ": no " + kCheckpointFile +
                           " (the run had output.checkpoint_interval_s = 0); run it again");
}

// The run folder's own name: "<out>/<controller>" gives "<controller>" (also when written
// "<out>/<controller>/." or relative to the working directory).
std::string runFolderName(const std::string& runDir) {
  fs::path p = fs::absolute(runDir).lexically_normal();
  if (p.filename().empty()) p = p.parent_path();
  return p.filename().string();
}

std::string quoted(const std::string& s) { return "'" + s + "'"; }

// A checkpoint resumes only the run it was written by: its controller is the run folder's name
// (<out>/<controller>), and its scenario is the scenario given; the folder's summary.json
// (\p summary, when the folder itself is the source) must say the same. A checkpoint copied
// from another controller's folder would otherwise continue that controller's run and publish
// it under this folder's name.
void checkCheckpointBelongs(const Checkpoint& ck, const std::string& ckPath,
                            const ScenarioConfig& c, const std::string& runDir,
                            const nlohmann::json* summary) {
  const std::string folder = runFolderName(runDir);
  auto field = [&](const char* key) -> std::string {
    if (!summary || !summary->contains(key) || !(*summary)[key].is_string()) return "";
    return (*summary)[key].get<std::string>();
  };
  const std::string sumController = field("controller"), sumScenario = field("scenario");
  const bool agree = ck.controller == folder &&
                     (ck.scenarioName.empty() || ck.scenarioName == c.name) &&
                     (sumController.empty() || sumController == folder) &&
                     (sumScenario.empty() || sumScenario == c.name);
  if (agree) return;
  std::string where = "the folder " + runDir + " is the run folder of controller " + quoted(folder);
  if (summary)
    where += " (its summary.json: controller " +
             (sumController.empty() ? std::string("not given") : quoted(sumController)) +
             ", scenario " +
             (sumScenario.empty() ? std::string("not given") : quoted(sumScenario)) + ")";
  const fs::path own = fs::path(runDir).parent_path() / ck.controller;
  throw sail::InputError(
      ckPath +
      ": the checkpoint, its folder and the scenario do not agree: the checkpoint is of "
      "controller " +
      quoted(ck.controller) + ", scenario " +
      (ck.scenarioName.empty() ? std::string("not recorded (format_version 1)")
                               : quoted(ck.scenarioName)) +
      "; " + where + "; the scenario file " + c.sourceFile + " is scenario " + quoted(c.name) +
      ". A checkpoint resumes only in the folder of its own run (" + own.string() +
      ", with its own scenario): put it back there, or run the scenario again without --resume");
}

}  // namespace

namespace {

// What a resume continues from, after every refusal was checked (resumeRun).
struct ResumeSource {
  std::string runDir;  // <out>/<controller>, without trailing '/'
  fs::path parent;
  std::optional<OutputFolderLock> lock;
  std::string killed;  // the staging folder of a killed run, or ""
  std::string source;  // the folder holding the checkpoint
  std::string ckPath;
  Checkpoint ck;
  std::string modelFile;
};

// Takes the lock of the run folder's parent, finds the checkpoint (the folder's or a killed
// run's) and refuses what cannot be resumed (resumeRun); \p modelFile "" is the scenario's.
void findResumeSource(const ScenarioConfig& c, const std::string& runDirIn,
                      const std::string& modelFile, ResumeSource& rs) {
  rs.runDir = runDirIn;
  while (rs.runDir.size() > 1 && rs.runDir.back() == '/') rs.runDir.pop_back();
  const std::string& runDir = rs.runDir;
  rs.parent = fs::path(runDir).has_parent_path() ? fs::path(runDir).parent_path() : fs::path(".");
  if (!fs::is_directory(rs.parent)) readSummary(runDir);  // throws: not a run folder
  // The lock first: a live run's staging folder is then never taken for a killed one's.
  if (!outputLockInherited(rs.parent.string())) rs.lock.emplace(rs.parent.string());
  rs.killed = findKilledRun(rs.parent, fs::path(runDir).filename().string());
  if (rs.killed.empty()) checkResumable(runDir);
  rs.source = rs.killed.empty() ? runDir : rs.killed;
  rs.ckPath = rs.source + "/" + kCheckpointFile;
  rs.ck = readCheckpoint(rs.ckPath);  // refuses a changed or damaged one (checksum)
  const Checkpoint& ck = rs.ck;
  // The folder's summary.json is compared only when the folder itself is the source (a killed
  // run's staging folder continues a run whose summary.json may be an older run's).
  std::optional<nlohmann::json> summary;
  if (rs.killed.empty()) summary = readSummary(runDir);
  checkCheckpointBelongs(ck, rs.ckPath, c, runDir, summary ? &*summary : nullptr);
  const std::string sc = scenarioChecksum(c);
  if (sc != ck.scenarioChecksum)
    throw sail::InputError(
        rs.ckPath + ": written for another scenario (scenario checksum " + ck.scenarioChecksum +
        ", scenario " + c.sourceFile + " gives " + sc +
        "); resume with the scenario file and the --set/--modes/--duration options of the "
        "original run");
  rs.modelFile = modelFile.empty() ? prepareModelFile(c) : modelFile;
  const std::string mc = fileChecksum(rs.modelFile);
  if (mc != ck.modelChecksum)
    throw sail::InputError(rs.ckPath + ": written with another model file (model checksum " +
                           ck.modelChecksum + " of " + ck.modelFile + "; " + rs.modelFile +
                           " now has " + mc + ")");
}

// The controller a checkpoint names, for a resume without hooks: a built-in one.
RunController builtinControllerOf(const ResumeSource& rs) {
  try {
    return parseRunController(rs.ck.controller);
  } catch (const std::exception&) {
    throw sail::InputError(
        rs.ckPath + ": the checkpoint is of controller '" + rs.ck.controller +
        "', which is not a built-in controller (attitude, av1, av2, none): a run with a "
        "controller written in Python resumes from Python with the same controller, "
        "sailsim.run(scenario, controller=..., out=..., resume=True) (docs/python.md)");
  }
}

// Resumes from \p rs (checked) with \p controller and \p hooks.
RunSummary resumeFrom(const ScenarioConfig& c, ResumeSource& rs, const RunController& controller,
                      const RunHooks& hooks, bool* publishedOut) {
  const ModalModel model = readModalModel(rs.modelFile);
  checkRunnable(c, model, rs.modelFile);
  const Checkpoint& ck = rs.ck;
  if (!ck.verified)
    std::cerr << "warning: " << rs.ckPath << " was written before checkpoints carried a "
              << "checksum of their content (format_version " << ck.formatVersion << "): it is "
              << "resumed, but a changed or damaged file cannot be detected; if in doubt, run "
              << "the scenario again without --resume (docs/checkpoints.md)\n";
  if (!hooks.quiet)
    std::cerr << "resume: scenario '" << c.name << "', controller '" << ck.controller
              << "' from t = " << ck.state.time << " s (" << rs.ckPath
              << (rs.killed.empty() ? "" : ", the staging folder of a killed run") << ") to "
              << c.duration << " s\n";
  if (c.integrator == IntegratorType::Cpodes)  // cpodes is never a default
    std::cerr << "note: simulation.integrator cpodes restarts its multistep history: the resumed "
                 "run agrees with an uninterrupted one to the integrator's accuracy, not bit for "
                 "bit (docs/checkpoints.md)\n";
  removeJobOutputs(rs.parent.string());
  bool published = false;
  RunSummary r =
      runOne(c, model, rs.modelFile, controller, rs.runDir, hooks, &ck, rs.source, &published);
  if (published && !rs.killed.empty()) {  // its content now lives in runDir
    std::error_code ec;
    fs::remove_all(rs.killed, ec);
  }
  if (publishedOut) *publishedOut = published;
  return r;
}

}  // namespace

RunSummary resumeRun(const ScenarioConfig& c, const std::string& runDir) {
  ResumeSource rs;
  findResumeSource(c, runDir, "", rs);
  const RunController controller = builtinControllerOf(rs);
  SignalGuard guard;
  interruptAtFromEnvironment();
  return resumeFrom(c, rs, controller, RunHooks{}, nullptr);
}

RunSummary resumeRun(const ScenarioConfig& c, const std::string& runDir,
                     const RunController& controller, const RunHooks& hooks,
                     const std::string& modelFile, bool* published) {
  if (published) *published = false;
  ResumeSource rs;
  findResumeSource(c, runDir, modelFile, rs);
  const std::string name =
      hooks.controllerLabel.empty() ? toString(controller) : hooks.controllerLabel;
  if (rs.ck.controller != name)
    throw sail::InputError(rs.ckPath + ": the checkpoint is of controller '" + rs.ck.controller +
                           "', not of '" + name + "': resume it with its own controller");
  return resumeFrom(c, rs, controller, hooks, published);
}

}  // namespace sail
