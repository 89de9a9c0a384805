#include "sail/render/camera.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "sail/common/errors.h"
#include "sail/geometry/constants.h"

namespace sail {
namespace {

std::string str(const SimTK::Vec3& v) {
  std::ostringstream os;
  os << "(" << v[0] << ", " << v[1] << ", " << v[2] << ")";
  return os.str();
}

bool finite(const SimTK::Vec3& v) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

}  // namespace

Camera::Camera() : fovY_(40.0 * sail::kPi / 180.0) {}

Camera Camera::makeSailView(double sailSide, Mode mode, SimTK::MobilizedBodyIndex body) {
  if (!(sailSide > 0) || !std::isfinite(sailSide))
    throw sail::InputError("Camera::makeSailView: sailSide = " + sail::formatNumber(sailSide) +
                           " m must be finite and > 0");
  Camera c;
  c.setFieldOfView(35.0 * sail::kPi / 180.0);
  // From 35 deg above the sail plane, azimuth -62 deg (between booms 3 and 4 seen from the
  // -x2 side). A camera turning with the body always sees the sail this way: 1.9 sides away
  // the four corners land between 24 % and 84 % of the width and 22 % and 87 % of the height
  // at 16:9. A Ground-oriented camera sees it at any attitude: 2.45 sides away the sail's
  // bounding sphere (radius side / sqrt(2)) fits in the 35 deg field of view.
  // The chase camera looks from higher up (40 deg) so that its largest apparent tilt (25 deg)
  // leaves the line of sight >= 15 deg off the sail plane.
  const bool chase = mode == Mode::ChaseBody;
  const double distance = (mode == Mode::FollowBody ? 1.9 : chase ? 2.0 : 2.45) * sailSide;
  const double elevation = (chase ? 40.0 : 35.0) * sail::kPi / 180.0,
               azimuth = -62.0 * sail::kPi / 180.0;
  const SimTK::Vec3 dir(std::cos(elevation) * std::cos(azimuth),
                        std::cos(elevation) * std::sin(azimuth), std::sin(elevation));
  // The body-fixed view aims a little below the hub to centre the tilted square; the
  // Ground-oriented views aim at the hub, the centre of the bounding sphere.
  const double drop = mode == Mode::FollowBody ? 0.06 * sailSide : chase ? 0.04 * sailSide : 0.0;
  c.setLookAt(distance * dir, SimTK::Vec3(0, 0, -drop), SimTK::Vec3(0, 0, 1));
  c.setMode(mode, body);
  return c;
}

void Camera::checkPose(const SimTK::Vec3& position, const SimTK::Vec3& target,
                       const SimTK::Vec3& up) {
  if (!finite(position) || !finite(target) || !finite(up))
    throw sail::InputError("Camera: position " + str(position) + ", target " + str(target) +
                           " and up " + str(up) + " must be finite");
  const SimTK::Vec3 view = target - position;
  if (view.norm() <= 1e-9 * std::max(1.0, position.norm()))
    throw sail::InputError("Camera: position " + str(position) + " m equals target " + str(target) +
                           " m; they must differ");
  if (up.norm() == 0 || (view % up).norm() <= 1e-9 * view.norm() * up.norm())
    throw sail::InputError("Camera: up " + str(up) +
                           " must be non-zero and not parallel to target - position " + str(view));
}

Camera& Camera::setLookAt(const SimTK::Vec3& position, const SimTK::Vec3& target,
                          const SimTK::Vec3& up) {
  checkPose(position, target, up);
  position_ = position;
  target_ = target;
  up_ = up;
  return *this;
}

Camera& Camera::setFieldOfView(double fovY) {
  if (!(fovY > 0 && fovY < sail::kPi))
    throw sail::InputError("Camera: field of view fovY = " + sail::formatNumber(fovY) + " rad (" +
                           sail::formatNumber(fovY * 180 / sail::kPi) +
                           " deg) outside (0, pi) rad, i.e. (0, 180) deg");
  fovY_ = fovY;
  return *this;
}

Camera& Camera::setImageSize(int width, int height) {
  for (auto [name, v] : {std::pair<const char*, int>{"width", width}, {"height", height}})
    if (v < 1 || v > 8192)
      throw sail::InputError(std::string("Camera: image ") + name + " = " + std::to_string(v) +
                             " px outside [1, 8192]");
  width_ = width;
  height_ = height;
  return *this;
}

Camera& Camera::setMode(Mode mode, SimTK::MobilizedBodyIndex body) {
  if (!body.isValid())
    throw sail::InputError("Camera: body index is invalid; use a MobilizedBodyIndex >= 0");
  mode_ = mode;
  body_ = body;
  return *this;
}

Camera& Camera::setChase(double lagFraction, double maxTilt) {
  if (!(lagFraction >= 0 && lagFraction <= 1))
    throw sail::InputError("Camera: chase lag fraction = " + sail::formatNumber(lagFraction) +
                           " outside [0, 1]");
  if (!(maxTilt >= 0 && maxTilt <= sail::kPi / 2))
    throw sail::InputError("Camera: chase max tilt = " + sail::formatNumber(maxTilt) +
                           " rad outside [0, pi/2] rad");
  chaseLag_ = lagFraction;
  chaseMaxTilt_ = maxTilt;
  return *this;
}

SimTK::Rotation Camera::calcChaseRotation(const SimTK::Rotation& R_IB) const {
  const SimTK::Vec4 aa = R_IB.convertRotationToAngleAxis();  // angle in [0, pi], unit axis
  const double theta = aa[0];
  const double g =
      chaseMaxTilt_ > 0 ? chaseMaxTilt_ * std::tanh(chaseLag_ * theta / chaseMaxTilt_) : 0.0;
  if (theta - g == 0) return SimTK::Rotation();
  return SimTK::Rotation(theta - g, SimTK::UnitVec3(aa[1], aa[2], aa[3]));
}

CameraPose Camera::calcPose(const SimTK::SimbodyMatterSubsystem& matter,
                            const SimTK::State& state) const {
  if (mode_ == Mode::FixedInGround) return getGroundPose();
  if (body_ >= matter.getNumBodies())
    throw sail::InputError("Camera: body index " + std::to_string(int(body_)) + " outside [0, " +
                           std::to_string(matter.getNumBodies()) + ")");
  const SimTK::Transform& X_IB = matter.getMobilizedBody(body_).getBodyTransform(state);
  if (mode_ == Mode::TrackBody) {
    const SimTK::Vec3& p = X_IB.p();
    return {p + position_, p + target_, up_};
  }
  if (mode_ == Mode::ChaseBody) {
    const SimTK::Rotation R_IF = calcChaseRotation(X_IB.R());
    const SimTK::Vec3& p = X_IB.p();
    return {p + R_IF * position_, p + R_IF * target_, R_IF * up_};
  }
  return {X_IB * position_, X_IB * target_, X_IB.R() * up_};
}

SimTK::Transform Camera::calcX_CI(const CameraPose& pose) {
  checkPose(pose.p_IC, pose.p_IT, pose.up_I);
  // Camera frame C: z backwards (from target to eye), y up, x = y cross z to the right.
  const SimTK::UnitVec3 z_I(pose.p_IC - pose.p_IT);
  const SimTK::UnitVec3 x_I(pose.up_I % z_I);
  const SimTK::Vec3 y_I = z_I % x_I;
  SimTK::Mat33 R_IC;
  R_IC.col(0) = x_I.asVec3();
  R_IC.col(1) = y_I;
  R_IC.col(2) = z_I.asVec3();
  const SimTK::Transform X_IC(SimTK::Rotation(R_IC, true), pose.p_IC);
  return ~X_IC;
}

SimTK::Vec3 Camera::projectToPixel(const CameraPose& pose, const SimTK::Vec3& p_IP) const {
  const SimTK::Vec3 p_C = calcX_CI(pose) * p_IP;
  const double depth = -p_C[2];
  const double f = 0.5 * height_ / std::tan(0.5 * fovY_);  // focal length [px]
  const double x = 0.5 * width_ + f * p_C[0] / depth;
  const double y = 0.5 * height_ - f * p_C[1] / depth;
  return {x, y, depth};
}

}  // namespace sail
