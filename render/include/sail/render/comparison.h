#pragma once
/// \file comparison.h
/// The paper's result in one video: several runs of the same maneuver (one per controller)
/// side by side with synchronized time, each with its sail seen by the chase camera, and below
/// them strip charts of the principal attitude error and the b1-tip elastic velocity with a
/// moving time cursor. Frames are rendered by several processes in parallel (fork after the
/// data is read, one OSMesa context each); the MP4 is assembled with ffmpeg.

#include <string>
#include <vector>

#include "sail/render/image.h"
#include "sail/render/sail_view.h"

namespace sail {

/// One run folder: `states.h5` and `timeseries.csv` written by the scenario runner.
struct ComparisonRun {
  std::string dir;
  std::string label;  ///< empty: the controller named in states.h5
};

struct ComparisonOptions {
  int width = 1280, height = 720;  ///< [px] frame size, each in [320, 8192] x [240, 8192]
  int frames = 84;                 ///< frames, evenly spaced over the common time span, >= 2
  int jobs = 0;                    ///< rendering processes, 0 = number of online CPUs
  int supersample = 2;             ///< anti-aliasing of the sail panels, 1..4
  double scale = 0;                ///< deflection exaggeration, 0 = automatic (all runs alike)
  std::string model;               ///< model file, empty: the one named in the first states.h5
  MembraneColoring coloring = MembraneColoring::Smooth;
  bool mp4 = true;  ///< assemble comparison.mp4 (where ffmpeg is on the PATH)
  double fps = 12;  ///< [1/s] of the MP4
};

struct ComparisonResult {
  int frames = 0;            ///< PNG frames written, `<frames dir>/frame_000000.png`...
  std::string mp4;           ///< path of the MP4, empty if not made
  double renderSeconds = 0;  ///< [s] wall time of reading and rendering the frames
  double mp4Seconds = 0;     ///< [s] wall time of ffmpeg
  double scale = 0;          ///< exaggeration used
};

/// The time series the strip charts show, read from a run's `timeseries.csv`: `time_s`,
/// `att_error_deg` and |(b1_vel_e1_m_s, b1_vel_e2_m_s, b1_vel_e3_m_s)|. Throws
/// sail::IoError naming the file and the missing column or bad row.
struct ComparisonSeries {
  std::vector<double> time, attErrorDeg, b1VelMmS;
};
ComparisonSeries readComparisonSeries(const std::string& csvPath);

/// Renders the comparison of \p runs (1..6) into \p framesDir (created; frame_%06d.png) and,
/// if requested, `<framesDir>/comparison.mp4`. Frame i shows time t_i = i T / (frames - 1),
/// T the shortest run's last saved time; each panel the run's saved state nearest t_i.
/// Throws sail::InputError for bad options (naming the option, value and range) and
/// sail::IoError naming the file for unreadable inputs or a failed rendering process;
/// every input is read and checked before any frame is written. The frames are rendered in
/// forked child processes (also for jobs = 1); call this from a process that has not
/// rendered with OSMesa itself, since llvmpipe's threads do not survive fork (a child would
/// hang in its first GL call).
ComparisonResult renderComparison(const std::vector<ComparisonRun>& runs,
                                  const std::string& framesDir, const ComparisonOptions& options);

/// Composes one comparison frame from ready parts (exposed for tests): the sail panels are
/// placed left to right on the top, the chart image below. Panel and chart sizes must add up
/// to the frame (sail::InputError otherwise).
Image composeComparisonFrame(const std::vector<Image>& panels, const Image& charts);

}  // namespace sail
