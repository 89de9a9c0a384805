#include "sail/scenario_runner.h"

#include "sail/control.h"
#include "sail/controllers.h"
#include "sail/frame_reporter.h"
#include "sail/flexible_sail.h"
#include "sail/modal_model.h"
#include "sail/run_metrics.h"
#include "sail/run_output.h"
#include "sail/sail_view.h"
#include "sail/simulation.h"
#include "sail/state_history.h"

#include <Simbody.h>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>
#include <stdexcept>

namespace fs = std::filesystem;

namespace sail {
namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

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
  struct sigaction oldInt_ {}, oldTerm_ {};
};

std::uint64_t fnv1a(const std::string& bytes, std::uint64_t h = 1469598103934665603ull) {
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open file");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string findTool(const std::string& name) {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path beside = self.parent_path() / name;
    if (fs::exists(beside)) return beside.string();
    const fs::path bin = self.parent_path().parent_path() / "bin" / name;  // tests/ beside bin/
    if (fs::exists(bin)) return bin.string();
  }
  return name;  // rely on PATH
}

std::vector<std::string> csvHeader() {
  std::vector<std::string> h{"time_s"};
  for (int a = 1; a <= 2; ++a)
    for (int v = 1; v <= 4; ++v) h.push_back("alpha" + std::to_string(a) + "_v" + std::to_string(v) + "_deg");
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
  return h;
}

std::vector<std::string> csvComments(const ScenarioConfig& c, const std::string& controller,
                                     const std::string& modelFile, int modes) {
  return {
      "sailsim scenario '" + c.name + "', controller '" + controller + "', " +
          std::to_string(modes) + " modes, model " + modelFile,
      "frames: B = body (mean axes at the CM), I = inertial; vane angles alpha1, alpha2 per vane",
      "_e columns: elastic part only (modal), in B; cm_vel: rigid CM velocity in B;",
      "omega: angular velocity of B in B; euler: body-fixed x1-x2-x3 angles; att_error: principal",
      "angle of q_e = q_d^-1 q; z_cmd/z_ach: commanded/achieved lateral vane forces (Eq. 5) in K_i;",
      "energies: rigid kinetic, modal kinetic 0.5|eta'|^2, strain 0.5 eta^T W^2 eta",
  };
}

double principalErrorDeg(const Eigen::Vector4d& q_d, const Eigen::Vector4d& q) {
  const Eigen::Vector4d qe = calcErrorQuaternion(q_d, q);
  return 2.0 * std::acos(std::min(1.0, std::abs(qe[0]))) * kRadToDeg;
}

// Samples the run at the output interval: one CSV row and one states.h5 row per sample.
class Recorder : public SimTK::PeriodicEventReporter {
public:
  using Sample = RunSample;

  Recorder(double interval, const FlexibleSail& sail, const Eigen::Vector4d& q_d,
           CsvSeries* csv, StateHistoryWriter* states, std::vector<Sample>* samples,
           double* wallTime)
      : SimTK::PeriodicEventReporter(interval), sail_(sail), q_d_(q_d), csv_(csv),
        states_(states), samples_(samples), wallTime_(wallTime) {}

  void handleEvent(const SimTK::State& s) const override {
    if (checkInterrupt(s.getTime())) throw RunInterrupted(s.getTime());
    const auto start = std::chrono::steady_clock::now();
    record(s);
    *wallTime_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }

  void record(const SimTK::State& s) const {
    sail_.getBody().getMatterSubsystem().getSystem().realize(s, SimTK::Stage::Velocity);
    const SailOutputs o = sail_.calcOutputs(s);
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
    const double err = principalErrorDeg(q_d_, o.q_IB);
    row.push_back(err);
    put(o.ud_b1_B);
    put(o.u_b1_B);
    put(o.ud_s1_B);
    put(o.u_s1_B);
    for (int j = 0; j < 8; ++j) row.push_back(zc[j]);
    static const int lateral[8] = {1, 2, 4, 5, 7, 8, 10, 11};
    for (int j = 0; j < 8; ++j) row.push_back(o.vaneForces_K[lateral[j]]);
    row.insert(row.end(), {o.rigidKinetic, o.modalKinetic, o.modalStrain});
    csv_->append(row);

    Sample smp{s.getTime(), err, o.ud_b1_B.norm(), o.ud_s1_B.norm(),
               o.rigidKinetic + o.modalKinetic + o.modalStrain};
    samples_->push_back(smp);

    if (states_) states_->append(captureStateRecord(sail_, s));
  }

private:
  const FlexibleSail& sail_;
  Eigen::Vector4d q_d_;
  CsvSeries* csv_;
  StateHistoryWriter* states_;
  std::vector<Sample>* samples_;  // owned by the run, outlives the System
  double* wallTime_;              // [s] time spent recording, owned by the run
};

void writeSummary(const RunSummary& r, const ScenarioConfig& c, const std::string& modelFile) {
  nlohmann::json j;
  j["scenario"] = c.name;
  j["controller"] = r.controller;
  j["status"] = toString(r.status);
  if (!r.reason.empty()) j["reason"] = r.reason;
  j["model_file"] = modelFile;
  j["modes"] = r.modes;
  j["sim_time_s"] = r.simTime;
  j["wall_time_s"] = r.wallTime;
  j["sim_seconds_per_wall_second"] = r.wallTime > 0 ? r.simTime / r.wallTime : 0.0;
  j["final_attitude_error_deg"] = r.finalAttitudeErrorDeg;
  j["settling_time_s"] = r.settlingTime;
  j["peak_vane_rate_deg_s"] = r.peakVaneRateDegS;
  j["peak_vane_angle_rate_deg_s"] = r.peakVaneAngleRateDegS;
  j["mean_vane_rate_deg_s"] = r.meanVaneRateDegS;
  j["vane_rate_definition"] =
      "rotation rate of the vane plane between successive commands, acos(|n_k.n_k-1|)/dt "
      "(angle_rate: max |d alpha|/dt, which counts seam re-parameterisations as 180 deg jumps)";
  j["residual_vibration"] = {{"b1_tip_velocity_rms_m_s", r.b1TipVelocityRms},
                             {"s1_velocity_rms_m_s", r.s1VelocityRms},
                             {"window", "last 20 % of the run, elastic velocity magnitude"}};
  if (r.energyDriftMeaningful)
    j["energy_drift_rel"] = r.energyDriftRel;
  else
    j["energy_drift_rel"] = nullptr;
  j["gains"] = {{"k_N_m", c.k}, {"k_prime_N_m_s_rad", c.kPrime}, {"k_v_N_s_m", r.kV}};
  j["control_rate_hz"] = c.controlRateHz;
  j["integrator"] = toString(c.integrator);
  j["accuracy"] = c.accuracy;
  j["target_euler_deg"] = {c.targetEuler[0] * kRadToDeg, c.targetEuler[1] * kRadToDeg,
                           c.targetEuler[2] * kRadToDeg};
  const RunStatistics& st = r.statistics;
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
         "CSV/states.h5 rows during the run, then publishing those files (plots, drawn after "
         "the summary, are in none of them); rendering: frames during the run"}}}};
  writeFileAtomically(r.outDir + "/summary.json", j.dump(2) + "\n");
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
  const Camera::Mode mode = c.camera == "body"    ? Camera::Mode::FollowBody
                            : c.camera == "track" ? Camera::Mode::TrackBody
                            : c.camera == "fixed" ? Camera::Mode::FixedInGround
                                                  : Camera::Mode::ChaseBody;
  Camera cam = Camera::makeSailView(calcSailSide(sail.getModel()), mode,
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
    l1 << std::fixed << std::setprecision(0) << "t = " << st.getTime() << " s   " << name
       << " / " << controller;
    l2 << std::fixed << std::setprecision(1) << "Euler x1-x2-x3 = (" << o.euler123[0] * kRadToDeg
       << ", " << o.euler123[1] * kRadToDeg << ", " << o.euler123[2] * kRadToDeg << ") deg";
    ov.caption = {l1.str(), l2.str()};
    ov.legend = makeDisplacementLegend(sail, st, MembraneColoring::Smooth);
    ov.triad = makeInertialTriad(sail, st);
    return ov;
  });
  sim.addEventReporter(frames);
}

// The files of one run while it is written.
struct RunFiles {
  std::unique_ptr<CsvSeries> csv;
  std::unique_ptr<StateHistoryWriter> states;
  std::vector<Recorder::Sample> samples;
  double outputWallTime = 0;     // [s] recording rows during the run
  double renderingWallTime = 0;  // [s] frames during the run
};

void addRecorder(Simulation& sim, const std::string& modelFile, const std::string& outDir,
                 const std::string& controller, RunFiles& files) {
  const ScenarioConfig& c = sim.getConfig();
  files.csv = std::make_unique<CsvSeries>(outDir + "/timeseries.csv", csvHeader(),
                                          csvComments(c, controller, modelFile, c.modes));
  if (c.writeStates) {
    StateHistoryInfo info;
    info.modelFile = fs::absolute(modelFile).string();
    info.modes = c.modes;
    info.controller = controller;
    info.scenario = c.name;
    files.states = std::make_unique<StateHistoryWriter>(outDir + "/states.h5", info);
  }
  sim.addEventReporter(new Recorder(c.outputInterval, sim.getSail(), sim.getTargetQuaternion(),
                                    files.csv.get(), files.states.get(), &files.samples,
                                    &files.outputWallTime));
}

// Advances to the scenario's duration in chunks (progress bar, interrupt checks between
// chunks; the Simulation also notices an interrupt inside the integrator loop).
void integrate(Simulation& sim, RunSummary& r, const RunHooks& hooks) {
  const ScenarioConfig& c = sim.getConfig();
  const auto start = std::chrono::steady_clock::now();
  std::unique_ptr<ProgressBar> bar;
  if (!hooks.quiet) bar = std::make_unique<ProgressBar>("  " + r.controller, c.duration);
  const double chunk = std::max(c.outputInterval, std::min(50.0, c.duration / 200.0));
  double t = 0;
  while (t < c.duration - 1e-9) {
    const double next = std::min(c.duration, t + chunk);
    if (sim.advanceTo(next) == RunStatus::Interrupted) {
      r.status = RunStatus::Interrupted;
      r.reason = "signal received at t = " + std::to_string(sim.time()) + " s";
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
  if (sim.isInitialized()) {
    const SimTK::Integrator& integ = sim.getIntegrator();
    st.stepsTaken = integ.getNumStepsTaken();
    st.stepsAttempted = integ.getNumStepsAttempted();
    st.errorTestFailures = integ.getNumErrorTestFailures();
    st.realizations = integ.getNumRealizations();
  }
  st.eventsHandled = sim.getSystem().getNumHandleEventCalls();
  const VaneRateStats& vs = sim.getVaneRateStats();
  st.controllerUpdates = vs.updates;
  st.controlWallTime = vs.controlWallTime;
  st.outputWallTime = files.outputWallTime;
  st.renderingWallTime = files.renderingWallTime;
  // The advance included the events; what remains is the integration proper.
  st.integrationWallTime = std::max(0.0, st.integrationWallTime - st.controlWallTime -
                                             st.outputWallTime - st.renderingWallTime);
}

void simulate(const ScenarioConfig& c, const ModalModel& fileModel, const std::string& modelFile,
              const std::string& outDir, const std::string& controller, RunSummary& r,
              RunFiles& files, const RunHooks& hooks) {
  Simulation sim(c, fileModel, controller, modelFile);
  r.modes = c.modes;
  r.kV = sim.getEffectiveKv();
  if (c.frames) addFrameReporter(sim, outDir, &files.renderingWallTime);
  addRecorder(sim, modelFile, outDir, r.controller, files);
  if (hooks.configure) hooks.configure(sim);
  sim.initialize();
  try {
    integrate(sim, r, hooks);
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
}

// Publishes what exists, whatever happened: metrics, the CSV, states.h5, summary.json, plots.
void publishRun(const ScenarioConfig& c, const std::string& modelFile, RunSummary& r,
                RunFiles& files) {
  const auto start = std::chrono::steady_clock::now();
  // Publishing the data files counts as output and belongs to the run's wall time; the
  // summary is written next, the plots after it (outside both).
  auto addOutputTime = [&] {
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    r.statistics.outputWallTime += dt;
    r.wallTime += dt;
  };
  try {
    fillRunMetrics(r, files.samples);
    // An interrupted run stops between two rows; its files end at the last row.
    if (!files.samples.empty())
      r.simTime = r.status == RunStatus::Interrupted ? files.samples.back().t
                                                     : std::max(r.simTime, files.samples.back().t);
    if (files.csv) files.csv->publish();
    if (files.states) files.states->close();
  } catch (const std::exception& e) {
    if (r.status == RunStatus::Completed) r.status = RunStatus::Failed;
    r.reason += std::string(r.reason.empty() ? "" : "; ") + "output: " + e.what();
  }
  addOutputTime();
  writeSummary(r, c, modelFile);
  if (c.plots && files.csv && files.csv->rows() > 1) {
    const std::string& outDir = r.outDir;
    fs::create_directories(outDir + "/plots");
    plotRunFigure(outDir + "/timeseries.csv", outDir + "/plots/figure_" + r.controller + ".png",
                  "Scenario " + c.name + ": controller " + r.controller + " (" +
                      std::to_string(c.modes) + " modes)");
  }
}

}  // namespace

RunSummary runSingle(const ScenarioConfig& c, const ModalModel& fileModel,
                     const std::string& modelFile, const std::string& controller,
                     const std::string& outDir, const RunHooks& hooks) {
  RunSummary r;
  r.controller = hooks.controllerLabel.empty() ? controller : hooks.controllerLabel;
  r.outDir = outDir;
  fs::create_directories(outDir);
  const auto wallStart = std::chrono::steady_clock::now();
  RunFiles files;
  try {
    simulate(c, fileModel, modelFile, outDir, controller, r, files, hooks);
  } catch (const RunInterrupted& e) {
    r.status = RunStatus::Interrupted;
    r.reason = std::string("signal received: ") + e.what();
  } catch (const std::exception& e) {
    r.status = RunStatus::Failed;
    r.reason = e.what();
    if (!hooks.quiet) std::cerr << "  " << r.controller << ": FAILED: " << e.what() << '\n';
  }
  r.wallTime = std::chrono::duration<double>(std::chrono::steady_clock::now() - wallStart).count();
  publishRun(c, modelFile, r, files);
  return r;
}


std::string prepareModelFile(const ScenarioConfig& c) {
  if (!c.modelFile.empty()) return c.modelFile;
  const std::string text = readFile(c.sailFile);
  std::ostringstream opts;
  opts << "--modes " << c.exportModes << " --select " << c.exportSelect;
  // The key covers the sail file, the options and the exporter itself, so a rebuilt
  // fem_export (a changed model) never reuses a stale cached file.
  const std::string tool = findTool("fem_export");
  std::string toolBytes;
  if (fs::exists(tool)) toolBytes = readFile(tool);
  std::ostringstream key;
  key << std::hex << std::setw(16) << std::setfill('0')
      << fnv1a(toolBytes, fnv1a(opts.str(), fnv1a(text)));
  fs::create_directories(c.cacheDir);
  const std::string out = (fs::path(c.cacheDir) / (fs::path(c.sailFile).stem().string() + "-" +
                                                   key.str() + ".h5")).string();
  if (fs::exists(out)) {
    std::cerr << "model: using cached " << out << " (hash of " << c.sailFile << " and '"
              << opts.str() << "')\n";
    return out;
  }
  const std::string cmd = "'" + tool + "' --sail '" + c.sailFile + "' " + opts.str() + " --out '" +
                          out + "'";
  std::cerr << "model: exporting " << c.sailFile << " -> " << out << "\n  $ " << cmd << '\n';
  const int rc = std::system(cmd.c_str());
  if (rc != 0 || !fs::exists(out))
    throw std::runtime_error("model export failed (exit " + std::to_string(rc) + "): " + cmd);
  return out;
}

void plotControllerComparison(const ScenarioConfig& c, const std::vector<RunSummary>& results,
                              const std::string& outDir) {
  if (!c.plots || results.size() < 2) return;
  std::vector<std::string> csvs, labels;
  for (const auto& r : results)
    if (fs::exists(r.outDir + "/timeseries.csv"))
      csvs.push_back(r.outDir + "/timeseries.csv"), labels.push_back(r.controller);
  fs::create_directories(outDir + "/plots");
  if (csvs.size() > 1)
    plotComparisonFigure(csvs, labels, outDir + "/plots/comparison.png",
                         "Scenario " + c.name + ": controllers compared");
}

std::vector<RunSummary> runScenario(const ScenarioConfig& c, const std::string& outDir) {
  SignalGuard guard;
  const std::string modelFile = prepareModelFile(c);
  const ModalModel model = readModalModel(modelFile);
  fs::create_directories(outDir);
  std::vector<RunSummary> results;
  for (const auto& ctrl : c.controllers) {
    if (interruptRequested()) break;
    std::cerr << "run: scenario '" << c.name << "', controller '" << ctrl << "', " << c.modes
              << " modes, " << c.duration << " s\n";
    results.push_back(runSingle(c, model, modelFile, ctrl, (fs::path(outDir) / ctrl).string()));
  }
  plotControllerComparison(c, results, outDir);
  return results;
}

}  // namespace sail
