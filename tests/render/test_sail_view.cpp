// Tests of sail/render/sail_view.h with the plugin's decorations of a synthetic sail model: state
// record round trip, where the sail lands in the frame (independent projection of the mesh),
// vane pixels changing with the vane angle, the history reporter, and the sail_render CLI.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "sail/common/errors.h"
#include "sail/render/frame_reporter.h"
#include "sail/render/renderer.h"
#include "sail/render/sail_view.h"
#include "sail/simbody_sail/synthetic_model.h"

namespace {

namespace fs = std::filesystem;
using SimTK::Vec3;

fs::path freshDir(const std::string& name) {
  // Unique per test and per process (two suites in one build tree never share it).
  const fs::path dir = fs::path(SAIL_BINARY_DIR) / "tests" / "render_tmp" /
                       (name + "-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

const sail::ModalModel& paperMeshModel() {
  static const sail::ModalModel model = [] {
    sail::SyntheticSailParams p;
    p.numModes = 6;
    p.meshDivisions = 30;  // the paper's mesh: 900 triangles per quadrant
    return sail::makeSyntheticSailModel(p);
  }();
  return model;
}

/// Pixels classified by colour: the flat sail's middle band is teal (green well above red),
/// which neither the navy background, the grey booms and vanes nor the yellow Sun arrow is.
struct Pixels {
  int count = 0;
  double cx = 0, cy = 0;
  bool touchesBorder = false;
  int xmin = 1 << 30, xmax = -1;
};

Pixels findTeal(const sail::Image& im) {
  Pixels p;
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) {
      const auto* c = im.pixel(x, y);
      if (!(int(c[1]) - int(c[0]) > 40 && c[1] > 60)) continue;
      ++p.count;
      p.cx += x + 0.5;
      p.cy += y + 0.5;
      p.xmin = std::min(p.xmin, x);
      p.xmax = std::max(p.xmax, x);
      p.touchesBorder =
          p.touchesBorder || x == 0 || y == 0 || x == im.width - 1 || y == im.height - 1;
    }
  if (p.count) {
    p.cx /= p.count;
    p.cy /= p.count;
  }
  return p;
}

TEST(SailView, StateRecordRoundTrip) {
  sail::SailView a(paperMeshModel(), -1, 1.0), b(paperMeshModel(), -1, 1.0);
  sail::StateRecord r;
  r.time = 12.5;
  const SimTK::Quaternion q(SimTK::Rotation(0.4, Vec3(1, -2, 0.5)));
  r.q << q[0], q[1], q[2], q[3], 1.0, -2.0, 3.0;
  r.u << 0.01, -0.02, 0.03, 0.1, 0.2, -0.3;
  r.eta = Eigen::VectorXd::LinSpaced(6, -1, 1);
  r.etaDot = Eigen::VectorXd::LinSpaced(6, 0.1, 0.6);
  r.alpha << 0.1, -0.2, 0.3, -0.4, 0.5, -0.6, 0.7, -0.8;
  a.setRecord(r);
  const sail::StateRecord back = sail::captureStateRecord(a.getSail(), a.updState());
  EXPECT_EQ(back.time, r.time);
  EXPECT_LT((back.q - r.q).norm(), 1e-15);
  EXPECT_LT((back.u - r.u).norm(), 1e-15);
  EXPECT_EQ(back.eta, r.eta);
  EXPECT_EQ(back.etaDot, r.etaDot);
  EXPECT_EQ(back.alpha, r.alpha);
  // And the body is where the record says (Simbody's Free Q order: quaternion, then position).
  b.setRecord(back);
  const SimTK::Transform X = b.getSail().getBody().getBodyTransform(b.updState());
  EXPECT_LT((X.p() - Vec3(1, -2, 3)).norm(), 1e-14);
  EXPECT_LT(std::abs(X.R().convertRotationToQuaternion().asVec4()[0] - q[0]), 1e-14);
  sail::StateRecord wrong = r;
  wrong.eta.resize(3);
  EXPECT_THROW(b.setRecord(wrong), std::invalid_argument);
}

TEST(SailView, SailLandsWhereTheCameraPutsIt) {
  const sail::ModalModel& model = paperMeshModel();
  sail::SailView view(model, -1, 1.0);
  sail::StateRecord flat;  // identity attitude at the origin, undeformed
  flat.eta = flat.etaDot = Eigen::VectorXd::Zero(6);
  view.setRecord(flat);
  const sail::Camera cam = view.makeCamera(sail::Camera::Mode::FixedInGround, 640, 360);
  sail::Renderer r;
  const sail::Image im = r.render(view.updSystem(), view.updState(), cam);
  const Pixels sail = findTeal(im);
  // Independent expectation: the area-weighted centroid and total area of the mesh
  // triangles projected with the pinhole model.
  double area = 0, cx = 0, cy = 0;
  const sail::CameraPose pose = cam.getGroundPose();
  for (int e = 0; e < model->triangles.rows(); ++e) {
    Vec3 p[3];
    for (int k = 0; k < 3; ++k) {
      const int n = model->triangles(e, k);
      p[k] = cam.projectToPixel(pose,
                                Vec3(model->nodes(n, 0), model->nodes(n, 1), model->nodes(n, 2)));
    }
    const double a = 0.5 * std::abs((p[1][0] - p[0][0]) * (p[2][1] - p[0][1]) -
                                    (p[2][0] - p[0][0]) * (p[1][1] - p[0][1]));
    area += a;
    cx += a * (p[0][0] + p[1][0] + p[2][0]) / 3;
    cy += a * (p[0][1] + p[1][1] + p[2][1]) / 3;
  }
  cx /= area;
  cy /= area;
  // Booms, vanes and the Sun arrow cover a little of the membrane: a few per cent of area.
  EXPECT_NEAR(sail.count, area, 0.05 * area);
  EXPECT_NEAR(sail.cx, cx, 3.0);
  EXPECT_NEAR(sail.cy, cy, 3.0);
  EXPECT_FALSE(sail.touchesBorder);  // the whole sail is in view
  EXPECT_GT(sail.xmax - sail.xmin, 0.4 * im.width);
}

TEST(SailView, VaneAngleChangesOnlyThatVanesPixels) {
  sail::SailView view(paperMeshModel(), -1, 1.0);
  const sail::Camera cam = view.makeCamera(sail::Camera::Mode::FixedInGround, 640, 360);
  sail::Renderer r;
  sail::StateRecord rec;
  rec.eta = rec.etaDot = Eigen::VectorXd::Zero(6);
  view.setRecord(rec);
  const sail::Image a = r.render(view.updSystem(), view.updState(), cam);
  rec.alpha[0] = 1.0;  // alpha1 of vane 1
  rec.alpha[1] = -0.5;
  view.setRecord(rec);
  const sail::Image b = r.render(view.updSystem(), view.updState(), cam);
  const auto& tip = paperMeshModel()->p_tip_B;
  const Vec3 tip1 = cam.projectToPixel(cam.getGroundPose(), Vec3(tip(0, 0), tip(0, 1), tip(0, 2)));
  // Pixel radius of a vane: its 15 m legs seen from the tip's distance.
  const double f = 0.5 * cam.getHeight() / std::tan(0.5 * cam.getFieldOfView());
  const double radius = 1.2 * std::sqrt(2 * paperMeshModel()->vane_area) * f / tip1[2];
  int changed = 0, far = 0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) {
      bool differs = false;
      for (int c = 0; c < 3; ++c) differs = differs || a.pixel(x, y)[c] != b.pixel(x, y)[c];
      if (!differs) continue;
      ++changed;
      if (std::hypot(x + 0.5 - tip1[0], y + 0.5 - tip1[1]) > radius) ++far;
    }
  EXPECT_GT(changed, 30);
  EXPECT_EQ(far, 0) << "pixels changed farther than " << radius << " px from vane 1's tip";
}

TEST(SailView, OverlayCaptionAndLegendFollowTheState) {
  sail::SailView view(paperMeshModel(), -1, 25.0);
  sail::StateRecord rec;
  rec.time = 42.0;
  const SimTK::Rotation R(SimTK::BodyRotationSequence, 0.3, SimTK::XAxis, -0.2, SimTK::YAxis, 0.1,
                          SimTK::ZAxis);
  const SimTK::Quaternion q = R.convertRotationToQuaternion();
  rec.q << q[0], q[1], q[2], q[3], 0, 0, 0;
  rec.eta = Eigen::VectorXd::Zero(6);
  rec.etaDot = Eigen::VectorXd::Zero(6);
  view.setRecord(rec);
  sail::Overlay flat = view.makeOverlay("attitude", "paper");
  EXPECT_FALSE(flat.legend.has_value());  // nothing to colour on a flat sail
  ASSERT_EQ(flat.caption.size(), 4u);
  EXPECT_EQ(flat.caption[0], "t = 42.0 s   scenario: paper");
  EXPECT_EQ(flat.caption[1], "Euler XYZ (body-fixed): 17.2, -11.5, 5.7 deg");
  EXPECT_EQ(flat.caption[2], "controller: attitude");
  EXPECT_EQ(flat.caption[3], "deflection exaggerated x 25");
  rec.eta[0] = 1.0;
  view.setRecord(rec);
  const sail::Overlay bent = view.makeOverlay("attitude");
  ASSERT_TRUE(bent.legend.has_value());
  // The legend range is the elastic out-of-plane range of the nodes (unscaled).
  const Eigen::VectorXd w = paperMeshModel()->Phi_nodes.col(0);
  double lo = 1e300, hi = -1e300;
  for (int i = 0; i < paperMeshModel().numNodes(); ++i) {
    lo = std::min(lo, w[3 * i + 2]);
    hi = std::max(hi, w[3 * i + 2]);
  }
  EXPECT_NEAR(bent.legend->vmin, lo, 1e-12);
  EXPECT_NEAR(bent.legend->vmax, hi, 1e-12);
}

/// A 20 s run of the free sail (no controller) written by StateHistoryReporter.
fs::path makeRun(const std::string& name, double duration, double interval) {
  const fs::path dir = freshDir(name);
  sail::writeModalModel(paperMeshModel(), (dir / "model.h5").string());
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter(system);
  SimTK::GeneralForceSubsystem forces(system);
  auto body = sail::FlexibleSail::makeSailBody(matter.updGround(), paperMeshModel());
  sail::FlexibleSail sail(forces, body, paperMeshModel());
  auto* reporter =
      new sail::StateHistoryReporter(sail, interval, (dir / "states.h5").string(),
                                     {"model.h5", sail.getNumModes(), "none", "spin test", ""}, 4);
  system.addEventReporter(reporter);
  SimTK::State s = system.realizeTopology();
  body.setUToFitAngularVelocity(s, Vec3(0.01, -0.02, 0.03));
  Eigen::VectorXd eta = Eigen::VectorXd::Zero(sail.getNumModes());
  eta[0] = 1.0;
  sail.setEta(s, eta);
  SimTK::RungeKuttaMersonIntegrator integ(system);
  integ.setAccuracy(1e-6);
  SimTK::TimeStepper ts(system, integ);
  ts.initialize(s);
  ts.stepTo(duration);
  reporter->getWriter().close();
  return dir;
}

// The vanes of the glTF and VTK exports (calcVaneTriangle_B) are the plugin's drawn vanes: at
// random angles and a deformed state, the plugin's vane meshes (index on body 12 + i) have the
// vertices calcVaneTriangle_B + scale x the tip node's displacement.
TEST(SailView, VaneTrianglesAreThePluginsVanes) {
  const sail::ModalModel& model = paperMeshModel();
  const double scale = 40.0;
  sail::SailView view(model, -1, scale);
  sail::StateRecord r;
  r.eta = Eigen::VectorXd::LinSpaced(model.numModes(), 0.3, -0.2);
  r.etaDot = Eigen::VectorXd::Zero(model.numModes());
  r.alpha << 0.3, -0.2, 0.7, 0.1, -0.5, 0.4, 0.05, -0.9;
  view.setRecord(r);
  SimTK::Array_<SimTK::DecorativeGeometry> geom;
  view.updSystem().calcDecorativeGeometryAndAppend(view.updState(), SimTK::Stage::Position, geom);
  const Eigen::VectorXd disp = model->Phi_nodes * r.eta;
  // DecorativeGeometry is a handle: its meshes are reached through the implementation visitor.
  struct Meshes : SimTK::DecorativeGeometryImplementation {
    std::vector<std::pair<int, SimTK::PolygonalMesh>> found;
    void implementMeshGeometry(const SimTK::DecorativeMesh& m) override {
      if (m.getIndexOnBody() >= 12 && m.getIndexOnBody() < 16)
        found.emplace_back(m.getIndexOnBody() - 12, m.getMesh());
    }
    void implementPointGeometry(const SimTK::DecorativePoint&) override {}
    void implementLineGeometry(const SimTK::DecorativeLine&) override {}
    void implementBrickGeometry(const SimTK::DecorativeBrick&) override {}
    void implementCylinderGeometry(const SimTK::DecorativeCylinder&) override {}
    void implementCircleGeometry(const SimTK::DecorativeCircle&) override {}
    void implementSphereGeometry(const SimTK::DecorativeSphere&) override {}
    void implementEllipsoidGeometry(const SimTK::DecorativeEllipsoid&) override {}
    void implementFrameGeometry(const SimTK::DecorativeFrame&) override {}
    void implementTextGeometry(const SimTK::DecorativeText&) override {}
    void implementMeshFileGeometry(const SimTK::DecorativeMeshFile&) override {}
    void implementTorusGeometry(const SimTK::DecorativeTorus&) override {}
    void implementArrowGeometry(const SimTK::DecorativeArrow&) override {}
    void implementConeGeometry(const SimTK::DecorativeCone&) override {}
  } meshes;
  for (const auto& g : geom) g.implementGeometry(meshes);
  int found = 0;
  for (const auto& [i, m] : meshes.found) {
    const int tip = sail::findTipNode(model, i);
    ASSERT_GE(tip, 0);
    const auto tri = sail::calcVaneTriangle_B(model, i, r.alpha[2 * i], r.alpha[2 * i + 1]);
    ASSERT_EQ(m.getNumVertices(), 3);
    for (int v = 0; v < 3; ++v) {
      const Eigen::Vector3d want = tri[v] + scale * disp.segment<3>(3 * tip);
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(m.getVertexPosition(v)[c], want[c], 1e-9) << i;
    }
    ++found;
  }
  EXPECT_EQ(found, 4);
  EXPECT_THROW(sail::calcVaneTriangle_B(model, 4, 0, 0), sail::InputError);
}

// calcRunDeformation over blocks of rows equals the row-by-row maximum and range.
TEST(SailView, RunDeformationIsTheMaximumOverEveryRow) {
  const sail::ModalModel& model = paperMeshModel();
  const int rows = 300;  // more than one block of 128
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> eta(rows, 4);
  for (int t = 0; t < rows; ++t)
    for (int k = 0; k < 4; ++k) eta(t, k) = std::sin(0.01 * t * (k + 1) + k);
  eta(217, 1) = 3.0;  // the peak in the second block
  double peak = 0, lo = 0, hi = 0;
  for (int t = 0; t < rows; ++t) {
    peak = std::max(peak, sail::calcMaxNodalDisplacement(model, eta.row(t).transpose()));
    const Eigen::VectorXd d = model->Phi_nodes.leftCols(4) * eta.row(t).transpose();
    for (int i = 0; i < model.numNodes(); ++i) {
      lo = std::min(lo, d[3 * i + 2]);
      hi = std::max(hi, d[3 * i + 2]);
    }
  }
  const sail::RunDeformation r = sail::calcRunDeformation(model, eta);
  EXPECT_NEAR(r.maxDisplacement, peak, 1e-12 * peak);
  EXPECT_NEAR(r.wMin, lo, 1e-12 * peak);
  EXPECT_NEAR(r.wMax, hi, 1e-12 * peak);
  EXPECT_NEAR(sail::calcRunExaggeration(model, r), 0.03 * sail::calcSailSide(model) / peak, 1e-9);
  EXPECT_EQ(sail::calcRunExaggeration(model, sail::RunDeformation{}), 1.0);
}

TEST(StateHistoryReporter, WritesTheRunAtTheInterval) {
  const fs::path dir = makeRun("history_run", 10.0, 2.0);
  const sail::StateHistory h = sail::readStateHistory((dir / "states.h5").string());
  ASSERT_EQ(h.numRows(), 6);  // t = 0, 2, ..., 10
  for (int i = 0; i < h.numRows(); ++i) EXPECT_NEAR(h.time[i], 2.0 * i, 1e-9);
  EXPECT_EQ(h.info.modes, 6);
  EXPECT_EQ(h.info.scenario, "spin test");
  // Torque-free apart from SRP: the quaternion stays unit and the body turns.
  EXPECT_NEAR(h.q.row(5).head<4>().norm(), 1.0, 1e-9);
  EXPECT_GT((h.q.row(5) - h.q.row(0)).head<4>().norm(), 0.05);
}

/// Runs the CLI; returns its exit status and puts its stderr into \p err.
int runCli(const std::string& args, std::string& err) {
  // One log per process: ctest runs the tests of this file in parallel processes.
  const fs::path log = fs::path(SAIL_BINARY_DIR) / "tests" / "render_tmp" /
                       ("cli_stderr_" + std::to_string(::getpid()) + ".txt");
  const std::string cmd = std::string(SAIL_BINARY_DIR) + "/bin/sail_render " + args + " 2> " +
                          log.string() + " > /dev/null";
  const int status = std::system(cmd.c_str());
  std::ifstream in(log);
  std::stringstream ss;
  ss << in.rdbuf();
  err = ss.str();
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(SailRenderCli, RendersARunAndAModeShape) {
  const fs::path run = makeRun("cli_run", 8.0, 1.0);  // 9 states
  const fs::path frames = run / "frames";
  std::string err;
  ASSERT_EQ(runCli("--run " + run.string() + " --frames " + frames.string() +
                       " --every 2 --width 320 --height 180 --no-mp4 --camera body",
                   err),
            0)
      << err;
  for (int i = 0; i < 5; ++i) {  // rows 0, 2, 4, 6, 8
    const sail::Image im = sail::readPng((frames / sail::makeFrameName(i)).string());
    EXPECT_EQ(im.width, 320);
    EXPECT_EQ(im.height, 180);
  }
  EXPECT_FALSE(fs::exists(frames / sail::makeFrameName(5)));
  EXPECT_NE(err.find("frame 5/5"), std::string::npos) << err;

  const fs::path png = run / "mode2.png";
  ASSERT_EQ(runCli("--model " + (run / "model.h5").string() + " --mode 2 --out " + png.string() +
                       " --width 400 --height 225",
                   err),
            0)
      << err;
  const sail::Image mode = sail::readPng(png.string());
  EXPECT_EQ(mode.width, 400);
  EXPECT_EQ(mode.height, 225);
  EXPECT_NE(err.find("mode 2 of 6"), std::string::npos) << err;
}

// Frames by content: each frame the CLI writes equals, pixel for pixel, an in-process render of
// the same saved state with the same options (scale, camera mode, size, overlay), through the
// public SailView/Renderer API; so the test follows changes of the default camera or legend
// but catches a CLI that renders another row, another camera or another exaggeration.
TEST(SailRenderCli, FramesEqualInProcessRenders) {
  const fs::path run = makeRun("cli_pixels", 6.0, 1.0);  // 7 states, the sail spinning
  const fs::path frames = run / "frames";
  const double scale = 250.0;
  std::string err;
  ASSERT_EQ(runCli("--run " + run.string() + " --frames " + frames.string() +
                       " --every 3 --width 240 --height 135 --no-mp4 --camera body --scale 250",
                   err),
            0)
      << err;
  const sail::StateHistory h = sail::readStateHistory((run / "states.h5").string());
  ASSERT_EQ(h.numRows(), 7);
  const sail::ModalModel model = sail::readModalModel((run / "model.h5").string());
  sail::SailView view(model, h.info.modes, scale);
  // One colour range for the run, over every saved state (sail_render --run).
  view.setColorRange(sail::calcRunColorRange(model, h.info.modes, h));
  const sail::Camera camera = view.makeCamera(sail::Camera::Mode::FollowBody, 240, 135);
  // The CLI's default colouring (smooth per-vertex membranes) through the same public API.
  sail::Renderer renderer(sail::makeSailRenderOptions(view.getSail(), view.getColoring()));
  std::vector<sail::Image> rendered;
  for (int i = 0, index = 0; i < h.numRows(); i += 3, ++index) {  // rows 0, 3, 6
    SCOPED_TRACE("row " + std::to_string(i));
    view.setRecord(h.row(i));
    const sail::Image mine =
        view.render(renderer, camera, view.makeOverlay(h.info.controller, h.info.scenario));
    const sail::Image cli = sail::readPng((frames / sail::makeFrameName(index)).string());
    ASSERT_EQ(cli.width, mine.width);
    ASSERT_EQ(cli.height, mine.height);
    ASSERT_EQ(cli.rgba.size(), mine.rgba.size());
    std::size_t differing = 0;
    for (std::size_t k = 0; k < mine.rgba.size(); ++k) differing += cli.rgba[k] != mine.rgba[k];
    EXPECT_EQ(differing, 0u) << "bytes differing from the in-process render";
    rendered.push_back(mine);
  }
  EXPECT_FALSE(fs::exists(frames / sail::makeFrameName(3)));
  // The frames are of different states: the comparison above is not between blank images.
  ASSERT_EQ(rendered.size(), 3u);
  EXPECT_NE(rendered[0].rgba, rendered[1].rgba);
  EXPECT_NE(rendered[1].rgba, rendered[2].rgba);
}

TEST(SailRenderCli, ErrorsAreClearAndNonZero) {
  const fs::path dir = freshDir("cli_errors");
  std::string err;
  EXPECT_EQ(
      runCli("--run " + (dir / "nothing").string() + " --frames " + (dir / "f").string(), err), 1);
  EXPECT_NE(err.find("states.h5"), std::string::npos) << err;
  EXPECT_EQ(runCli("--bogus", err), 2);
  EXPECT_NE(err.find("unknown option '--bogus'"), std::string::npos) << err;
  EXPECT_EQ(runCli("--model x.h5 --mode 0 --out y.png", err), 2);
  EXPECT_NE(err.find("--mode = '0'"), std::string::npos) << err;
  sail::writeModalModel(paperMeshModel(), (dir / "m.h5").string());
  EXPECT_EQ(runCli("--model " + (dir / "m.h5").string() + " --mode 7 --out y.png", err), 1);
  EXPECT_NE(err.find("has modes 1..6"), std::string::npos) << err;
  EXPECT_EQ(runCli("--run " + dir.string() + " --frames f --width 9000", err), 2);
  EXPECT_NE(err.find("--width"), std::string::npos) << err;
}

// The camera mode and the colouring are enums with one name table each
// (sail/geometry/camera_mode.h, parseMembraneColoring): a near miss is a usage error with
// "did you mean".
TEST(SailRenderCli, ChoicesSuggestTheNearestName) {
  const fs::path dir = freshDir("cli_choices");
  std::string err;
  EXPECT_EQ(
      runCli("--run " + dir.string() + " --frames " + (dir / "f").string() + " --camera chace",
             err),
      2);
  EXPECT_NE(err.find("'chace' is not one of chase, track, fixed, body; did you mean 'chase'?"),
            std::string::npos)
      << err;
  EXPECT_EQ(sail::parseMembraneColoring("bands"), sail::MembraneColoring::Bands);
  try {
    sail::parseMembraneColoring("band");
    ADD_FAILURE() << "no exception";
  } catch (const sail::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("did you mean 'bands'?"), std::string::npos) << e.what();
  }
}

}  // namespace
