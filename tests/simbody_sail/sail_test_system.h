#pragma once
// A Simbody system with one FlexibleSail on a free body, shared by the simbody_sail tests.

#include <Simbody.h>

#include <memory>

#include "sail/simbody_sail/flexible_sail.h"

namespace sail::test {

struct SailSystem {
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter{system};
  SimTK::GeneralForceSubsystem forces{system};
  SimTK::MobilizedBody::Free body;
  FlexibleSail sail;
  SimTK::State state;

  SailSystem(const ModalModel& model, const FlexibleSailOptions& options = {})
      : body(FlexibleSail::makeSailBody(matter.updGround(), model)),
        sail(forces, body, model, options) {
    state = system.realizeTopology();
    system.realizeModel(state);
  }
};

}  // namespace sail::test
