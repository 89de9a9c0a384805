#pragma once
/// \file controllers.h
/// The paper's collocated controllers as Simbody sample-and-hold event handlers
/// (docs/theory.md section 7): every 1/rate seconds the handler reads the State through
/// FlexibleSail (calcOutputs, getEta, getEtaDot), runs sensors -> law -> allocation
/// (control.h, vane_allocation.h) and writes the vane angles and the commanded forces z into
/// the sail's discrete variables, where they are held until the next update.
///
/// \par Difference equation (one update at t_k = t_0 + k / rate, k = 0, 1, 2, ...)
///   m_k = sensors(x(t_k)) (+ noise),  z_k = law(m_k, U-hat-dot_k),
///   alpha_k = argmin Eq. 4 (z_k, s_B(t_k), warm start alpha_{k-1}) (+ slew limit / lag),
///   alpha_{-1} = the State's initial angles (0: vanes face the Sun). Simbody's TimeStepper
///   fires the k = 0 event at the start time itself; update() runs one by hand.

#include <Simbody.h>

#include <functional>
#include <memory>
#include <vector>

#include "sail/controllers/control.h"
#include "sail/controllers/faults.h"
#include "sail/controllers/vane_allocation.h"
#include "sail/simbody_sail/flexible_sail.h"

namespace sail {

/// Options of a CollocatedController.
struct ControllerOptions {
  ControllerType type = ControllerType::Attitude;              ///< `attitude`, `av1` or `av2`
  Gains gains;                                                 ///< k, k', k_v (control.h)
  Eigen::Vector4d q_IB_desired = Eigen::Vector4d(1, 0, 0, 0);  ///< target attitude (w,x,y,z)
  /// Optional: the target attitude read from the State at every update (e.g. the command of a
  /// steering law on a heliocentric orbit, scenarios/heliocentric.h); replaces q_IB_desired.
  std::function<Eigen::Vector4d(const SimTK::State&)> desiredAttitude;
  double rate = 10.0;  ///< [Hz] update rate (> 0)
  /// Allocation options; pressure and vaneArea are replaced by the sail's (nominal pressure
  /// of FlexibleSailOptions::sun, model vane_area), and demands are scaled by P(t)/P so that a
  /// varying Sun distance is honoured. The allocation assumes the ideal reflector.
  VaneAllocationOptions allocation;
  SensorNoiseOptions noise;  ///< sensor noise and bias (off)
  /// av2 only: true uses the exact trajectory velocity U-hat-dot (the CM velocity); false
  /// uses TrajectoryVelocityEstimator (Eq. 36-38).
  bool exactTrajectoryVelocity = true;
  EstimatorOptions estimator;  ///< cut-off etc. of the estimator
  bool keepLog = false;        ///< keep every update in getLog()
  /// Faults (faults.h). The sensor faults act on the measurements from their time on
  /// (applySensorFaults); the vane faults are not applied here but by a FaultInjector on the
  /// sail (the physical vane), and the controller learns of them from the State's vane health
  /// at every update (assumed known: perfect fault detection and isolation), reallocating
  /// over the healthy vanes (Allocator with AllocationFaults).
  std::vector<FaultSpec> faults;
  /// Throws sail::InputError naming the option, its value and the valid range.
  void validate() const;
};

/// What one controller update did (for outputs and tests).
struct ControllerUpdate {
  double time = 0;                                     ///< [s] time of the update
  Measurements measurements;                           ///< sensor values used (after noise)
  Eigen::Vector3d v_traj_B = Eigen::Vector3d::Zero();  ///< [m/s] U-hat-dot used by av2
  LateralForces zCommanded = LateralForces::Zero();    ///< [N] law output z
  LateralForces zAllocated = LateralForces::Zero();    ///< [N] z after reallocation (faults)
  LateralForces zAchieved = LateralForces::Zero();     ///< [N] allocation's achieved z
  LateralForces residual = LateralForces::Zero();      ///< [N] zCommanded - zAchieved
  VaneAngles alpha = VaneAngles::Zero();               ///< [rad] angles written
  double cost = 0;                                     ///< [N^2] sum of the four Eq. 4 costs
  double maxVaneRate = 0;                              ///< [rad/s] max |alpha_k - alpha_{k-1}| / dt
  int fallbacks = 0;                                   ///< vanes that needed the global fallback
  int closedFormVanes = 0;  ///< vanes allocated in closed form (VaneAllocationOptions::closedForm)
};

/// The controller's memory as it is kept in the Simbody State: one discrete variable holding a
/// SimTK::Vector of kSize numbers (a plain value type, so that a generic checkpoint can store
/// it). Layout (all in I components where a frame applies):
///   [kLastTime]            [s] time of the last update (NaN before the first)
///   [kUpdates]             number of updates so far (an integer, exact in a double)
///   [kLowPass .. +2]       [m/s] estimator low-pass output U1 (av2 with estimator)
///   [kVaneIntegral .. +2]  [m/s] estimator vane-force integral U2
///   [kNetForce .. +2]      [N] net vane force right after the last update
///   [kNoise .. +7]         noise generator (xoshiro256**): four 64-bit words as eight 32-bit
///                          halves (low half first), each an exact integer in a double
/// The allocation's warm start is the previous vane angles, which the State already holds
/// (FlexibleSail's vane-angle discrete variable); the allocator keeps no memory between calls.
struct ControllerMemoryLayout {
  static constexpr int kLastTime = 0, kUpdates = 1, kLowPass = 2, kVaneIntegral = 5, kNetForce = 8,
                       kNoise = 11, kSize = 19;
};

/// Where a controller's updates spent their time (CPU time of the calling thread, so that a
/// loaded machine does not inflate it; reporting data, not State). Recorded only when the
/// environment variable SAIL_CONTROLLER_TIMINGS is 1 (zeros otherwise).
struct ControllerTimings {
  double totalSeconds = 0;       ///< [s] all of update()
  double allocationSeconds = 0;  ///< [s] the vane allocation inside it
};

/// Sample-and-hold collocated controller (Simbody PeriodicEventHandler). Give it to
/// MultibodySystem::addEventHandler (which takes ownership) and keep the raw pointer to read
/// the log. Everything that the next update depends on (last update time, update count,
/// estimator state, previous net vane force, noise generator) lives in a discrete variable of
/// the State (ControllerMemoryLayout), allocated by a force-free element that the constructor
/// adds to the sail's GeneralForceSubsystem; so a run can be continued from a saved State. The
/// handler itself keeps only reporting data (the last update, the optional log, a call count).
class CollocatedController : public SimTK::PeriodicEventHandler {
 public:
  /// \p sail must outlive the handler, and its System must not have been realized yet (the
  /// controller adds its State element to the sail's force subsystem). Throws
  /// sail::InputError for invalid options.
  CollocatedController(const FlexibleSail& sail, const ControllerOptions& options);
  ~CollocatedController() override;

  /// Simbody callback: one update at the event time.
  void handleEvent(SimTK::State& state, SimTK::Real accuracy, bool& shouldTerminate) const override;

  /// One update at the State's current time (e.g. at t = 0 before integrating, so that the
  /// vanes do not wait one period). Realizes \p state to Stage::Velocity first.
  void update(SimTK::State& state) const;

  /// Forgets the log, the last update and the call count (reporting data). The controller's
  /// memory is in the State: start from a fresh State (System::getDefaultState()) to forget it.
  void reset() const;

  const ControllerOptions& getOptions() const;
  const ControlModel& getControlModel() const;
  /// The most recent update made by this handler object (time = NaN before the first).
  const ControllerUpdate& getLastUpdate() const;
  /// Every update, if ControllerOptions::keepLog.
  const std::vector<ControllerUpdate>& getLog() const;
  /// Number of updates made by this handler object since construction or reset().
  long getNumUpdates() const;
  /// Time spent in the updates of this handler object since construction or reset().
  const ControllerTimings& getTimings() const;

  /// The controller's memory in \p state (ControllerMemoryLayout), and a setter (tests,
  /// checkpoints). Need Stage::Topology.
  SimTK::Vector getMemory(const SimTK::State& state) const;
  void setMemory(SimTK::State& state, const SimTK::Vector& memory) const;
  /// Number of updates recorded in \p state's memory.
  long getNumUpdates(const SimTK::State& state) const;

  class MemoryElement;

 private:
  struct Scratch;
  const FlexibleSail& sail_;
  ControllerOptions options_;
  ControlModel model_;
  const MemoryElement* memory_ = nullptr;     // owned by the force subsystem
  mutable std::unique_ptr<Scratch> scratch_;  // calculators and reporting data, no memory
};

}  // namespace sail
