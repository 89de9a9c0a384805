// Tests of the default run camera (Camera::Mode::ChaseBody) on the real 150 m paper sail
// (fem_export's paper_150m.yaml, the model file of the ctest fixture simbody_sail_paper_model):
// frame coverage (fraction of pixels that are not background) >= 10 % and the face seen
// (line of sight >= 15 deg off the sail plane) at attitudes along the paper maneuver
// (identity to body-fixed XYZ (60, -60, -45) deg about the eigen-axis, with overshoot and
// off-path wobbles) and over random attitudes; the old Ground-oriented camera as a negative
// control; the whole sail in the frame; the inertial triad gizmo; legend labels never
// overlapping; smooth membrane colours against the plugin's bands.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "sail/geometry/constants.h"
#include "sail/render/renderer.h"
#include "sail/render/sail_view.h"
#include "sail/simbody_sail/colormap.h"

namespace {

using SimTK::Vec3;

const sail::ModalModel& paperModel() {
  static const sail::ModalModel model = sail::readModalModel(SAIL_PAPER_MODEL_FILE);
  return model;
}

const double kDeg = sail::kPi / 180.0;

/// The maneuver's target attitude R_IB (body-fixed XYZ Euler (60, -60, -45) deg).
SimTK::Rotation targetAttitude() {
  SimTK::Rotation R;
  R.setRotationToBodyFixedXYZ(Vec3(60 * kDeg, -60 * kDeg, -45 * kDeg));
  return R;
}

/// Rotation by s times the target's angle about its axis (s = 0: start, 1: target).
SimTK::Rotation alongManeuver(double s) {
  const SimTK::Vec4 aa = targetAttitude().convertRotationToAngleAxis();
  if (s * aa[0] == 0) return SimTK::Rotation();
  return SimTK::Rotation(s * aa[0], SimTK::UnitVec3(aa[1], aa[2], aa[3]));
}

void setAttitude(sail::SailView& view, const SimTK::Rotation& R, const Eigen::VectorXd& eta) {
  sail::StateRecord r;
  const SimTK::Quaternion q = R.convertRotationToQuaternion();
  r.q << q[0], q[1], q[2], q[3], 120.0, -40.0, 15.0;  // the CM drifts: the camera must follow
  r.eta = eta;
  r.etaDot = Eigen::VectorXd::Zero(eta.size());
  r.alpha << 0.2, -0.3, 0.1, 0.4, -0.2, 0.3, -0.1, -0.4;
  view.setRecord(r);
}

/// Fraction of pixels that differ from the background image by more than 6 levels.
double coverage(const sail::Image& frame, const sail::Image& background) {
  long n = 0;
  for (int y = 0; y < frame.height; ++y)
    for (int x = 0; x < frame.width; ++x) {
      const auto* a = frame.pixel(x, y);
      const auto* b = background.pixel(x, y);
      for (int c = 0; c < 3; ++c)
        if (std::abs(int(a[c]) - int(b[c])) > 6) {
          ++n;
          break;
        }
    }
  return double(n) / (double(frame.width) * frame.height);
}

struct ViewCheck {
  double coverage;
  double sightDeg;  ///< angle between the line of sight and the sail plane [deg]
  bool cornersInFrame;
};

ViewCheck checkView(sail::SailView& view, sail::Renderer& renderer, const sail::Camera& cam,
                    const sail::Image& background) {
  const sail::Image frame = view.render(renderer, cam, sail::Overlay{});
  const SimTK::SimbodyMatterSubsystem& matter = view.updSystem().getMatterSubsystem();
  const sail::CameraPose pose = cam.calcPose(matter, view.updState());
  const SimTK::Transform& X_IB = view.getSail().getBody().getBodyTransform(view.updState());
  const Vec3 n_I = X_IB.R() * Vec3(0, 0, 1);
  const SimTK::UnitVec3 sight(X_IB.p() - pose.p_IC);
  ViewCheck v;
  v.coverage = coverage(frame, background);
  v.sightDeg = std::asin(std::min(1.0, std::abs(~sight * n_I))) / kDeg;
  // Boom tips: the corners of the diagonal-boom square sail, at boom length on +-x, +-y.
  const double L = paperModel()->boom_length;
  v.cornersInFrame = true;
  for (const Vec3& tip_B : {Vec3(L, 0, 0), Vec3(-L, 0, 0), Vec3(0, L, 0), Vec3(0, -L, 0)}) {
    const Vec3 px = cam.projectToPixel(pose, X_IB * tip_B);
    v.cornersInFrame = v.cornersInFrame && px[2] > 0 && px[0] >= 0 && px[0] <= cam.getWidth() &&
                       px[1] >= 0 && px[1] <= cam.getHeight();
  }
  return v;
}

/// A small elastic deformation of the paper's size (b1-tip displacements of a few cm).
Eigen::VectorXd someEta(int n, double s) {
  Eigen::VectorXd eta(n);
  for (int k = 0; k < n; ++k) eta[k] = 0.3 * std::sin(1.3 * k + 7 * s) / (1 + k);
  return eta;
}

TEST(RunCamera, ChaseCameraShowsTheSailFaceAlongThePaperManeuver) {
  const int modes = 10;
  sail::SailView view(paperModel(), modes, 200.0);
  sail::Renderer renderer(sail::makeSailRenderOptions(view.getSail(), view.getColoring()));
  const sail::Camera chase = view.makeCamera(sail::Camera::Mode::ChaseBody, 1280, 720);
  const sail::Camera track = view.makeCamera(sail::Camera::Mode::TrackBody, 1280, 720);
  setAttitude(view, SimTK::Rotation(), someEta(modes, 0));
  const sail::Image background =
      renderer.renderGeometry({}, view.updSystem().getMatterSubsystem(), view.updState(), chase);
  double minChaseCoverage = 1, minTrackCoverage = 1, minSight = 90, minTrackSight = 90;
  std::vector<SimTK::Rotation> attitudes;
  for (double s = 0; s <= 1.2001; s += 0.1) attitudes.push_back(alongManeuver(s));
  // Off the eigen-axis: the same path wobbled by 20 deg about the body x and y axes.
  for (double s : {0.3, 0.6, 0.9})
    for (const Vec3& axis : {Vec3(1, 0, 0), Vec3(0, 1, 0)})
      attitudes.push_back(alongManeuver(s) * SimTK::Rotation(20 * kDeg, SimTK::UnitVec3(axis)));
  for (std::size_t i = 0; i < attitudes.size(); ++i) {
    setAttitude(view, attitudes[i], someEta(modes, double(i)));
    const ViewCheck c = checkView(view, renderer, chase, background);
    const ViewCheck t = checkView(view, renderer, track, background);
    SCOPED_TRACE("attitude " + std::to_string(i));
    EXPECT_GE(c.coverage, 0.10);
    EXPECT_GE(c.sightDeg, 15.0);
    EXPECT_TRUE(c.cornersInFrame);
    minChaseCoverage = std::min(minChaseCoverage, c.coverage);
    minSight = std::min(minSight, c.sightDeg);
    minTrackCoverage = std::min(minTrackCoverage, t.coverage);
    minTrackSight = std::min(minTrackSight, t.sightDeg);
  }
  std::printf(
      "chase camera: min coverage %.3f, min sight angle %.1f deg; track camera: %.3f, "
      "%.1f deg\n",
      minChaseCoverage, minSight, minTrackCoverage, minTrackSight);
  // Negative control: the Ground-oriented camera (the former default) sees the sail nearly
  // edge-on on this maneuver, so the test can tell a bad camera.
  EXPECT_LT(minTrackSight, 10.0);
  EXPECT_LT(minTrackCoverage, 0.10);
}

TEST(RunCamera, ChaseTiltIsBoundedAtAnyAttitude) {
  // The apparent tilt (rotation of the body relative to the chase frame) stays below the
  // set maximum, and the line of sight >= 40 - 25 = 15 deg off the sail plane.
  const sail::Camera cam = sail::Camera::makeSailView(150.0, sail::Camera::Mode::ChaseBody);
  const Vec3 sight_F = (cam.getTarget() - cam.getPosition()).normalize();
  std::mt19937 rng(7);
  std::normal_distribution<double> g;
  for (int i = 0; i < 2000; ++i) {
    const SimTK::Rotation R_IB(SimTK::Quaternion(g(rng), g(rng), g(rng), g(rng)));
    const SimTK::Rotation R_IF = cam.calcChaseRotation(R_IB);
    const double tilt = (~R_IF * R_IB).convertRotationToAngleAxis()[0];
    ASSERT_LE(tilt, cam.getChaseMaxTilt() + 1e-12);
    const double sight = std::asin(std::abs(~(R_IF * sight_F) * (R_IB * Vec3(0, 0, 1)))) / kDeg;
    ASSERT_GE(sight, 15.0 - 1e-9);
  }
  // The tilt is gMax tanh(c theta / gMax): c theta at small angles, gMax at large ones.
  const double c = cam.getChaseLagFraction(), gMax = cam.getChaseMaxTilt();
  for (double theta : {0.01, 0.5, 1.86, 3.0}) {
    const SimTK::Rotation R(theta, SimTK::UnitVec3(1, 2, 3));
    const double tilt = (~cam.calcChaseRotation(R) * R).convertRotationToAngleAxis()[0];
    EXPECT_NEAR(tilt, gMax * std::tanh(c * theta / gMax), 1e-12);
    if (theta == 0.01) {
      EXPECT_NEAR(tilt, c * theta, 1e-6);
    }
  }
  EXPECT_THROW(sail::Camera().setChase(1.5, 0.2), std::invalid_argument);
  EXPECT_THROW(sail::Camera().setChase(0.5, 2.0), std::invalid_argument);
}

/// Mean position of the pixels close to \p rgb inside a box.
std::array<double, 3> centroidOf(const sail::Image& im, const sail::Rgb& rgb, int x0, int y0,
                                 int x1, int y1) {
  double sx = 0, sy = 0, n = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      const auto* p = im.pixel(x, y);
      if (std::abs(p[0] - 255 * rgb[0]) < 20 && std::abs(p[1] - 255 * rgb[1]) < 20 &&
          std::abs(p[2] - 255 * rgb[2]) < 20) {
        sx += x;
        sy += y;
        ++n;
      }
    }
  return {n ? sx / n : 0, n ? sy / n : 0, n};
}

TEST(RunCamera, TriadShowsTheInertialAxesAsTheCameraSeesThem) {
  // A camera on +Ground z looking down with Ground y up on screen: X points right, Y up,
  // Z at the viewer. Then one from +x looking back: Y points left... (x right = up % z).
  sail::Image blank(640, 360);
  for (int y = 0; y < blank.height; ++y)
    for (int x = 0; x < blank.width; ++x) {
      auto* p = blank.pixel(x, y);
      p[0] = p[1] = p[2] = 40;
      p[3] = 255;
    }
  sail::Overlay o;
  o.triad = {{{1, 0, 0}, {1, 0, 0}, "X"}, {{0, 1, 0}, {0, 1, 0}, "Y"}};
  o.triadTitle = "";
  const int box = blank.height / 2;
  // Camera 1: R_CI = identity.
  const double I[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  sail::Image a = blank;
  sail::drawOverlay(a, o, I);
  const auto redA = centroidOf(a, {1, 0, 0}, 0, box, box, blank.height);
  const auto greenA = centroidOf(a, {0, 1, 0}, 0, box, box, blank.height);
  ASSERT_GT(redA[2], 10);
  ASSERT_GT(greenA[2], 10);
  EXPECT_GT(redA[0] - greenA[0], 8);   // X to the right of the (vertical) Y axis
  EXPECT_LT(greenA[1] - redA[1], -8);  // Y above the (horizontal) X axis
  // Camera 2: looking along -x from +x with z up: camera x = Ground y, camera y = Ground z.
  const double R2[9] = {0, 1, 0, 0, 0, 1, 1, 0, 0};
  sail::Image b = blank;
  sail::drawOverlay(b, o, R2);
  const auto greenB = centroidOf(b, {0, 1, 0}, 0, box, box, blank.height);
  const auto redB = centroidOf(b, {1, 0, 0}, 0, box, box, blank.height);
  EXPECT_GT(greenB[0] - greenA[0], 8);  // Y now points right
  EXPECT_GT(redB[2], 1);                // X points at the viewer: a dot (and its label) at the
  EXPECT_LT(std::abs(redB[1] - greenB[1]), 4);  // centre, level with the horizontal Y axis
  EXPECT_LT(redB[0], greenB[0] - 8);
}

TEST(RunCamera, LegendLabelsNeverOverlap) {
  auto disjoint = [](const std::array<int, 4>& a, const std::array<int, 4>& b) {
    return a[0] + a[2] <= b[0] || b[0] + b[2] <= a[0] || a[1] + a[3] <= b[1] || b[1] + b[3] <= a[1];
  };
  int zeroDrawn = 0;
  // The reported case ("0.0276" over "0") and a sweep of zero positions and image heights.
  std::vector<std::array<double, 2>> ranges = {{-0.2, 0.0276}, {-0.0276, 0.9}, {-1e-3, 1}};
  for (double f = 0.001; f < 1; f += 0.013) ranges.push_back({-f, 1 - f});
  for (int h : {120, 240, 360, 720, 1080})
    for (const auto& r : ranges) {
      const sail::Legend lg{r[0], r[1], "w elastic [m]", {}};
      const auto boxes = sail::calcLegendLabelBoxes(lg, 16 * h / 9, h, std::max(1, h / 300));
      zeroDrawn += boxes.size() == 3;
      for (std::size_t i = 0; i < boxes.size(); ++i)
        for (std::size_t j = i + 1; j < boxes.size(); ++j)
          EXPECT_TRUE(disjoint(boxes[i], boxes[j]))
              << "range [" << r[0] << ", " << r[1] << "], height " << h << ": labels " << i
              << " and " << j << " overlap";
    }
  EXPECT_GT(zeroDrawn, 100);  // the zero label is still drawn wherever it fits
}

TEST(RunCamera, SmoothMembraneMatchesThePluginMeshAndBands) {
  const int modes = 8;
  sail::SailView view(paperModel(), modes, 300.0);
  setAttitude(view, alongManeuver(0.4), someEta(modes, 1.0));
  // The plugin's band meshes give the drawn positions; the smooth mesh must have the same.
  SimTK::Array_<SimTK::DecorativeGeometry> geometry;
  view.updSystem().calcDecorativeGeometryAndAppend(view.updState(), SimTK::Stage::Position,
                                                   geometry);
  int bandMeshes = 0, vertices = 0;
  const sail::ColoredMesh smooth = sail::makeSmoothMembrane(view.getSail(), view.updState());
  const SimTK::Transform& X_IB = view.getSail().getBody().getBodyTransform(view.updState());
  std::vector<Vec3> plugin;
  for (const SimTK::DecorativeGeometry& g : geometry) {
    if (!sail::isBandedMembraneMesh(view.getSail(), g)) continue;
    ++bandMeshes;
    const SimTK::PolygonalMesh& m = static_cast<const SimTK::DecorativeMesh&>(g).getMesh();
    for (int v = 0; v < m.getNumVertices(); ++v) plugin.push_back(X_IB * m.getVertexPosition(v));
  }
  EXPECT_GE(bandMeshes, 6);  // a deformed sail spans many bands
  // Every plugin vertex is a smooth-mesh vertex (nodes shared by bands appear more than once).
  for (const Vec3& p : plugin) {
    double best = 1e30;
    for (const Vec3& q : smooth.p_I) best = std::min(best, (p - q).norm());
    ++vertices;
    ASSERT_LT(best, 1e-6);
    if (vertices > 400) break;  // a sample keeps the test fast
  }
  // The smooth map at the band centres is the band table (both from matplotlib's viridis;
  // linear interpolation between 17 samples is within 0.02 of the curve).
  for (int b = 0; b < sail::kDisplacementColorBands; ++b) {
    const sail::Rgb c = sail::calcSmoothColor((b + 0.5) / sail::kDisplacementColorBands, 0, 1);
    const Eigen::Vector3d band = sail::calcBandColor(b);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(c[k], band[k], 0.02) << "band " << b;
  }
  // Vertex colours follow w: the lowest and highest w get the ends of the map.
  const Eigen::Vector2d range = view.getSail().calcOutOfPlaneRange(view.updState());
  const sail::Rgb lo = sail::calcSmoothColor(range[0], range[0], range[1]);
  const sail::Rgb hi = sail::calcSmoothColor(range[1], range[0], range[1]);
  bool sawLo = false, sawHi = false;
  for (const sail::Rgb& c : smooth.color) {
    sawLo = sawLo || (std::abs(c[0] - lo[0]) + std::abs(c[1] - lo[1]) < 1e-9);
    sawHi = sawHi || (std::abs(c[0] - hi[0]) + std::abs(c[1] - hi[1]) < 1e-9);
  }
  EXPECT_TRUE(sawLo);
  EXPECT_TRUE(sawHi);
  // Rendering smooth draws no band mesh: the skip filter drops exactly those.
  const sail::RenderOptions opt =
      sail::makeSailRenderOptions(view.getSail(), sail::MembraneColoring::Smooth);
  int skipped = 0;
  for (const SimTK::DecorativeGeometry& g : geometry) skipped += opt.skipGeometry(g);
  EXPECT_EQ(skipped, bandMeshes);
  EXPECT_FALSE(
      sail::makeSailRenderOptions(view.getSail(), sail::MembraneColoring::Bands).skipGeometry);
  EXPECT_THROW(sail::parseMembraneColoring("stripes"), std::invalid_argument);
}

}  // namespace

// One colour range per run (sail_render --run): calcRunColorRange is the largest |w| over the
// rows (checked against Phi eta computed here), and a view given it colours and labels every
// frame over it, whatever the frame's own range.
TEST(RunCamera, OneColourRangeForEveryFrameOfARun) {
  const int modes = 8;
  const sail::ModalModel& model = paperModel();
  sail::StateHistory h;
  h.time = Eigen::Vector3d(0, 1, 2);
  h.eta.resize(3, model.numModes());
  h.eta.setZero();
  for (int r = 0; r < 3; ++r)
    h.eta.row(r).head(modes) = (r == 1 ? 3.0 : 1.0) * someEta(modes, 0.5).transpose();
  double m = 0;
  const Eigen::VectorXd w = model->Phi_nodes.leftCols(modes) * (3.0 * someEta(modes, 0.5));
  for (int k = 0; k < model.numNodes(); ++k) m = std::max(m, std::abs(w[3 * k + 2]));
  const Eigen::Vector2d range = sail::calcRunColorRange(model, modes, h);
  EXPECT_NEAR(range[1], m, 1e-12 * m);
  EXPECT_EQ(range[0], -range[1]);
  // every = 2 skips row 1, the largest.
  EXPECT_NEAR(sail::calcRunColorRange(model, modes, h, 2)[1], m / 3, 1e-12 * m);

  sail::SailView view(model, modes, 100.0);
  view.setColorRange(range);
  setAttitude(view, alongManeuver(0.2), someEta(modes, 0.5));
  const sail::Overlay o = view.makeOverlay("av1");
  ASSERT_TRUE(o.legend.has_value());
  EXPECT_EQ(o.legend->vmin, range[0]);
  EXPECT_EQ(o.legend->vmax, range[1]);
  // The smooth membrane of this frame is coloured over the run's range, not its own.
  const std::vector<sail::ColoredMesh> extras =
      sail::makeSailExtras(view.getSail(), view.updState(), sail::MembraneColoring::Smooth, range);
  const sail::ColoredMesh own = sail::makeSmoothMembrane(view.getSail(), view.updState());
  ASSERT_EQ(extras.size(), 1u);
  const sail::ColoredMesh fixed = sail::makeSmoothMembrane(view.getSail(), view.updState(), range);
  ASSERT_EQ(extras[0].color.size(), fixed.color.size());
  EXPECT_EQ(extras[0].color.front(), fixed.color.front());
  int differ = 0;
  for (std::size_t i = 0; i < own.color.size(); ++i) differ += own.color[i] != fixed.color[i];
  EXPECT_GT(differ, static_cast<int>(own.color.size()) / 2);
}
