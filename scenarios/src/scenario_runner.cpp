#include "sail/scenario_runner.h"

#include "sail/control.h"
#include "sail/controllers.h"
#include "sail/frame_reporter.h"
#include "sail/flexible_sail.h"
#include "sail/modal_model.h"
#include "sail/run_output.h"
#include "sail/sail_view.h"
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

volatile std::sig_atomic_t gInterrupt = 0;
extern "C" void onSignal(int) { gInterrupt = 1; }

// Installs SIGINT/SIGTERM handlers for its lifetime.
class SignalGuard {
public:
  SignalGuard() {
    oldInt_ = std::signal(SIGINT, onSignal);
    oldTerm_ = std::signal(SIGTERM, onSignal);
  }
  ~SignalGuard() {
    std::signal(SIGINT, oldInt_);
    std::signal(SIGTERM, oldTerm_);
  }
private:
  void (*oldInt_)(int);
  void (*oldTerm_)(int);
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

SimTK::Integrator* makeIntegrator(const std::string& name, const SimTK::MultibodySystem& system) {
  if (name == "rk_merson") return new SimTK::RungeKuttaMersonIntegrator(system);
  if (name == "rk3") return new SimTK::RungeKutta3Integrator(system);
  if (name == "rk4") return new SimTK::RungeKuttaFeldbergIntegrator(system);
  if (name == "cpodes") return new SimTK::CPodesIntegrator(system);
  if (name == "verlet") return new SimTK::VerletIntegrator(system);
  throw std::invalid_argument("integrator '" + name + "' is not one of rk_merson, rk3, rk4, cpodes, verlet");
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
  struct Sample {
    double t, errDeg, b1Speed, s1Speed, energy;
  };

  Recorder(double interval, const FlexibleSail& sail, const Eigen::Vector4d& q_d,
           CsvSeries* csv, StateHistoryWriter* states, std::vector<Sample>* samples)
      : SimTK::PeriodicEventReporter(interval), sail_(sail), q_d_(q_d), csv_(csv),
        states_(states), samples_(samples) {}

  void handleEvent(const SimTK::State& s) const override { record(s); }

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
};

// Vane motion statistics over every controller update.
struct VaneRateStats {
  double peakAngleRate = 0;  ///< [rad/s] max |alpha_k - alpha_{k-1}| / dt (parameter rate)
  double peakPlaneRate = 0;  ///< [rad/s] max rotation rate of a vane's plane
  double sumPlaneRate = 0;   ///< [rad/s] sum over updates of the largest vane's plane rate
  long updates = 0;
};

// The controller, plus vane-rate statistics. The angle box has a seam: (+-pi/2, a2) and
// (-+pi/2, -a2) are the same vane plane (normal reversed), so an allocation that crosses it
// jumps by ~180 degrees in alpha1 while the double-sided vane hardly moves. The physical rate
// is therefore measured as the rotation of the vane's plane, acos(|n_k . n_k-1|)/dt; the raw
// parameter rate is kept as well.
class RecordingController : public CollocatedController {
public:
  RecordingController(const FlexibleSail& sail, const ControllerOptions& options,
                      VaneRateStats* stats)
      : CollocatedController(sail, options), stats_(stats), dt_(1.0 / options.rate) {}
  void handleEvent(SimTK::State& state, SimTK::Real accuracy, bool& terminate) const override {
    CollocatedController::handleEvent(state, accuracy, terminate);
    const ControllerUpdate& u = getLastUpdate();
    if (stats_->updates > 0) {
      stats_->peakAngleRate = std::max(stats_->peakAngleRate, u.maxVaneRate);
      double worst = 0;
      for (int v = 0; v < 4; ++v) {
        const Eigen::Vector3d n = calcVaneNormal_K(u.alpha[2 * v], u.alpha[2 * v + 1]);
        const Eigen::Vector3d n0 = calcVaneNormal_K(prev_[2 * v], prev_[2 * v + 1]);
        worst = std::max(worst, std::acos(std::min(1.0, std::abs(n.dot(n0)))) / dt_);
      }
      stats_->peakPlaneRate = std::max(stats_->peakPlaneRate, worst);
      stats_->sumPlaneRate += worst;
    }
    prev_ = u.alpha;
    ++stats_->updates;
  }
private:
  VaneRateStats* stats_;  // owned by the run
  double dt_;             // [s] update period
  mutable VaneAngles prev_ = VaneAngles::Zero();
};

void writeSummary(const RunSummary& r, const ScenarioConfig& c, const std::string& modelFile) {
  nlohmann::json j;
  j["scenario"] = c.name;
  j["controller"] = r.controller;
  j["status"] = r.status;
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
  j["integrator"] = c.integrator;
  j["accuracy"] = c.accuracy;
  j["target_euler_deg"] = {c.targetEuler[0] * kRadToDeg, c.targetEuler[1] * kRadToDeg,
                           c.targetEuler[2] * kRadToDeg};
  writeFileAtomically(r.outDir + "/summary.json", j.dump(2) + "\n");
}

void fillMetrics(RunSummary& r, const std::vector<Recorder::Sample>& samples) {
  if (samples.empty()) return;
  r.finalAttitudeErrorDeg = samples.back().errDeg;
  r.settlingTime = 0;
  for (const auto& s : samples)
    if (s.errDeg > 1.0) r.settlingTime = s.t;
  const double tEnd = samples.back().t;
  const double tStart = samples.front().t + 0.8 * (tEnd - samples.front().t);
  double sb = 0, ss = 0;
  int n = 0;
  for (const auto& s : samples)
    if (s.t >= tStart) sb += s.b1Speed * s.b1Speed, ss += s.s1Speed * s.s1Speed, ++n;
  if (n > 0) r.b1TipVelocityRms = std::sqrt(sb / n), r.s1VelocityRms = std::sqrt(ss / n);
  if (r.energyDriftMeaningful && std::abs(samples.front().energy) > 0)
    r.energyDriftRel = (samples.back().energy - samples.front().energy) / samples.front().energy;
}

RunSummary runOne(const ScenarioConfig& c, const ModalModel& fileModel,
                  const std::string& modelFile, const std::string& controller,
                  const std::string& outDir) {
  RunSummary r;
  r.controller = controller;
  r.outDir = outDir;
  fs::create_directories(outDir);
  const auto wallStart = std::chrono::steady_clock::now();

  std::unique_ptr<CsvSeries> csv;
  std::unique_ptr<StateHistoryWriter> states;
  std::vector<Recorder::Sample> samples;
  VaneRateStats vaneStats;
  try {
    if (c.modes > fileModel.numModes())
      throw std::invalid_argument(c.sourceFile + ": key 'model.modes': value " +
                                  std::to_string(c.modes) + " exceeds the " +
                                  std::to_string(fileModel.numModes()) + " modes in " + modelFile);
    r.modes = c.modes;

    SimTK::MultibodySystem system;
    SimTK::SimbodyMatterSubsystem matter(system);
    SimTK::GeneralForceSubsystem forces(system);
    SimTK::MobilizedBody::Free body = FlexibleSail::makeSailBody(matter.Ground(), fileModel);
    FlexibleSailOptions opt;
    opt.numModes = c.modes;
    opt.sun.pressure = c.pressure;
    opt.sun.s_I = c.sunDirection_I;
    opt.membraneSrp = c.membraneSrp;
    opt.vaneForces = controller != "none" || c.pressure > 0;
    opt.paperLinear = c.paperLinear;
    opt.decorationScale = c.deflectionScale;
    FlexibleSail sail(forces, body, fileModel, opt);

    const Eigen::Vector4d q_d = calcQuaternionFromEuler123(c.targetEuler);
    Gains gains;
    gains.k = c.k;
    gains.kPrime = c.kPrime;
    gains.kV = c.kV;
    r.kV = gains.effectiveKv(fileModel->boom_length);
    if (controller != "none") {
      ControllerOptions co;
      co.type = parseControllerType(controller);
      co.gains = gains;
      co.rate = c.controlRateHz;
      co.q_IB_desired = q_d;
      co.allocation.w1 = c.w1;
      co.allocation.w2 = c.w2;
      co.allocation.slewRateLimit = c.slewRateLimit;
      co.allocation.lagTimeConstant = c.lagTimeConstant;
      co.exactTrajectoryVelocity = !c.estimator;
      co.estimator.cutoffFrequency = c.estimatorCutoffHz;
      system.addEventHandler(new RecordingController(sail, co, &vaneStats));
    }
    if (c.frames) {
      const Camera::Mode mode = c.camera == "body"    ? Camera::Mode::FollowBody
                                : c.camera == "track" ? Camera::Mode::TrackBody
                                : c.camera == "fixed" ? Camera::Mode::FixedInGround
                                                      : Camera::Mode::ChaseBody;
      Camera cam = Camera::makeSailView(calcSailSide(fileModel), mode, body.getMobilizedBodyIndex());
      cam.setImageSize(c.frameWidth, c.frameHeight);
      // Smooth per-vertex membrane colours, the legend and the inertial triad (render/).
      auto* frames = new FrameReporter(system, c.frameInterval, outDir + "/frames", cam,
                                       makeSailRenderOptions(sail, MembraneColoring::Smooth));
      frames->setExtraFunction([&sail](const SimTK::State& st) {
        return makeSailExtras(sail, st, MembraneColoring::Smooth);
      });
      const std::string name = c.name;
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
      system.addEventReporter(frames);
    }

    csv = std::make_unique<CsvSeries>(outDir + "/timeseries.csv", csvHeader(),
                                      csvComments(c, controller, modelFile, c.modes));
    if (c.writeStates) {
      StateHistoryInfo info;
      info.modelFile = fs::absolute(modelFile).string();
      info.modes = c.modes;
      info.controller = controller;
      info.scenario = c.name;
      states = std::make_unique<StateHistoryWriter>(outDir + "/states.h5", info);
    }
    auto* rec = new Recorder(c.outputInterval, sail, q_d, csv.get(), states.get(), &samples);
    system.addEventReporter(rec);

    SimTK::State s = system.realizeTopology();
    const SimTK::Rotation R_IB(SimTK::BodyRotationSequence, c.initialEuler[0], SimTK::XAxis,
                               c.initialEuler[1], SimTK::YAxis, c.initialEuler[2], SimTK::ZAxis);
    body.setQToFitRotation(s, R_IB);
    body.setUToFitAngularVelocity(
        s, R_IB * SimTK::Vec3(c.initialRate_B[0], c.initialRate_B[1], c.initialRate_B[2]));
    if (c.initialModalRate != 0.0 && c.modes > 0)
      sail.setEtaDot(s, Eigen::VectorXd::Constant(c.modes, c.initialModalRate));
    std::unique_ptr<SimTK::Integrator> integ(makeIntegrator(c.integrator, system));
    integ->setAccuracy(c.accuracy);
    SimTK::TimeStepper ts(system, *integ);
    ts.initialize(s);  // the reporters and the controller also fire at t = 0

    ProgressBar bar("  " + controller, c.duration);
    const double chunk = std::max(c.outputInterval, std::min(50.0, c.duration / 200.0));
    double t = 0;
    while (t < c.duration - 1e-9) {
      if (interruptRequested()) {
        r.status = "interrupted";
        r.reason = "signal received at t = " + std::to_string(t) + " s";
        break;
      }
      const double next = std::min(c.duration, t + chunk);
      ts.stepTo(next);
      t = integ->getTime();
      bar.update(t);
    }
    r.simTime = integ->getTime();
    if (r.status == "running") r.status = "completed";
    bar.finish(r.simTime, r.status);
    r.energyDriftMeaningful = controller == "none" && c.pressure == 0.0;
  } catch (const std::exception& e) {
    r.status = "failed";
    r.reason = e.what();
    std::cerr << "  " << controller << ": FAILED: " << e.what() << '\n';
  }
  // Publish what exists, whatever happened.
  try {
    fillMetrics(r, samples);
    r.peakVaneRateDegS = vaneStats.peakPlaneRate * kRadToDeg;
    r.peakVaneAngleRateDegS = vaneStats.peakAngleRate * kRadToDeg;
    if (vaneStats.updates > 1)
      r.meanVaneRateDegS = vaneStats.sumPlaneRate / (vaneStats.updates - 1) * kRadToDeg;
    if (!samples.empty()) r.simTime = std::max(r.simTime, samples.back().t);
    if (csv) csv->publish();
    if (states) states->close();
  } catch (const std::exception& e) {
    if (r.status == "completed") r.status = "failed";
    r.reason += std::string(r.reason.empty() ? "" : "; ") + "output: " + e.what();
  }
  r.wallTime = std::chrono::duration<double>(std::chrono::steady_clock::now() - wallStart).count();
  writeSummary(r, c, modelFile);
  if (c.plots && csv && csv->rows() > 1) {
    fs::create_directories(outDir + "/plots");
    plotRunFigure(outDir + "/timeseries.csv", outDir + "/plots/figure_" + controller + ".png",
                  "Scenario " + c.name + ": controller " + controller + " (" +
                      std::to_string(c.modes) + " modes)");
  }
  return r;
}

}  // namespace

bool interruptRequested() { return gInterrupt != 0; }
void requestInterrupt() { gInterrupt = 1; }
void clearInterrupt() { gInterrupt = 0; }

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
    results.push_back(runOne(c, model, modelFile, ctrl, (fs::path(outDir) / ctrl).string()));
  }
  if (c.plots && results.size() > 1) {
    std::vector<std::string> csvs, labels;
    for (const auto& r : results)
      if (fs::exists(r.outDir + "/timeseries.csv"))
        csvs.push_back(r.outDir + "/timeseries.csv"), labels.push_back(r.controller);
    fs::create_directories(outDir + "/plots");
    if (csvs.size() > 1)
      plotComparisonFigure(csvs, labels, outDir + "/plots/comparison.png",
                           "Scenario " + c.name + ": controllers compared");
  }
  return results;
}

}  // namespace sail
