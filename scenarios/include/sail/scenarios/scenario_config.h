#pragma once
/// \file scenario_config.h
/// Scenario files (YAML): what to simulate and what to write (docs/theory.md section 8).
/// Every key is validated on load; unknown keys are rejected with the nearest valid key as a
/// suggestion; `--set key=value` overrides are applied before validation.

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "sail/common/choices.h"
#include "sail/controllers/control.h"
#include "sail/controllers/faults.h"
#include "sail/controllers/vane_actuation.h"
#include "sail/geometry/camera_mode.h"
#include "sail/geometry/constants.h"

namespace sail {

/// Work bounds checked at validation (issue 10 item 8): rows of timeseries.csv/states.h5 and
/// rendered frames that duration_s / interval_s may imply.
inline constexpr double kMaxOutputRows = 1e8;
inline constexpr double kMaxFrames = 1e4;

/// The integrators a scenario may name (simulation.integrator); one name table. RkFeldberg is
/// Simbody's Runge-Kutta-Feldberg (formerly called `rk4`, still accepted with a deprecation
/// warning for one release).
enum class IntegratorType { RkMerson, Rk3, RkFeldberg, Cpodes, Verlet };
/// "rk_merson", "rk3", "rk_feldberg", "cpodes", "verlet".
const ChoiceTable<IntegratorType>& integratorTypes();
/// integratorTypes().name(type).
const std::string& toString(IntegratorType type);
/// Every valid name, in table order (for messages and docs); the deprecated `rk4` is not listed.
const std::vector<std::string>& integratorNames();
/// The inverse of toString; throws sail::InputError naming the valid names (and the near
/// miss). The deprecated spelling "rk4" gives RkFeldberg and prints a deprecation warning on
/// std::cerr.
IntegratorType parseIntegratorType(const std::string& name);

/// How fem_export picks the modes of a model exported on demand (model.select; fem_export
/// --select): the lowest ones (count) or those of the largest participation.
enum class ExportSelection { Count, Participation };
using ExportSelections = ChoiceTable<ExportSelection>;
/// "count", "participation" (the fem_export --select names).
const ExportSelections& exportSelections();

/// The controller of one run: one of the three laws, or std::nullopt for `none` (no controller
/// handler: the vanes hold their angles, or the caller's own controller moves them). Parsed once,
/// where a name enters (scenario file, CLI, Python); printed back for folders, CSV and JSON.
using RunController = std::optional<ControllerType>;
/// "attitude", "av1", "av2" or "none".
std::string toString(const RunController& controller);
/// Every name a run may take, in table order: controllerTypeNames() then "none".
const std::vector<std::string>& runControllerNames();
/// The inverse of toString; throws sail::InputError naming the valid names.
RunController parseRunController(const std::string& name);

struct ScenarioConfig;
/// The lowest control.rate_hz at which a controlled run defaults to rk3: from 5 Hz up RK3 takes
/// one step per control interval at accuracy 1e-6 on the paper maneuver; at 2 Hz it needs 1.3
/// and at 1 Hz 2.3 steps per interval, slower than RK-Merson (docs/paper_reproduction.md).
inline constexpr double kRk3MinControlRateHz = 5.0;
/// The integrator a run uses: `simulation.integrator` whenever the scenario gives it; otherwise
/// rk3 for a run controlled at control.rate_hz >= kRk3MinControlRateHz (a controller or any
/// other event handler stops the integrator at every update, so each step is at most one
/// control interval and RK3's cheaper step wins at the same accuracy; docs/performance.md,
/// issue 28) and rk_merson for the others (the integrator chooses longer steps, where
/// RK-Merson's higher order pays; docs/scenarios.md).
IntegratorType runIntegrator(const ScenarioConfig& config, bool controlled);
/// The text of simulation.integrator for messages and checksums: its name, or "default".
std::string integratorSetting(const ScenarioConfig& config);

/// A centre-of-mass to centre-of-pressure offset (cm_offset.*, docs/scenarios.md, docs/theory.md
/// section 6 "Steady offset torque"): the steady solar torque the vanes must cancel.
struct CmOffset {
  /// [m] the centre of mass (payload, ballast) displaced in the sail plane, along (b1, b2),
  /// from the sail's own centre of mass (the body origin).
  Eigen::Vector2d inPlane_B{0, 0};
  /// [m] the membranes' centre of pressure displaced along the sail normal b3 (billow).
  double billow = 0;
  bool any() const { return inPlane_B.squaredNorm() > 0 || billow != 0; }
};

/// The attitude command of a heliocentric run (steering.law; docs/mission.md): fixed cone and
/// clock angles, the locally optimal law that raises the orbit's energy fastest for an ideal
/// flat sail, or a table of cone angles over time.
enum class SteeringLawType { Fixed, LocallyOptimal, Table };
/// "fixed", "locally_optimal", "table".
const ChoiceTable<SteeringLawType>& steeringLawTypes();

/// orbit.*: the sail's CM on a heliocentric orbit (docs/mission.md). The Sun sits at the origin
/// of I; its gravity acts on the sail, the Sun vector and the pressure (scaled by (1 AU/r)^2)
/// follow from the position.
struct OrbitConfig {
  bool enabled = false;                           ///< an `orbit` section was given
  double mu = 1.32712440018e20;                   ///< [m^3/s^2] orbit.mu_m3_s2
  Eigen::Vector3d r_I = Eigen::Vector3d::Zero();  ///< [m] initial CM position (Sun at I's origin)
  Eigen::Vector3d v_I = Eigen::Vector3d::Zero();  ///< [m/s] initial CM velocity
};

/// steering.*: the attitude command of a heliocentric run, updated every updateInterval.
struct SteeringConfig {
  bool enabled = false;  ///< a `steering` section was given (needs `orbit`)
  SteeringLawType law = SteeringLawType::Fixed;
  double cone = 0, clock = 0;  ///< [rad] steering.cone_deg, clock_deg (law fixed)
  std::string table;           ///< steering.table: CSV (time_s, cone_deg[, clock_deg]) (law table)
  std::vector<double> tableTime, tableCone, tableClock;  ///< [s], [rad], [rad] read from it
  double updateInterval = 3600.0;                        ///< [s] steering.update_interval_s
  /// The sail starts on the command at t = 0 (true unless attitude.initial_euler_deg is given).
  bool startOnCommand = true;
};

/// A validated scenario. Angles are stored in radians (the file holds degrees).
struct ScenarioConfig {
  std::string name = "scenario";  ///< output sub-folder name
  std::string sourceFile;         ///< scenario file as given ("" for built-in defaults)

  // --- model ---------------------------------------------------------------------------
  std::string modelFile;  ///< a modal model .h5; or
  std::string sailFile;   ///< a sail description exported on demand (cached)
  int exportModes = 100;  ///< modes fem_export computes for the cache
  ExportSelection exportSelect = ExportSelection::Count;  ///< model.select (fem_export --select)
  std::string cacheDir = "cache/models";                  ///< where exported models are kept
  int modes = 100;                                        ///< elastic modes kept in the simulation
  /// Where the model path came from, for messages: "key 'model.sail' = '<as given>' (in
  /// <file>, relative to its folder <dir>)" or "(--set, relative to the working directory)".
  std::string modelOrigin;

  // --- controllers ---------------------------------------------------------------------
  std::vector<RunController> controllers{ControllerType::Attitude, ControllerType::Av1,
                                         ControllerType::Av2};  ///< one run each
  double k = 5.0;                   ///< [N m] proportional gain (Eq. 20)
  double kPrime = 2500.0;           ///< [N m s/rad] attitude-law derivative gain
  double kV = -1.0;                 ///< [N s/m] av-law tip-velocity gain; < 0: k'/(2 L_b^2)
  bool estimator = false;           ///< av2 uses the Eq. 36-38 velocity estimate
  double estimatorCutoffHz = 1e-3;  ///< [Hz] low-pass cut-off of the estimator
  double controlRateHz = 10.0;      ///< [Hz] sample-and-hold rate

  // --- sensors (the controllers' seeded Gaussian noise and constant bias) ----------------
  SensorNoiseOptions sensors;  ///< sensors.*: angles in rad, rates in rad/s, m/s

  // --- allocation ----------------------------------------------------------------------
  double w1 = 0.5, w2 = 0.5;     ///< [-] Eq. 4 weights
  double slewRateLimit = 0.0;    ///< [rad/s] vane slew limit, 0 = none
  double lagTimeConstant = 0.0;  ///< [s] vane first-order lag, 0 = none

  // --- vane actuator and steady disturbance (issue 25 items 3, 4) ------------------------
  VaneActuatorOptions actuator;  ///< vane_actuator.*: enabled false = kinematic vanes
  CmOffset cmOffset;             ///< cm_offset.*

  // --- environment ---------------------------------------------------------------------
  Eigen::Vector3d sunDirection_I{0, 0, 1};  ///< Sun unit vector in I
  double pressure = kSolarPressure1AU;      ///< [Pa] P
  bool membraneSrp = true;                  ///< SRP on the membranes
  bool paperLinear = false;       ///< cancel the gyroscopic torque (docs/theory.md section 7)
  double initialModalRate = 0.0;  ///< [kg^1/2 m/s] initial eta_dot of every mode

  OrbitConfig orbit;        ///< orbit.* (heliocentric runs)
  SteeringConfig steering;  ///< steering.* (the attitude command on the orbit)

  // --- attitude ------------------------------------------------------------------------
  Eigen::Vector3d initialEuler{0, 0, 0};                     ///< [rad] x1-x2-x3 body-fixed
  Eigen::Vector3d targetEuler{kPi / 3, -kPi / 3, -kPi / 4};  ///< [rad]
  Eigen::Vector3d initialRate_B{0, 0, 0};  ///< [rad/s] initial angular velocity in B

  // --- integration ---------------------------------------------------------------------
  double duration = 6000.0;  ///< [s]
  /// simulation.integrator as given; std::nullopt (the key absent): the default of the run,
  /// which depends on whether it is controlled (runIntegrator).
  std::optional<IntegratorType> integrator;
  double accuracy = 1e-6;  ///< [-] integrator relative accuracy

  // --- output --------------------------------------------------------------------------
  double outputInterval = 1.0;  ///< [s] timeseries and states.h5 sample interval
  bool writeStates = true;      ///< states.h5
  bool plots = true;            ///< plots/*.png with gnuplot
  /// [s] checkpoint.json every this much simulated time and at SIGINT/SIGTERM, for
  /// `sail_run --resume` (docs/checkpoints.md); 0 = off.
  double checkpointInterval = 0.0;
  bool frames = false;                       ///< rendered frames/ during the run
  double frameInterval = 100.0;              ///< [s]
  int frameWidth = 1280, frameHeight = 720;  ///< [px]
  double deflectionScale = 1000.0;           ///< [-] exaggeration of elastic displacement in frames
  CameraMode camera = CameraMode::ChaseBody;  ///< frames.camera (cameraModes() names)

  // --- faults (scenario_faults.h, docs/scenarios.md "Faults") ---------------------------
  std::vector<FaultSpec> faults;  ///< `faults:` list in file order; empty: no fault
};

/// One `--set key=value` override; key is a dotted path into the YAML (e.g. gains.k), value
/// is parsed as YAML (so `[av1, av2]` is a list).
using Override = std::pair<std::string, std::string>;

/// Parses "key=value"; throws sail::InputError if there is no '=' or the key is empty.
Override parseOverride(const std::string& text);

/// Loads, overrides and validates a scenario file. Relative paths in the file are resolved
/// against the file's directory, those of an override (`--set`, Python) against the working
/// directory; an override `model.file` replaces the file's `model.sail` (and the reverse), and
/// an override with the value null (or nothing) removes the key. Throws sail::InputError with
/// "<file>: key '<key>': ..." naming the value and the valid range (and a "did you mean" for
/// unknown keys).
ScenarioConfig loadScenario(const std::string& path, const std::vector<Override>& overrides = {});

/// The same from YAML text (for tests and built-in scenarios); \p baseDir resolves relative
/// paths of the text, \p sourceName is used in messages.
ScenarioConfig parseScenario(const std::string& yamlText, const std::string& sourceName,
                             const std::string& baseDir,
                             const std::vector<Override>& overrides = {});

}  // namespace sail
