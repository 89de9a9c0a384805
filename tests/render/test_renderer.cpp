// Tests of sail/render/renderer.h, sail/render/camera.h, sail/render/image.h, sail/render/overlay.h
// on generic Simbody geometry. Expected pixel positions come from the pinhole projection of the
// camera geometry (Camera::projectToPixel, checked here against a hand computation), compared with
// where GL's rasterizer actually put the pixels.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "sail/geometry/constants.h"
#include "sail/render/renderer.h"
#include "scratch_dir.h"

namespace {

using SimTK::Vec3;
namespace fs = std::filesystem;

// One scratch folder per test (tests/support/scratch_dir.h): ctest runs them in parallel.
std::string tempPath(const std::string& name) { return sail::test::scratchFile(name); }

template <typename F>
std::string messageOf(F&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "<no exception>";
}

/// A free body carrying decorations, plus Ground decorations, in one small system.
struct TestSystem {
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter{system};
  SimTK::MobilizedBody::Free body{
      matter.Ground(), SimTK::Transform(),
      SimTK::Body::Rigid(SimTK::MassProperties(1, Vec3(0), SimTK::Inertia(1))), SimTK::Transform()};
  SimTK::State state;
  TestSystem() { matter.setShowDefaultGeometry(false); }  // no automatic body frames
  void finish() {
    state = system.realizeTopology();
    system.realize(state, SimTK::Stage::Position);
  }
};

/// Pixels that differ from \p background by more than \p tol in any channel: count and
/// centroid (pixel centres at x + 0.5).
struct Blob {
  int count = 0;
  double cx = 0, cy = 0;
  int xmin = 1 << 30, xmax = -1, ymin = 1 << 30, ymax = -1;
};

Blob findBlob(const sail::Image& im, const sail::Image& background, int tol = 12) {
  Blob b;
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) {
      const auto* p = im.pixel(x, y);
      const auto* q = background.pixel(x, y);
      bool differs = false;
      for (int c = 0; c < 3; ++c) differs = differs || std::abs(int(p[c]) - int(q[c])) > tol;
      if (!differs) continue;
      ++b.count;
      b.cx += x + 0.5;
      b.cy += y + 0.5;
      b.xmin = std::min(b.xmin, x);
      b.xmax = std::max(b.xmax, x);
      b.ymin = std::min(b.ymin, y);
      b.ymax = std::max(b.ymax, y);
    }
  if (b.count > 0) {
    b.cx /= b.count;
    b.cy /= b.count;
  }
  return b;
}

sail::Camera makeCamera(int w = 320, int h = 240) {
  sail::Camera cam;
  cam.setImageSize(w, h)
      .setFieldOfView(50.0 * sail::kPi / 180)
      .setLookAt(Vec3(4, -6, 3), Vec3(0, 0, 0), Vec3(0, 0, 1));
  return cam;
}

sail::Image renderEmpty(sail::Renderer& r, const sail::Camera& cam) {
  TestSystem t;
  t.finish();
  return r.render(t.system, t.state, cam);
}

// ---- camera ------------------------------------------------------------------------------

TEST(Camera, ProjectionMatchesHandComputation) {
  // Camera on the -y axis looking at the origin, z up: x_image = +x_I, up = +z_I.
  sail::Camera cam;
  cam.setImageSize(400, 300).setFieldOfView(sail::kPi / 2).setLookAt(Vec3(0, -10, 0), Vec3(0));
  const sail::CameraPose pose = cam.getGroundPose();
  // f = (h/2) / tan(45 deg) = 150 px; a point 2 m right and 1 m up at depth 10 m.
  const Vec3 px = cam.projectToPixel(pose, Vec3(2, 0, 1));
  EXPECT_NEAR(px[0], 200 + 150 * 0.2, 1e-9);
  EXPECT_NEAR(px[1], 150 - 150 * 0.1, 1e-9);
  EXPECT_NEAR(px[2], 10, 1e-12);
  EXPECT_LT(cam.projectToPixel(pose, Vec3(0, -20, 0))[2], 0);  // behind the camera
}

TEST(Camera, InvalidParametersNameParameterValueAndRange) {
  sail::Camera cam;
  EXPECT_NE(messageOf([&] { cam.setImageSize(0, 720); }).find("width = 0 px outside [1, 8192]"),
            std::string::npos);
  EXPECT_NE(
      messageOf([&] { cam.setImageSize(1280, 8193); }).find("height = 8193 px outside [1, 8192]"),
      std::string::npos);
  EXPECT_NE(messageOf([&] { cam.setImageSize(-5, 10); }).find("width = -5"), std::string::npos);
  EXPECT_NE(messageOf([&] { cam.setFieldOfView(0); }).find("outside (0, pi) rad"),
            std::string::npos);
  EXPECT_NE(messageOf([&] { cam.setFieldOfView(sail::kPi); }).find("(0, 180) deg"),
            std::string::npos);
  EXPECT_THROW(cam.setFieldOfView(std::nan("")), std::invalid_argument);
  EXPECT_NE(messageOf([&] { cam.setLookAt(Vec3(1, 2, 3), Vec3(1, 2, 3)); }).find("must differ"),
            std::string::npos);
  EXPECT_NE(
      messageOf([&] { cam.setLookAt(Vec3(0, 0, 5), Vec3(0), Vec3(0, 0, 1)); }).find("not parallel"),
      std::string::npos);
  EXPECT_THROW(sail::Camera::makeSailView(-150), std::invalid_argument);
  // A failed setter leaves the camera as it was.
  EXPECT_EQ(cam.getWidth(), 1280);
  EXPECT_EQ(cam.getHeight(), 720);
  sail::RenderOptions tooFine;
  tooFine.supersample = 5;  // valid: 1..4
  EXPECT_THROW(sail::Renderer{tooFine}, std::invalid_argument);
}

TEST(Camera, DefaultTrackingViewSeesTheSailAtAnyAttitude) {
  const double side = 150, L = side / std::sqrt(2.0);
  const sail::Camera cam = sail::Camera::makeSailView(side, sail::Camera::Mode::TrackBody);
  const sail::CameraPose pose{cam.getPosition(), cam.getTarget(), cam.getUp()};  // body at 0
  SimTK::Random::Uniform random(-1, 1);
  random.setSeed(7);
  for (int trial = 0; trial < 200; ++trial) {
    const SimTK::Rotation R(random.getValue() * sail::kPi,
                            Vec3(random.getValue(), random.getValue(), random.getValue()));
    for (const Vec3& tip : {Vec3(L, 0, 0), Vec3(0, L, 0), Vec3(-L, 0, 0), Vec3(0, -L, 0)}) {
      const Vec3 px = cam.projectToPixel(pose, R * tip);
      EXPECT_GT(px[0], 0);
      EXPECT_LT(px[0], cam.getWidth());
      EXPECT_GT(px[1], 0);
      EXPECT_LT(px[1], cam.getHeight());
    }
  }
}

TEST(Camera, DefaultSailViewSeesTheWholeSail) {
  const double side = 150;
  const sail::Camera cam = sail::Camera::makeSailView(side, sail::Camera::Mode::FollowBody);
  EXPECT_EQ(cam.getWidth(), 1280);
  EXPECT_EQ(cam.getHeight(), 720);
  const double L = side / std::sqrt(2.0);
  for (const Vec3& tip : {Vec3(L, 0, 0), Vec3(0, L, 0), Vec3(-L, 0, 0), Vec3(0, -L, 0)}) {
    const Vec3 px = cam.projectToPixel(cam.getGroundPose(), tip);
    EXPECT_GT(px[0], 0.05 * cam.getWidth());
    EXPECT_LT(px[0], 0.95 * cam.getWidth());
    EXPECT_GT(px[1], 0.1 * cam.getHeight());
    EXPECT_LT(px[1], 0.9 * cam.getHeight());
  }
}

// ---- images and PNG ----------------------------------------------------------------------

TEST(Renderer, FrameIsValidPngOfAskedSizeAndNotBlank) {
  TestSystem t;
  t.matter.Ground().addBodyDecoration(SimTK::Transform(),
                                      SimTK::DecorativeBrick(Vec3(1, 0.8, 0.5)));
  t.finish();
  sail::Renderer r;
  const sail::Camera cam = makeCamera(333, 211);  // odd sizes catch stride mistakes
  const sail::Image im = r.render(t.system, t.state, cam);
  const std::string path = tempPath("brick.png");
  sail::writePng(im, path);
  const sail::Image back = sail::readPng(path);
  ASSERT_EQ(back.width, 333);
  ASSERT_EQ(back.height, 211);
  EXPECT_EQ(back.rgba, im.rgba);  // lossless round trip
  const Blob b = findBlob(back, renderEmpty(r, cam));
  EXPECT_GT(b.count, 2000);  // a 2 m brick at 7 m fills a good part of the frame
  EXPECT_THROW(sail::readPng(tempPath("missing.png")), std::runtime_error);
  EXPECT_THROW(sail::writePng(sail::Image(), path), std::invalid_argument);
  EXPECT_THROW(sail::writePng(im, path, 10), std::invalid_argument);
}

// ---- where things land -------------------------------------------------------------------

TEST(Renderer, SphereCentroidIsAtItsProjection) {
  sail::Renderer r;
  const sail::Camera cam = makeCamera(320, 240);
  const sail::Image background = renderEmpty(r, cam);
  for (const Vec3& p : {Vec3(0), Vec3(1.5, 0.5, 1.0), Vec3(-2, 1, -0.5)}) {
    TestSystem t;
    t.matter.Ground().addBodyDecoration(SimTK::Transform(p), SimTK::DecorativeSphere(0.15));
    t.finish();
    const Blob b = findBlob(r.render(t.system, t.state, cam), background);
    const Vec3 px = cam.projectToPixel(cam.getGroundPose(), p);
    ASSERT_GT(b.count, 20) << p;
    // A small sphere projects to a near-circle centred on its centre's image.
    EXPECT_NEAR(b.cx, px[0], 1.0) << p;
    EXPECT_NEAR(b.cy, px[1], 1.0) << p;
  }
}

TEST(Renderer, BodyFixedGeometryFollowsTheBodyTransform) {
  sail::Renderer r;
  const sail::Camera cam = makeCamera(320, 240);
  const sail::Image background = renderEmpty(r, cam);
  const Vec3 p_BS(1.0, 0.0, 0.5);  // sphere offset in the body frame
  TestSystem t;
  t.body.addBodyDecoration(SimTK::Transform(p_BS), SimTK::DecorativeSphere(0.12));
  t.finish();
  t.body.setQToFitTransform(t.state, SimTK::Transform(SimTK::Rotation(sail::kPi / 2, SimTK::ZAxis),
                                                      Vec3(0.3, -0.2, 0.1)));
  t.system.realize(t.state, SimTK::Stage::Position);
  // Independent of Simbody: Rz(90 deg) (1, 0, 0.5) + (0.3, -0.2, 0.1) = (0.3, 0.8, 0.6).
  const Vec3 p_IS(0.3, 0.8, 0.6);
  const Blob b = findBlob(r.render(t.system, t.state, cam), background);
  const Vec3 px = cam.projectToPixel(cam.getGroundPose(), p_IS);
  EXPECT_NEAR(b.cx, px[0], 1.0);
  EXPECT_NEAR(b.cy, px[1], 1.0);
}

TEST(Renderer, FollowBodyCameraSeesTheBodyStill) {
  sail::Renderer r;
  TestSystem t;
  t.body.addBodyDecoration(SimTK::Transform(), SimTK::DecorativeBrick(Vec3(0.6, 0.3, 0.1)));
  t.finish();
  sail::Camera cam = makeCamera(200, 150);
  cam.setMode(sail::Camera::Mode::FollowBody, t.body.getMobilizedBodyIndex());
  const sail::Image bg = renderEmpty(r, makeCamera(200, 150));
  const Blob still = findBlob(r.render(t.system, t.state, cam), bg);
  t.body.setQToFitTransform(t.state,
                            SimTK::Transform(SimTK::Rotation(0.7, Vec3(1, 2, 3)), Vec3(5, 1, -2)));
  t.system.realize(t.state, SimTK::Stage::Position);
  const Blob moved = findBlob(r.render(t.system, t.state, cam), bg);
  ASSERT_GT(still.count, 150);
  EXPECT_NEAR(moved.cx, still.cx, 0.3);
  EXPECT_NEAR(moved.cy, still.cy, 0.3);
  EXPECT_NEAR(moved.count, still.count, 0.01 * still.count);
  // With the camera fixed in Ground instead, the same motion moves the brick off centre.
  const Blob fixedCam = findBlob(r.render(t.system, t.state, makeCamera(200, 150)), bg);
  EXPECT_GT(std::hypot(fixedCam.cx - still.cx, fixedCam.cy - still.cy), 20.0);
}

TEST(Renderer, TrackBodyCameraKeepsGroundOrientation) {
  sail::Renderer r;
  TestSystem t;
  t.body.addBodyDecoration(SimTK::Transform(), SimTK::DecorativeSphere(0.2));
  t.finish();
  sail::Camera cam = makeCamera(200, 150);
  cam.setMode(sail::Camera::Mode::TrackBody, t.body.getMobilizedBodyIndex());
  t.body.setQToFitTransform(t.state, SimTK::Transform(Vec3(100, -50, 20)));
  t.system.realize(t.state, SimTK::Stage::Position);
  const sail::CameraPose pose = cam.calcPose(t.matter, t.state);
  EXPECT_NEAR((pose.p_IT - Vec3(100, -50, 20)).norm(), 0, 1e-12);
  EXPECT_NEAR((pose.p_IC - Vec3(104, -56, 23)).norm(), 0, 1e-12);
  const Blob b = findBlob(r.render(t.system, t.state, cam), renderEmpty(r, makeCamera(200, 150)));
  EXPECT_NEAR(b.cx, 100.0, 1.0);  // the target is the image centre
  EXPECT_NEAR(b.cy, 75.0, 1.0);
}

// ---- determinism and change --------------------------------------------------------------

TEST(Renderer, SameStateRendersIdenticallyTwice) {
  TestSystem t;
  t.body.addBodyDecoration(SimTK::Transform(),
                           SimTK::DecorativeBrick(Vec3(1, 0.4, 0.1)).setColor(Vec3(0.9, 0.6, 0.1)));
  t.matter.Ground().addBodyDecoration(SimTK::Transform(Vec3(0, 0, 1)),
                                      SimTK::DecorativeSphere(0.5).setOpacity(0.5));
  t.finish();
  sail::Renderer r1, r2;
  const sail::Camera cam = makeCamera(256, 160);
  sail::Overlay ov;
  ov.caption = {"t = 1.0 s"};
  ov.legend = sail::Legend{-1, 1, "w [m]", {}};
  const sail::Image a = r1.render(t.system, t.state, cam, ov);
  const sail::Image b = r1.render(t.system, t.state, cam, ov);
  const sail::Image c = r2.render(t.system, t.state, cam, ov);  // a fresh context too
  EXPECT_EQ(a.rgba, b.rgba);
  EXPECT_EQ(a.rgba, c.rgba);
}

/// A "vane": a thin plate on a pin joint about Ground x, rendered at angle \p angle.
sail::Image renderVane(sail::Renderer& r, const sail::Camera& cam, double angle) {
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter(system);
  matter.setShowDefaultGeometry(false);
  SimTK::MobilizedBody::Pin vane(
      matter.Ground(), SimTK::Transform(SimTK::Rotation(sail::kPi / 2, SimTK::YAxis)),
      SimTK::Body::Rigid(SimTK::MassProperties(1, Vec3(0), SimTK::Inertia(1))),
      SimTK::Transform(SimTK::Rotation(sail::kPi / 2, SimTK::YAxis)));
  vane.addBodyDecoration(
      SimTK::Transform(),
      SimTK::DecorativeBrick(Vec3(0.05, 1.2, 0.8)).setColor(Vec3(0.8, 0.8, 0.9)));
  SimTK::State s = system.realizeTopology();
  vane.setAngle(s, angle);
  system.realize(s, SimTK::Stage::Position);
  return r.render(system, s, cam);
}

TEST(Renderer, DifferentVaneAngleChangesTheVanePixelsOnly) {
  sail::Renderer r;
  const sail::Camera cam = makeCamera(240, 180);
  const sail::Image bg = renderEmpty(r, cam);
  const sail::Image a = renderVane(r, cam, 0.0), a2 = renderVane(r, cam, 0.0);
  const sail::Image b = renderVane(r, cam, 0.6);
  EXPECT_EQ(a.rgba, a2.rgba);
  const Blob va = findBlob(a, bg), vb = findBlob(b, bg), diff = findBlob(b, a, 0);
  ASSERT_GT(va.count, 500);
  ASSERT_GT(vb.count, 500);
  EXPECT_GT(diff.count, 200);
  // Every changed pixel is inside the union of the two vane silhouettes' boxes.
  EXPECT_GE(diff.xmin, std::min(va.xmin, vb.xmin) - 1);
  EXPECT_LE(diff.xmax, std::max(va.xmax, vb.xmax) + 1);
  EXPECT_GE(diff.ymin, std::min(va.ymin, vb.ymin) - 1);
  EXPECT_LE(diff.ymax, std::max(va.ymax, vb.ymax) + 1);
}

// ---- geometry kinds, properties and errors -----------------------------------------------

TEST(Renderer, EveryGeometryKindDrawsSomething) {
  sail::Renderer r;
  const sail::Camera cam = makeCamera(160, 120);
  const sail::Image bg = renderEmpty(r, cam);
  SimTK::PolygonalMesh tetra;
  tetra.addVertex(Vec3(0, 0, 0));
  tetra.addVertex(Vec3(1, 0, 0));
  tetra.addVertex(Vec3(0, 1, 0));
  tetra.addVertex(Vec3(0, 0, 1));
  for (const auto& f : {std::array<int, 3>{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}}) {
    SimTK::Array_<int> face(f.begin(), f.end());
    tetra.addFace(face);
  }
  const std::vector<std::pair<std::string, SimTK::DecorativeGeometry>> kinds = {
      {"point", SimTK::DecorativePoint(Vec3(0)).setLineThickness(3)},
      {"line", SimTK::DecorativeLine(Vec3(-1, 0, 0), Vec3(1, 0, 0))},
      {"brick", SimTK::DecorativeBrick(Vec3(0.5))},
      {"cylinder", SimTK::DecorativeCylinder(0.4, 0.6)},
      {"circle", SimTK::DecorativeCircle(0.6)},
      {"sphere", SimTK::DecorativeSphere(0.5)},
      {"ellipsoid", SimTK::DecorativeEllipsoid(Vec3(0.8, 0.4, 0.3))},
      {"frame", SimTK::DecorativeFrame(1.0)},
      {"text", SimTK::DecorativeText("Hi")},
      {"screen text", SimTK::DecorativeText("caption").setIsScreenText(true)},
      {"mesh", SimTK::DecorativeMesh(tetra)},
      {"torus", SimTK::DecorativeTorus(0.6, 0.15)},
      {"arrow", SimTK::DecorativeArrow(Vec3(0), Vec3(0, 0, 1.5), 0.4)},
      {"cone", SimTK::DecorativeCone(Vec3(0), SimTK::UnitVec3(0, 0, 1), 1.0, 0.4)},
  };
  for (const auto& [name, g] : kinds) {
    SimTK::Array_<SimTK::DecorativeGeometry> list;
    list.push_back(g);
    TestSystem t;
    t.finish();
    const Blob b = findBlob(r.renderGeometry(list, t.matter, t.state, cam), bg);
    EXPECT_GT(b.count, 4) << name;
  }
}

TEST(Renderer, RepresentationOpacityAndHide) {
  sail::Renderer r;
  const sail::Camera cam = makeCamera(400, 300);
  const sail::Image bg = renderEmpty(r, cam);
  TestSystem t;
  t.finish();
  auto render = [&](const SimTK::DecorativeGeometry& g) {
    SimTK::Array_<SimTK::DecorativeGeometry> list;
    list.push_back(g);
    return r.renderGeometry(list, t.matter, t.state, cam);
  };
  SimTK::DecorativeSphere sphere(1.0);
  sphere.setColor(Vec3(1, 0, 0));
  const Blob surface = findBlob(render(sphere), bg);
  SimTK::DecorativeSphere wire = sphere;
  wire.setRepresentation(SimTK::DecorativeGeometry::DrawWireframe);
  const Blob wireframe = findBlob(render(wire), bg);
  SimTK::DecorativeSphere points = sphere;
  points.setRepresentation(SimTK::DecorativeGeometry::DrawPoints);
  const Blob pointCloud = findBlob(render(points), bg);
  SimTK::DecorativeSphere hidden = sphere;
  hidden.setRepresentation(SimTK::DecorativeGeometry::Hide);
  EXPECT_EQ(render(hidden).rgba, bg.rgba);
  EXPECT_GT(wireframe.count, 50);
  EXPECT_LT(wireframe.count, surface.count);
  EXPECT_GT(pointCloud.count, 20);
  EXPECT_LT(pointCloud.count, wireframe.count);
  // A half-opaque red disc (one layer) over the background at the image centre: half-way.
  SimTK::DecorativeCircle disc(1.0);
  disc.setColor(Vec3(1, 0, 0));
  SimTK::DecorativeCircle glass = disc;
  glass.setOpacity(0.5);
  const sail::Image opaque = render(disc), translucent = render(glass);
  const int cx = 200, cy = 150;
  const double expected = 0.5 * opaque.pixel(cx, cy)[0] + 0.5 * bg.pixel(cx, cy)[0];
  EXPECT_NEAR(translucent.pixel(cx, cy)[0], expected, 4.0);  // 8-bit alpha and rounding
  // Scale factors: a sphere scaled by 2 covers about 4 times the pixels of radius 0.5.
  SimTK::DecorativeSphere small(0.5), scaled(0.5);
  scaled.setScale(2.0);
  const Blob s1 = findBlob(render(small), bg), s2 = findBlob(render(scaled), bg);
  const Blob s3 = findBlob(render(SimTK::DecorativeSphere(1.0)), bg);
  EXPECT_EQ(s2.count, s3.count);
  EXPECT_NEAR(double(s2.count) / s1.count, 4.0, 0.4);
}

TEST(Renderer, ColoredMeshDrawsPerVertexColours) {
  sail::Renderer r;
  sail::Camera cam;
  cam.setImageSize(200, 200).setLookAt(Vec3(0, 0, 10), Vec3(0), Vec3(0, 1, 0));
  TestSystem t;
  t.finish();
  sail::ColoredMesh m;
  m.p_I = {Vec3(-2, -2, 0), Vec3(2, -2, 0), Vec3(2, 2, 0), Vec3(-2, 2, 0)};
  m.color = {{1, 0, 0}, {1, 0, 0}, {0, 0, 1}, {0, 0, 1}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  const sail::Image im = r.renderGeometry({}, t.matter, t.state, cam, {}, {m});
  // Bottom of the image (y = -2 side) red-dominant, top blue-dominant.
  const auto* bottom = im.pixel(100, 140);
  const auto* top = im.pixel(100, 60);
  EXPECT_GT(bottom[0], bottom[2]);
  EXPECT_GT(top[2], top[0]);
  m.color.pop_back();
  EXPECT_THROW(r.renderGeometry({}, t.matter, t.state, cam, {}, {m}), std::invalid_argument);
}

TEST(Renderer, OverlayCaptionAndLegendDrawInTheirCorners) {
  sail::Renderer r;
  const sail::Camera cam = makeCamera(640, 360);
  const sail::Image bg = renderEmpty(r, cam);
  TestSystem t;
  t.finish();
  sail::Overlay ov;
  ov.caption = {"t = 3.0 s", "controller: attitude"};
  const Blob caption = findBlob(r.render(t.system, t.state, cam, ov), bg);
  EXPECT_LT(caption.xmax, 320);
  EXPECT_LT(caption.ymax, 120);
  sail::Overlay lg;
  lg.legend = sail::Legend{-0.5, 2.0, "w [m]", {}};
  const sail::Image legendImage = r.render(t.system, t.state, cam, lg);
  const Blob legend = findBlob(legendImage, bg);
  EXPECT_GT(legend.xmin, 480);
  // The bar's top is the vmax colour and its bottom the vmin colour of the colormap.
  const sail::Rgb top = sail::calcLegendColor(2.0, -0.5, 2.0);
  const sail::Rgb bottom = sail::calcLegendColor(-0.5, -0.5, 2.0);
  ASSERT_NE(top, bottom);
  auto firstRowOf = [&](const sail::Rgb& c, bool fromTop) {
    for (int i = 0; i < legendImage.height; ++i) {
      const int y = fromTop ? i : legendImage.height - 1 - i;
      for (int x = 480; x < legendImage.width; ++x) {
        const auto* p = legendImage.pixel(x, y);
        if (p[0] == std::lround(255 * c[0]) && p[1] == std::lround(255 * c[1]) &&
            p[2] == std::lround(255 * c[2]))
          return y;
      }
    }
    return -1;
  };
  const int topRow = firstRowOf(top, true), bottomRow = firstRowOf(bottom, false);
  ASSERT_GE(topRow, 0);
  ASSERT_GE(bottomRow, 0);
  EXPECT_GT(bottomRow - topRow, 100);  // the bar is 45 % of 360 px tall
  lg.legend->vmin = 3.0;
  EXPECT_THROW(r.render(t.system, t.state, cam, lg), std::invalid_argument);
}

TEST(Renderer, ErrorsNameTheProblem) {
  sail::Renderer r;
  TestSystem t;
  t.body.addBodyDecoration(SimTK::Transform(), SimTK::DecorativeSphere(0.2));
  t.state = t.system.realizeTopology();  // not realized to Position
  EXPECT_NE(messageOf([&] { r.render(t.system, t.state, makeCamera()); }).find("Position"),
            std::string::npos);
  t.system.realize(t.state, SimTK::Stage::Position);
  SimTK::Array_<SimTK::DecorativeGeometry> list;
  list.push_back(SimTK::DecorativeSphere(0.2).setBodyId(7));
  EXPECT_NE(
      messageOf([&] { r.renderGeometry(list, t.matter, t.state, makeCamera()); }).find("body id 7"),
      std::string::npos);
  list.clear();
  list.push_back(SimTK::DecorativeMeshFile("/nonexistent/vane.obj"));
  EXPECT_NE(
      messageOf([&] { r.renderGeometry(list, t.matter, t.state, makeCamera()); }).find("vane.obj"),
      std::string::npos);
}

}  // namespace
