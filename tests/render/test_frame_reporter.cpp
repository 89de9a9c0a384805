// Tests of sail/render/frame_reporter.h: frames at the requested interval during a Simbody run,
// their names and content, and MP4 assembly with and without ffmpeg on the PATH.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "sail/common/child_process.h"
#include "sail/render/frame_reporter.h"

namespace {

namespace fs = std::filesystem;
using SimTK::Vec3;

fs::path freshDir(const std::string& name) {
  // Unique per test and per process (two suites in one build tree never share it).
  const fs::path dir = fs::path(SAIL_BINARY_DIR) / "tests" / "render_tmp" /
                       (name + "-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  return dir;
}

/// A torque-free body spinning about Ground z at 1 rad/s, with an off-axis brick.
struct Spinner {
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter{system};
  SimTK::MobilizedBody::Pin body{
      matter.Ground(), SimTK::Transform(),
      SimTK::Body::Rigid(SimTK::MassProperties(1, Vec3(0), SimTK::Inertia(1))), SimTK::Transform()};
  Spinner() {
    matter.setShowDefaultGeometry(false);
    body.addBodyDecoration(SimTK::Transform(Vec3(1, 0, 0)),
                           SimTK::DecorativeBrick(Vec3(0.5, 0.2, 0.2)));
  }
};

sail::Camera smallCamera() {
  sail::Camera c;
  c.setImageSize(96, 64).setLookAt(Vec3(0, -5, 3), Vec3(0));
  return c;
}

TEST(FrameReporter, WritesNumberedFramesAtTheInterval) {
  const fs::path dir = freshDir("frames_run");
  Spinner sp;
  const double interval = 0.25, duration = 1.0;
  auto* reporter = new sail::FrameReporter(sp.system, interval, dir.string(), smallCamera());
  std::vector<double> times;
  reporter->setOverlayFunction([&](const SimTK::State& s) {
    times.push_back(s.getTime());
    return sail::Overlay{};
  });
  sp.system.addEventReporter(reporter);
  SimTK::State s = sp.system.realizeTopology();
  sp.body.setRate(s, 1.0);
  SimTK::RungeKuttaMersonIntegrator integ(sp.system);
  SimTK::TimeStepper ts(sp.system, integ);
  ts.initialize(s);
  ts.stepTo(duration);

  ASSERT_GE(times.size(), 4u);
  for (std::size_t i = 1; i < times.size(); ++i)
    EXPECT_NEAR(times[i] - times[i - 1], interval, 1e-9);
  for (double t : times) EXPECT_NEAR(std::remainder(t, interval), 0.0, 1e-9);
  EXPECT_EQ(reporter->getNumFramesWritten(), static_cast<int>(times.size()));
  for (int i = 0; i < reporter->getNumFramesWritten(); ++i) {
    const fs::path f = dir / sail::makeFrameName(i);
    ASSERT_TRUE(fs::exists(f)) << f;
    const sail::Image im = sail::readPng(f.string());
    EXPECT_EQ(im.width, 96);
    EXPECT_EQ(im.height, 64);
  }
  EXPECT_FALSE(fs::exists(dir / sail::makeFrameName(reporter->getNumFramesWritten())));
  // The body turned by 0.25 rad between frames, so consecutive frames differ.
  EXPECT_NE(sail::readPng((dir / sail::makeFrameName(0)).string()).rgba,
            sail::readPng((dir / sail::makeFrameName(1)).string()).rgba);
  EXPECT_EQ(sail::makeFrameName(123), "frame_000123.png");
}

TEST(FrameReporter, BadIntervalAndDirectory) {
  Spinner sp;
  EXPECT_THROW(sail::FrameReporter(sp.system, 0.0, freshDir("x").string(), smallCamera()),
               std::invalid_argument);
  const fs::path file = freshDir("a_file");
  fs::create_directories(file.parent_path());
  std::ofstream(file.string()) << "x";
  EXPECT_THROW(sail::FrameReporter(sp.system, 0.1, (file / "sub").string(), smallCamera()),
               std::runtime_error);
}

/// Writes \p n frames of a moving sphere into \p dir.
void writeFrames(const fs::path& dir, int n) {
  fs::create_directories(dir);
  sail::Renderer r;
  Spinner sp;
  SimTK::State s = sp.system.realizeTopology();
  for (int i = 0; i < n; ++i) {
    sp.body.setAngle(s, 0.3 * i);
    sp.system.realize(s, SimTK::Stage::Position);
    sail::writePng(r.render(sp.system, s, smallCamera()), (dir / sail::makeFrameName(i)).string());
  }
}

TEST(AssembleMp4, WithoutFfmpegKeepsFramesAndReturnsFalse) {
  const fs::path dir = freshDir("frames_noffmpeg");
  writeFrames(dir, 3);
  const std::string oldPath = std::getenv("PATH") ? std::getenv("PATH") : "";
  const fs::path empty = freshDir("empty_path_dir");
  fs::create_directories(empty);
  setenv("PATH", empty.c_str(), 1);
  EXPECT_TRUE(sail::findProgram("ffmpeg").empty());
  testing::internal::CaptureStderr();
  const bool made = sail::assembleMp4(dir.string(), (dir / "out.mp4").string(), 10);
  const std::string err = testing::internal::GetCapturedStderr();
  setenv("PATH", oldPath.c_str(), 1);
  EXPECT_FALSE(made);
  EXPECT_NE(err.find("ffmpeg is not on the PATH"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir / "out.mp4"));
  EXPECT_TRUE(fs::exists(dir / sail::makeFrameName(2)));
  EXPECT_THROW(sail::assembleMp4(dir.string(), "x.mp4", 0), std::invalid_argument);
  EXPECT_THROW(sail::assembleMp4(freshDir("no_frames").string(), "x.mp4"), std::invalid_argument);
}

TEST(AssembleMp4, WithFfmpegMakesAVideo) {
  if (sail::findProgram("ffmpeg").empty()) GTEST_SKIP() << "ffmpeg not installed";
  const fs::path dir = freshDir("frames_ffmpeg");
  writeFrames(dir, 5);
  const fs::path mp4 = dir / "run.mp4";
  ASSERT_TRUE(sail::assembleMp4(dir.string(), mp4.string(), 10));
  ASSERT_TRUE(fs::exists(mp4));
  EXPECT_GT(fs::file_size(mp4), 500u);
}

}  // namespace
