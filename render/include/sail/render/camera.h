#pragma once
/// \file camera.h
/// A pinhole camera for the off-screen renderer: where it is, what it looks at, its vertical
/// field of view and the image size, in one of three modes (docs/theory.md section 8).

#include <Simbody.h>

#include "sail/geometry/camera_mode.h"
#include "sail/geometry/constants.h"

namespace sail {

/// Camera pose resolved in Ground for one State.
struct CameraPose {
  SimTK::Vec3 p_IC;  ///< [m] camera (eye) position in Ground
  SimTK::Vec3 p_IT;  ///< [m] target point in Ground
  SimTK::Vec3 up_I;  ///< [-] approximate up direction in Ground (not necessarily unit)
};

/// A perspective camera. Every setter validates and throws sail::InputError naming the
/// parameter, its value and the valid range.
///
/// Modes:
/// - FixedInGround: position, target and up are Ground coordinates.
/// - TrackBody: position, target and up are Ground-oriented offsets from the origin of a
///   body; the camera translates with the body but keeps its Ground orientation (a drifting
///   sail stays in view and its rotation is seen).
/// - FollowBody: position, target and up are in the body frame; the camera moves and turns
///   with the body (the sail looks still and its deformation is seen; the Sun turns).
/// - ChaseBody: position, target and up are given in a chase frame F that turns with the body
///   but only part of the way: if R_IB is a rotation by theta about the unit axis a, then
///   R_IF = R(a, theta - g(theta)) with g(theta) = gMax tanh(c theta / gMax) (c = the chase
///   lag fraction, gMax = the largest apparent tilt), so the sail seen from F is tilted by
///   g(theta) <= gMax from its initial view: its face stays in view from an oblique camera
///   while an inertial triad (Overlay::triad) and the Sun arrow show the full rotation. F
///   translates with the body's origin. The default run camera (makeSailView).
///   At theta = pi the axis of R_IB flips and the chase frame jumps.
/// "Set explicitly" is FixedInGround with the pose updated by the caller before each frame.
class Camera {
 public:
  /// The modes and their names: sail/geometry/camera_mode.h (cameraModes()).
  using Mode = CameraMode;

  /// 1280x720, 40 deg vertical field of view, at (0, -10, 5) looking at the origin, z up.
  Camera();

  /// Oblique default view of a square sail of side \p sailSide [m] centred at the origin of
  /// its frame with normal +z, 35 deg above its plane: the whole sail in view. FollowBody
  /// sits 1.9 sides away (the sail fills the frame); the Ground-oriented modes 2.45 sides away,
  /// so that the sail stays in view whatever its attitude. ChaseBody (the default run camera)
  /// looks from 40 deg above the plane, 2.0 sides away, with c = 0.4 and gMax = 25 deg: the
  /// line of sight stays >= 15 deg off the sail plane at any attitude.
  static Camera makeSailView(double sailSide, Mode mode = Mode::FixedInGround,
                             SimTK::MobilizedBodyIndex body = SimTK::MobilizedBodyIndex(0));

  /// Sets position, target and up together (checked: position != target, up not parallel
  /// to the viewing direction, all finite).
  Camera& setLookAt(const SimTK::Vec3& position, const SimTK::Vec3& target,
                    const SimTK::Vec3& up = SimTK::Vec3(0, 0, 1));
  /// \p fovY [rad] vertical field of view in (0, pi).
  Camera& setFieldOfView(double fovY);
  /// Image size [px], each in [1, 8192].
  Camera& setImageSize(int width, int height);
  /// Mode and, for the body modes, the body whose frame the pose is given in.
  Camera& setMode(Mode mode, SimTK::MobilizedBodyIndex body = SimTK::MobilizedBodyIndex(0));
  /// ChaseBody parameters: \p lagFraction c [-] in [0, 1] (the apparent tilt per radian of
  /// body rotation at small angles) and \p maxTilt gMax [rad] in [0, pi/2].
  Camera& setChase(double lagFraction, double maxTilt);
  double getChaseLagFraction() const { return chaseLag_; }
  double getChaseMaxTilt() const { return chaseMaxTilt_; }
  /// ChaseBody: the rotation R_IF of the chase frame for a body rotation R_IB.
  SimTK::Rotation calcChaseRotation(const SimTK::Rotation& R_IB) const;

  const SimTK::Vec3& getPosition() const { return position_; }
  const SimTK::Vec3& getTarget() const { return target_; }
  const SimTK::Vec3& getUp() const { return up_; }
  double getFieldOfView() const { return fovY_; }
  int getWidth() const { return width_; }
  int getHeight() const { return height_; }
  Mode getMode() const { return mode_; }
  SimTK::MobilizedBodyIndex getBody() const { return body_; }

  /// The pose in Ground for \p state (realized to Position for the body modes).
  CameraPose calcPose(const SimTK::SimbodyMatterSubsystem& matter, const SimTK::State& state) const;
  /// The pose as given (Ground coordinates; valid for FixedInGround).
  CameraPose getGroundPose() const { return {position_, target_, up_}; }

  /// Ground-to-camera transform X_CI for a pose: camera frame x right, y up, z backwards
  /// (OpenGL eye coordinates).
  static SimTK::Transform calcX_CI(const CameraPose& pose);
  /// The name before Ground was called I everywhere (docs/frames.md); kept for one release.
  [[deprecated("use calcX_CI")]] static SimTK::Transform calcX_CG(const CameraPose& pose) {
    return calcX_CI(pose);
  }
  /// Where a Ground point lands in the image [px], x to the right from the left edge, y down
  /// from the top edge, pixel centres at half-integers. Third entry: distance in front of
  /// the camera [m] (negative: behind it).
  SimTK::Vec3 projectToPixel(const CameraPose& pose, const SimTK::Vec3& p_IP) const;

 private:
  static void checkPose(const SimTK::Vec3& position, const SimTK::Vec3& target,
                        const SimTK::Vec3& up);
  SimTK::Vec3 position_{0, -10, 5}, target_{0, 0, 0}, up_{0, 0, 1};
  double fovY_;
  int width_ = 1280, height_ = 720;
  Mode mode_ = Mode::FixedInGround;
  SimTK::MobilizedBodyIndex body_{0};
  double chaseLag_ = 0.4, chaseMaxTilt_ = 25.0 * sail::kPi / 180.0;
};

}  // namespace sail
