#pragma once
#include "sail/simbody_sail/flexible_sail.h"

/// The documented usage example (docs/simbody_plugin.md): 100 s with vane 1 tilted.
sail::SailOutputs runSailExample(const sail::ModalModel& model);
