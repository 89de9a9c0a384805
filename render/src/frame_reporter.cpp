#include "sail/render/frame_reporter.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <stdexcept>

#include "sail/common/child_process.h"
#include "sail/common/errors.h"
#include "sail/common/files.h"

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

namespace {

// An MP4 file as ffmpeg's mp4 muxer writes it: non-empty, starting with an 'ftyp' box.
std::string checkMp4File(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return "ffmpeg wrote no file";
  std::ifstream in(path, std::ios::binary);
  if (!in) return "cannot open what ffmpeg wrote";
  char head[8] = {};
  in.read(head, sizeof head);
  if (in.gcount() == 0) return "it is empty (0 bytes)";
  if (in.gcount() < 8 || std::memcmp(head + 4, "ftyp", 4) != 0)
    return "it does not start with an MP4 'ftyp' box";
  return "";
}

}  // namespace

bool assembleMp4(const std::string& framesDir, const std::string& mp4Path, double fps) {
  if (!(fps > 0) || !std::isfinite(fps))
    throw sail::InputError("assembleMp4: fps = " + sail::formatNumber(fps) +
                           " must be finite and > 0");
  namespace fs = std::filesystem;
  const std::string first = (fs::path(framesDir) / makeFrameName(0)).string();
  if (!fs::exists(first))
    throw sail::InputError("assembleMp4: no " + first + " (frames must start at 0)");
  const std::string ffmpeg = sail::findProgram("ffmpeg");
  if (ffmpeg.empty()) {
    std::cerr << "sail: ffmpeg is not on the PATH; no MP4 made, the PNG frames are kept in "
              << framesDir << "\n";
    return false;
  }
  // ffmpeg runs in the frames folder with a relative input pattern, so no part of a path the
  // user chose is ever read as a pattern ('%' in a folder name) or a protocol ("x:"), and it
  // writes to a temporary name in the video's folder: the video is published by rename only
  // when ffmpeg exited 0 and wrote an MP4. An older video of that name stays until then.
  const fs::path out = fs::absolute(mp4Path);
  const fs::path tmp =
      out.parent_path() / ("." + out.filename().string() + ".tmp-" + std::to_string(::getpid()));
  char rate[32];
  std::snprintf(rate, sizeof rate, "%g", fps);
  // yuv420p for players; the pad filter makes odd frame sizes even, as H.264 needs.
  const std::vector<std::string> args = {ffmpeg,
                                         "-nostdin",
                                         "-y",
                                         "-loglevel",
                                         "error",
                                         "-framerate",
                                         rate,
                                         "-i",
                                         "frame_%06d.png",
                                         "-vf",
                                         "pad=ceil(iw/2)*2:ceil(ih/2)*2",
                                         "-c:v",
                                         "libx264",
                                         "-pix_fmt",
                                         "yuv420p",
                                         "-crf",
                                         "20",
                                         "-f",
                                         "mp4",
                                         "file:" + tmp.string()};
  sail::ProcessOptions options;
  options.workingDirectory = framesDir;
  std::error_code ec;
  sail::ProcessResult r;
  try {
    r = sail::runProcess(args, options);
  } catch (...) {
    fs::remove(tmp, ec);
    throw;
  }
  std::string problem;
  if (!r.succeeded())
    problem = "ffmpeg " + r.describe();
  else
    problem = checkMp4File(tmp.string());
  if (!problem.empty()) {
    fs::remove(tmp, ec);
    const std::string what =
        "assembleMp4: " + mp4Path + " not made (" + problem + ")" +
        (fs::exists(out, ec) ? "; the older video there is left as it was" : "");
    if (r.interrupted) throw sail::InterruptedError(r.interrupted, what);
    throw sail::IoError(what);
  }
  sail::publishFile(tmp.string(), out.string());
  return true;
}

}  // namespace sail
