#pragma once
/// \file frame_reporter.h
/// Frames during a run: a Simbody PeriodicEventReporter that renders the system every
/// interval to `<directory>/frame_000123.png`, and MP4 assembly with ffmpeg (docs/theory.md section
/// 8).

#include <Simbody.h>

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "sail/render/camera.h"
#include "sail/render/overlay.h"
#include "sail/render/renderer.h"

namespace sail {

/// Renders \p system at a fixed interval of simulation time and writes numbered PNGs.
/// Add it with system.addEventReporter(new FrameReporter(...)) (the system takes ownership).
/// The frame index counts up from 0 per reporter; files are
/// `<directory>/frame_%06d.png`, each written atomically (temporary name, then rename).
class FrameReporter : public SimTK::PeriodicEventReporter {
 public:
  /// Caption and legend for one State (called for every frame).
  using OverlayFunction = std::function<Overlay(const SimTK::State&)>;
  /// Extra per-vertex-coloured meshes for one State.
  using ExtraFunction = std::function<std::vector<ColoredMesh>(const SimTK::State&)>;

  /// \p interval [s] > 0 of simulation time between frames. \p directory is created if
  /// missing (sail::IoError naming it if that fails). sail::InputError for a bad
  /// interval.
  FrameReporter(const SimTK::MultibodySystem& system, SimTK::Real interval,
                const std::string& directory, const Camera& camera,
                const RenderOptions& options = {});
  ~FrameReporter() override;

  void setOverlayFunction(OverlayFunction f) { overlay_ = std::move(f); }
  void setExtraFunction(ExtraFunction f) { extra_ = std::move(f); }
  /// The camera used for the following frames (e.g. a scenario moving it explicitly).
  void setCamera(const Camera& camera) { camera_ = camera; }

  /// Renders and writes one frame (the State is realized to Position at least; a copy is
  /// realized if the reporter receives a lower stage).
  void handleEvent(const SimTK::State& state) const override;

  int getNumFramesWritten() const { return frames_; }
  const std::string& getDirectory() const { return directory_; }
  /// Path of frame \p index: `<directory>/frame_<index, 6 digits>.png`.
  std::string getFramePath(int index) const;

 private:
  const SimTK::MultibodySystem& system_;
  std::string directory_;
  Camera camera_;
  OverlayFunction overlay_;
  ExtraFunction extra_;
  // handleEvent is const in Simbody's interface; the renderer (a GL context) and the frame
  // counter are output resources of the reporter, not part of the simulation State.
  mutable std::unique_ptr<Renderer> renderer_;
  mutable int frames_ = 0;
};

/// Name of frame \p index: "frame_000123.png".
std::string makeFrameName(int index);

/// Assembles `<framesDir>/frame_%06d.png` into an H.264 MP4 at \p fps [1/s] with ffmpeg.
/// ffmpeg runs in \p framesDir with the relative pattern `frame_%06d.png` (no path is ever a
/// pattern: `%`, spaces and quotes in folder names are fine) and writes a temporary file
/// beside \p mp4Path, which is renamed to \p mp4Path only when ffmpeg exited 0 and wrote an
/// MP4; an older file at \p mp4Path is untouched until then. Returns false (and writes a note
/// to stderr that the frames are kept) when ffmpeg is not on the PATH. Throws
/// sail::InterruptedError when SIGINT/SIGTERM reached this process during the encoding (the
/// signal is passed on to ffmpeg, the temporary removed), sail::IoError naming the video and
/// ffmpeg's exit status when it failed (nothing published), and sail::InputError for
/// fps <= 0 or a directory without frame_000000.png.
bool assembleMp4(const std::string& framesDir, const std::string& mp4Path, double fps = 25.0);

}  // namespace sail
