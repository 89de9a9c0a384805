#include "sail/render/frame_reporter.h"
#include "sail/common/errors.h"

#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <stdexcept>

extern char** environ;

namespace sail {

std::string makeFrameName(int index) {
  char name[32];
  std::snprintf(name, sizeof name, "frame_%06d.png", index);
  return name;
}

namespace {
// Checked before the base class sees it (Simbody's own check throws a SimTK exception).
SimTK::Real checkedInterval(SimTK::Real interval) {
  if (!(interval > 0) || !std::isfinite(interval))
    throw sail::InputError("FrameReporter: interval = " + sail::formatNumber(interval) +
                           " s must be finite and > 0");
  return interval;
}
}  // namespace

FrameReporter::FrameReporter(const SimTK::MultibodySystem& system, SimTK::Real interval,
                             const std::string& directory, const Camera& camera,
                             const RenderOptions& options)
    : SimTK::PeriodicEventReporter(checkedInterval(interval)),
      system_(system),
      directory_(directory),
      camera_(camera) {
  std::error_code ec;
  std::filesystem::create_directories(directory, ec);
  if (ec || !std::filesystem::is_directory(directory))
    throw sail::IoError("FrameReporter: cannot create frame directory '" + directory +
                        "': " + ec.message());
  renderer_ = std::make_unique<Renderer>(options);
}

FrameReporter::~FrameReporter() = default;

std::string FrameReporter::getFramePath(int index) const {
  return (std::filesystem::path(directory_) / makeFrameName(index)).string();
}

void FrameReporter::handleEvent(const SimTK::State& state) const {
  const Overlay overlay = overlay_ ? overlay_(state) : Overlay{};
  const std::vector<ColoredMesh> extra = extra_ ? extra_(state) : std::vector<ColoredMesh>{};
  Image image;
  if (state.getSystemStage() >= SimTK::Stage::Position) {
    image = renderer_->render(system_, state, camera_, overlay, extra);
  } else {
    SimTK::State copy = state;
    system_.realize(copy, SimTK::Stage::Position);
    image = renderer_->render(system_, copy, camera_, overlay, extra);
  }
  writePng(image, getFramePath(frames_));
  ++frames_;
}

bool isOnPath(const std::string& program) {
  const char* path = std::getenv("PATH");
  if (!path) return false;
  std::stringstream dirs(path);
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    if (dir.empty()) dir = ".";
    const std::string candidate = dir + "/" + program;
    if (::access(candidate.c_str(), X_OK) == 0 && !std::filesystem::is_directory(candidate))
      return true;
  }
  return false;
}

bool assembleMp4(const std::string& framesDir, const std::string& mp4Path, double fps) {
  if (!(fps > 0) || !std::isfinite(fps))
    throw sail::InputError("assembleMp4: fps = " + sail::formatNumber(fps) +
                           " must be finite and > 0");
  const std::string first = (std::filesystem::path(framesDir) / makeFrameName(0)).string();
  if (!std::filesystem::exists(first))
    throw sail::InputError("assembleMp4: no " + first + " (frames must start at 0)");
  if (!isOnPath("ffmpeg")) {
    std::cerr << "sail: ffmpeg is not on the PATH; no MP4 made, the PNG frames are kept in "
              << framesDir << "\n";
    return false;
  }
  const std::string pattern = (std::filesystem::path(framesDir) / "frame_%06d.png").string();
  char rate[32];
  std::snprintf(rate, sizeof rate, "%g", fps);
  // yuv420p for players; the pad filter makes odd frame sizes even, as H.264 needs.
  std::vector<std::string> args = {
      "ffmpeg", "-y",      "-loglevel", "error",   "-framerate",
      rate,     "-i",      pattern,     "-vf",     "pad=ceil(iw/2)*2:ceil(ih/2)*2",
      "-c:v",   "libx264", "-pix_fmt",  "yuv420p", "-crf",
      "20",     mp4Path};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  std::string command;
  for (const std::string& a : args) command += (command.empty() ? "" : " ") + a;
  if (posix_spawnp(&pid, "ffmpeg", nullptr, nullptr, argv.data(), environ) != 0)
    throw sail::IoError("assembleMp4: cannot start '" + command + "'");
  int status = 0;
  if (waitpid(pid, &status, 0) != pid || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw sail::IoError("assembleMp4: '" + command + "' failed (exit status " +
                        std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + ")");
  return true;
}

}  // namespace sail
