#pragma once
/// \file camera_mode.h
/// How a camera follows the sail (render/camera.h describes each mode and its frames), and the
/// one table of the modes' names: the scenario key frames.camera and sail_render --camera both
/// parse through it. Here (not in render/) so that the scenario files, which do not link the
/// renderer, name the same enum.

#include "sail/common/choices.h"

namespace sail {

/// FixedInGround "fixed", TrackBody "track", FollowBody "body", ChaseBody "chase".
enum class CameraMode { FixedInGround, TrackBody, FollowBody, ChaseBody };

/// The names of the modes, in the order the documentation lists them: chase, track, fixed, body.
inline const ChoiceTable<CameraMode>& cameraModes() {
  static const ChoiceTable<CameraMode> t{{CameraMode::ChaseBody, "chase"},
                                         {CameraMode::TrackBody, "track"},
                                         {CameraMode::FixedInGround, "fixed"},
                                         {CameraMode::FollowBody, "body"}};
  return t;
}

}  // namespace sail
