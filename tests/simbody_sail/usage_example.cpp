// The usage example of docs/simbody_plugin.md, compiled and run by test_usage_example.cpp.
// Keep the text between the markers identical to the documentation (the test checks it).
#include "usage_example.h"

// [usage-example-begin]
#include <Simbody.h>

#include "sail/simbody_sail/flexible_sail.h"

sail::SailOutputs runSailExample(const sail::ModalModel& model) {
  using namespace SimTK;
  MultibodySystem system;
  SimbodyMatterSubsystem matter(system);
  GeneralForceSubsystem forces(system);

  // A free body with the model's mass and inertia, carrying the flexible sail.
  MobilizedBody::Free body = sail::FlexibleSail::makeSailBody(matter.updGround(), model);
  sail::FlexibleSailOptions options;
  options.numModes = 20;                       // keep the first 20 elastic modes
  options.sun.s_I = Eigen::Vector3d::UnitZ();  // Sun along Ground z (the initial sail normal)
  sail::FlexibleSail sail(forces, body, model, options);

  State state = system.realizeTopology();
  sail::VaneAngles alpha = sail::VaneAngles::Zero();
  alpha[1] = 0.3;  // vane 1: alpha2 = 0.3 rad, the other vanes face the Sun
  sail.setVaneAngles(state, alpha);

  RungeKuttaMersonIntegrator integrator(system);
  integrator.setAccuracy(1e-8);
  TimeStepper stepper(system, integrator);
  stepper.initialize(state);
  stepper.stepTo(100.0);  // [s]

  const State& final = stepper.getState();
  system.realize(final, Stage::Velocity);
  return sail.calcOutputs(final);  // attitude, rates, tip motion, energies, vane forces, ...
}
// [usage-example-end]
