// Experiment harness (temporary): the paper maneuver's core loop with integrator statistics.
#include <Simbody.h>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>
#include "sail/controllers.h"
#include "sail/modal_model.h"

static double cpu() { timespec t; clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t); return t.tv_sec + 1e-9 * t.tv_nsec; }

int main(int argc, char** argv) {
  const std::string file = argv[1];
  const int modes = std::atoi(argv[2]);
  const std::string ctrl = argv[3];
  const double T = std::atof(argv[4]);
  const sail::ModalModel model = sail::readModalModel(file);
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter(system);
  SimTK::GeneralForceSubsystem forces(system);
  SimTK::MobilizedBody::Free body = sail::FlexibleSail::makeSailBody(matter.updGround(), model);
  sail::FlexibleSailOptions opt;
  opt.numModes = modes;
  opt.sun.pressure = 4.56e-6;
  opt.sun.s_I = Eigen::Vector3d(0, 0, 1);
  sail::FlexibleSail sail(forces, body, model, opt);
  struct Tick : SimTK::PeriodicEventHandler {
    Tick(const sail::FlexibleSail& s, bool w) : SimTK::PeriodicEventHandler(0.1), sail(s), write(w) {}
    void handleEvent(SimTK::State& st, SimTK::Real, bool& term) const override {
      term = false;
      if (write) sail.setVaneAngles(st, sail.getVaneAngles(st));
    }
    const sail::FlexibleSail& sail;
    bool write;
  };
  sail::CollocatedController* c = nullptr;
  if (ctrl == "tick" || ctrl == "hold") {
    system.addEventHandler(new Tick(sail, ctrl == "hold"));
  } else if (ctrl != "none") {
    sail::ControllerOptions co;
    co.type = sail::parseControllerType(ctrl);
    co.q_IB_desired = sail::calcQuaternionFromEuler123(Eigen::Vector3d(M_PI / 3, -M_PI / 3, -M_PI / 4));
    c = new sail::CollocatedController(sail, co);
    system.addEventHandler(c);
  }
  SimTK::State s = system.realizeTopology();
  SimTK::RungeKuttaMersonIntegrator integ(system);
  integ.setAccuracy(1e-6);
  SimTK::TimeStepper ts(system, integ);
  ts.initialize(s);
  const double c0 = cpu();
  for (double t = 10; t <= T + 1e-9; t += 10) ts.stepTo(t);
  const double c1 = cpu();
  const SimTK::State& f = integ.getState();
  std::printf("%s %d modes T=%g: cpu %.3f s (%.1f us/interval), steps %d attempts %d realizations %d "
              "stepsz last %.4g, initial %.4g, events %d alpha0 %.17g\n",
              ctrl.c_str(), modes, T, c1 - c0, (c1 - c0) / (T * 10) * 1e6, integ.getNumStepsTaken(),
              integ.getNumStepsAttempted(), integ.getNumRealizations(), integ.getPreviousStepSizeTaken(),
              integ.getActualInitialStepSizeTaken(), system.getNumHandleEventCalls(),
              sail.getVaneAngles(f)[0]);
  std::printf("  final q %.17g %.17g eta0 %.17g\n", f.getQ()[0], f.getQ()[1], f.getZ()[0]);
  return 0;
}
