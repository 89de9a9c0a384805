#include "sail/scenarios/heliocentric.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "sail/mission/min_time_transfer.h"
#include "sail/simbody_sail/state_vector.h"

namespace sail {
namespace {

Eigen::Vector3d toEigen(const SimTK::Vec3& v) { return {v[0], v[1], v[2]}; }

// Linear interpolation of \p y over increasing \p x at \p t, ends held.
double interpolate(const std::vector<double>& x, const std::vector<double>& y, double t) {
  if (t <= x.front()) return y.front();
  if (t >= x.back()) return y.back();
  const auto it = std::upper_bound(x.begin(), x.end(), t);
  const size_t j = size_t(it - x.begin());
  const double f = (t - x[j - 1]) / (x[j] - x[j - 1]);
  return y[j - 1] + f * (y[j] - y[j - 1]);
}

}  // namespace

Eigen::Vector3d steeringNormal_I(const SteeringConfig& st, double t,
                                 const mission::CartesianState& s) {
  switch (st.law) {
    case SteeringLawType::Fixed:
      return mission::sailNormalFromConeClock(s, st.cone, st.clock);
    case SteeringLawType::Table:
      return mission::sailNormalFromConeClock(s, interpolate(st.tableTime, st.tableCone, t),
                                              interpolate(st.tableTime, st.tableClock, t));
    case SteeringLawType::LocallyOptimal: {
      const Eigen::Vector3d rHat = s.r.normalized();
      const double vr = s.v.dot(rHat);
      const Eigen::Vector3d vt = s.v - vr * rHat;
      const double vtNorm = vt.norm();
      if (!(vtNorm > 0)) return rHat;  // radial motion: face the Sun
      const double a = mission::optimalConeAngle(-vr, -vtNorm);
      return std::cos(a) * rHat + std::sin(a) * (vt / vtNorm);
    }
  }
  return s.r.normalized();
}

Eigen::Vector4d attitudeForSailNormal(const Eigen::Vector3d& n_I,
                                      const mission::CartesianState& s) {
  const Eigen::Vector3d z = -n_I.normalized();
  Eigen::Vector3d h = s.r.cross(s.v).normalized();
  Eigen::Vector3d x = h - h.dot(z) * z;
  if (x.norm() < 1e-9) {  // n along the orbit normal: B x along the direction of motion
    x = s.v - s.v.dot(z) * z;
  }
  x.normalize();
  Eigen::Matrix3d R;
  R.col(0) = x;
  R.col(1) = z.cross(x);
  R.col(2) = z;
  const Eigen::Quaterniond q(R);
  Eigen::Vector4d out(q.w(), q.x(), q.y(), q.z());
  if (out[0] < 0) out = -out;
  return out;
}

Eigen::Vector2d coneClockOf(const Eigen::Vector3d& n_I, const mission::CartesianState& s) {
  const Eigen::Vector3d rHat = s.r.normalized();
  const Eigen::Vector3d hHat = s.r.cross(s.v).normalized();
  const Eigen::Vector3d tHat = hHat.cross(rHat);
  const Eigen::Vector3d n = n_I.normalized();
  const double cone = std::acos(std::clamp(n.dot(rHat), -1.0, 1.0));
  const double clock = std::atan2(n.dot(tHat), n.dot(hHat));
  return {cone, clock};
}

// The held command: a (w, x, y, z) quaternion in a State vector (state_vector.h).
class SteeringCommand::Element final : public StateVectorElement {
 public:
  explicit Element(SimTK::SubsystemIndex sub) : StateVectorElement(sub, identity()) {}

 private:
  static SimTK::Vector identity() {
    SimTK::Vector q(4, 0.0);
    q[0] = 1;
    return q;
  }
};

SteeringCommand::SteeringCommand(SimTK::GeneralForceSubsystem& forces,
                                 const SimTK::MobilizedBody& body, const SteeringConfig& steering)
    : SimTK::PeriodicEventHandler(steering.updateInterval), body_(body), steering_(steering) {
  auto* e = new Element(forces.getMySubsystemIndex());
  element_ = e;
  SimTK::Force::Custom(forces, e);
}

void SteeringCommand::handleEvent(SimTK::State& state, SimTK::Real, bool&) const { update(state); }

void SteeringCommand::update(SimTK::State& state) const {
  body_.getMatterSubsystem().getSystem().realize(state, SimTK::Stage::Velocity);
  const mission::CartesianState orbit{toEigen(body_.getBodyOriginLocation(state)),
                                      toEigen(body_.getBodyOriginVelocity(state))};
  const Eigen::Vector4d q =
      attitudeForSailNormal(steeringNormal_I(steering_, state.getTime(), orbit), orbit);
  SimTK::Vector& v = element_->upd(state);
  for (int i = 0; i < 4; ++i) v[i] = q[i];
}

Eigen::Vector4d SteeringCommand::getTarget(const SimTK::State& state) const {
  const SimTK::Vector& v = element_->get(state);
  return {v[0], v[1], v[2], v[3]};
}

}  // namespace sail
