// sail_render: renders a saved run (states.h5) to PNG frames (and an MP4 where ffmpeg is
// installed), or a mode shape of a model file to a PNG or a short animated sequence.
// Usage: sail_render --help (the options are registered in class Args below).
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "sail/common/checksum.h"
#include "sail/common/cli.h"
#include "sail/common/errors.h"
#include "sail/common/files.h"
#include "sail/geometry/constants.h"
#include "sail/render/comparison.h"
#include "sail/render/frame_reporter.h"
#include "sail/render/gltf.h"
#include "sail/render/renderer.h"
#include "sail/render/sail_view.h"
#include "sail/render/state_history.h"
#include "sail/render/vtk_export.h"

namespace {

namespace fs = std::filesystem;

const char* kUsage =
    "sail_render --run DIR --frames OUTDIR [options]\n"
    "       sail_render --model FILE.h5 --mode K --out FILE.png [options]\n"
    "       sail_render --comparison DIR[,DIR...] [options]\n"
    "       sail_render --run DIR --gltf FILE.gltf [--html FILE.html] [options]\n"
    "       sail_render --run DIR --vtk OUTDIR | --model FILE.h5 --mode K --vtk OUTDIR";

const char* kDescription = R"(Modes:
  sail_render --run DIR --frames OUTDIR [--every K] [--width W] [--height H] [--scale S]
              [--camera chase|track|fixed|body] [--colors smooth|bands] [--model FILE.h5]
              [--fps F] [--no-mp4] [--stats]
      Renders every K-th state of DIR/states.h5 (default K = 1) to OUTDIR/frame_000000.png...
      and, where ffmpeg is on the PATH, OUTDIR/run.mp4. The model is the one named in the
      file (relative names are tried from the current directory, then from DIR) unless
      --model is given. --scale: deflection exaggeration (default: the largest displacement
      of the whole run drawn as 3 % of the sail side). --camera: chase (default; follows the
      sail from an oblique direction in a frame that turns part of the way with it, at most
      25 deg behind, so the face is always seen), track (Ground-fixed orientation, follows the
      centre of mass), fixed (in Ground), body (turns with the sail). --colors: smooth
      (default; per-vertex colours) or bands (the 12 bands of the legend). --stats prints
      the sail's frame coverage (non-background pixels without the overlay) and the smallest
      angle between the line of sight and the sail plane over the frames.
  sail_render --model FILE.h5 --mode K --out FILE.png [--width W] [--height H] [--scale S]
              [--colors smooth|bands] [--animate --frames OUTDIR [--steps N] [--fps F] [--no-mp4]]
      Renders elastic mode K (1 = lowest) with eta_K = 1, exaggerated so that the largest
      displacement is 5 % of the sail side (or by --scale S). --animate also writes one
      period of eta_K = sin(2 pi i / N), N = --steps (default 48) frames.
  sail_render --comparison DIR[,DIR...] [--frames OUTDIR] [--count N] [--jobs J]
              [--labels A,B,...] [--width W] [--height H] [--scale S] [--colors smooth|bands]
              [--supersample K] [--model FILE.h5] [--fps F] [--no-mp4]
      Side-by-side video of runs of one maneuver (each DIR holds states.h5 and
      timeseries.csv; a single DIR without states.h5 stands for its subfolders that have one):
      each run's sail (chase camera) at the same time, strip charts of the principal
      attitude error and the b1-tip elastic velocity with a moving time cursor. N frames
      (default 84) evenly spaced over the shortest run, rendered by J processes (default:
      one per CPU) to OUTDIR/frame_000000.png... (default OUTDIR: PARENT/comparison, PARENT
      the folder of the first run) and OUTDIR/comparison.mp4 where ffmpeg is on the PATH.
      Prints the rendering wall time.
  sail_render --run DIR --gltf FILE.gltf [--html FILE.html] [--every K] [--scale S]
              [--playback SECONDS] [--three-dir D]
  sail_render --model FILE.h5 --mode K --gltf FILE.gltf [--html FILE.html] [--steps N]
      Writes the run (every K-th state) or one period of the mode (N steps) as an animated
      glTF 2.0 file (membranes, booms and vanes, displacement colours, one morph target per
      frame, the attitude as a rotation animation, the chase camera; buffer embedded) and,
      with --html, a self-contained viewer page (three.js from D, default Debian's
      libjs-three, inlined): play/pause, time slider, orbit controls, colour legend;
      FILE.html#t=0.5 opens it paused half-way. Without --every, K is chosen so that at most
      400 frames are written and each file stays under 50 MB (a browser opens it in seconds).
  sail_render --run DIR --vtk OUTDIR [--every K] [--scale S]
  sail_render --model FILE.h5 --mode K --vtk OUTDIR
      ParaView files: the run as OUTDIR/<run>.pvd, a collection of OUTDIR/<run>/<run>_N.vtu
      (every K-th state, K chosen as for --gltf unless given; point data displacement and
      velocity, cell data srp_pressure), or the mode as OUTDIR/<model>_mode<K>.vtu.
  The deflection exaggeration of a run (PNG frames, glTF, VTK field) is by default its largest
  nodal displacement over every saved state drawn as 3 % of the sail side, whatever --every.
  Image size defaults to 1280 x 720. Progress goes to stderr; errors exit with status 1,
  usage errors with status 2.)";

using sail::UsageError;  // an InputError; caught before the other failures (exit 2, not 1)

/// The options given, as text: which ones apply, and their ranges, depend on the mode (--run,
/// --model or --comparison), so they are checked here after parsing.
class Args {
 public:
  /// Registers every option of sail_render on \p app; read them after app's parse.
  explicit Args(CLI::App& app) : app_(app) {
    const char* flags[][2] = {
        {"--animate", "--model: also write one period of the mode to --frames OUTDIR"},
        {"--no-mp4", "no MP4 (the PNG frames only)"},
        {"--stats", "--run: print the sail's frame coverage and the smallest sight angle"}};
    const char* keys[][3] = {
        {"--run", "DIR", "render the saved run DIR/states.h5"},
        {"--model", "FILE.h5",
         "the model file (a mode shape; for --run, instead of the one named in the run)"},
        {"--comparison", "DIR[,DIR...]", "side-by-side video of runs of one maneuver"},
        {"--frames", "OUTDIR", "folder of the PNG frames (and the MP4)"},
        {"--out", "FILE.png", "--model: the picture of the mode"},
        {"--mode", "K", "--model: elastic mode K (1 = lowest)"},
        {"--every", "K", "--run: every K-th saved state (default 1)"},
        {"--width", "W", "image width (default 1280)"},
        {"--height", "H", "image height (default 720)"},
        {"--scale", "S", "deflection exaggeration (default: automatic)"},
        {"--camera", "chase|track|fixed|body", "--run: the camera (default chase)"},
        {"--colors", "smooth|bands", "membrane colours (default smooth)"},
        {"--fps", "F", "frame rate of the MP4"},
        {"--steps", "N", "--model --animate / --gltf: frames per period (default 48)"},
        {"--count", "N", "--comparison: frames (default 84)"},
        {"--jobs", "J", "--comparison: rendering processes (default: one per CPU)"},
        {"--labels", "A,B,...", "--comparison: the runs' names"},
        {"--supersample", "K", "--comparison: supersampling (default 2)"},
        {"--gltf", "FILE.gltf", "write the run or the mode as an animated glTF 2.0 file"},
        {"--html", "FILE.html", "with --gltf: a self-contained viewer page"},
        {"--playback", "SECONDS", "with --gltf: playback duration (default 20)"},
        {"--three-dir", "D", "with --html: the three.js folder (default Debian's libjs-three)"},
        {"--vtk", "OUTDIR", "write the run (.pvd + .vtu) or the mode (.vtu) for ParaView"}};
    for (const auto& f : flags) app.add_flag(f[0], f[1]);
    for (const auto& k : keys) app.add_option(k[0], values_[k[0]], k[2])->option_text(k[1]);
  }
  bool has(const std::string& k) const { return app_.count(k) > 0; }
  std::string str(const std::string& k, const std::string& def = "") const {
    return has(k) ? values_.at(k) : def;
  }
  double number(const std::string& k, double def, double lo, double hi) const {
    if (!has(k)) return def;
    const std::string& s = values_.at(k);
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (end == s.c_str() || *end != '\0' || !std::isfinite(v) || v < lo || v > hi)
      throw UsageError(k + " = '" + s + "': expected a number in [" + sail::formatNumber(lo) +
                       ", " + sail::formatNumber(hi) + "]");
    return v;
  }
  int integer(const std::string& k, int def, int lo, int hi) const {
    const double v = number(k, def, lo, hi);
    if (v != std::floor(v)) throw UsageError(k + " = '" + str(k) + "': expected an integer");
    return static_cast<int>(v);
  }

 private:
  const CLI::App& app_;
  std::map<std::string, std::string> values_;
};

sail::Camera::Mode parseCamera(const std::string& name) {
  if (const auto mode = sail::cameraModes().find(name)) return *mode;
  throw UsageError("--camera: " + sail::notOneOf(name, sail::cameraModes().names()));
}

sail::MembraneColoring parseColoring(const Args& args) {
  try {
    return sail::parseMembraneColoring(args.str("--colors", "smooth"));
  } catch (const sail::InputError& e) {
    throw UsageError(std::string("--colors: ") + e.what());
  }
}

std::string resolveModel(const std::string& name, const fs::path& runDir) {
  if (fs::path(name).is_absolute() || fs::exists(name)) return name;
  const fs::path beside = runDir / name;
  if (fs::exists(beside)) return beside.string();
  const fs::path sameDir = runDir / fs::path(name).filename();
  if (fs::exists(sameDir)) return sameDir.string();
  throw sail::IoError("model file '" + name + "' named in " + (runDir / "states.h5").string() +
                      " not found (tried it from the current directory and from " +
                      runDir.string() + "); pass --model FILE.h5");
}

void finishVideo(const Args& args, const fs::path& frames, const std::string& name) {
  if (args.has("--no-mp4")) return;
  const fs::path mp4 = frames / name;
  if (sail::assembleMp4(frames.string(), mp4.string(), args.number("--fps", 25, 0.01, 1000)))
    std::cerr << "sail_render: wrote " << mp4.string() << "\n";
}

void checkGltfArgs(const Args& args) {
  if (args.has("--html") && !args.has("--gltf")) throw UsageError("--html needs --gltf FILE.gltf");
  args.number("--playback", 20, 0.1, 1e6);
}

void reportSize(const std::string& path, const std::string& what) {
  std::error_code ec;
  const double bytes = double(fs::file_size(path, ec));
  std::cerr << "sail_render: wrote " << path << " (" << what << ", " << bytes / 1e6 << " MB)\n";
  if (!ec && bytes > sail::kGltfSizeLimitBytes)
    std::cerr << "sail_render: warning: " << path << " is larger than "
              << sail::kGltfSizeLimitBytes / 1e6
              << " MB: browsers may take long to open it; a larger --every makes it smaller\n";
}

void writeGltfAndViewer(const Args& args, const sail::ModalModel& model, int modes,
                        const std::vector<sail::StateRecord>& frames, sail::GltfOptions opt) {
  opt.playbackSeconds = args.number("--playback", 20, 0.1, 1e6);
  const std::string gltf = args.str("--gltf");
  sail::writeSailGltf(model, modes, frames, opt, gltf);
  reportSize(gltf, std::to_string(frames.size()) + " frames, every " + std::to_string(opt.every) +
                       ". saved state");
  if (args.has("--html")) {
    sail::writeViewerHtml(gltf, args.str("--html"),
                          args.str("--three-dir", sail::defaultThreeJsDir()));
    reportSize(args.str("--html"), "viewer page");
  }
}

// The model a run was recorded with (--model, or the one named in states.h5), checked against
// the run's checksum and mode count.
sail::ModalModel loadRunModel(const Args& args, const fs::path& runDir,
                              const sail::StateHistory& history, std::string& modelPath) {
  modelPath =
      args.has("--model") ? args.str("--model") : resolveModel(history.info.modelFile, runDir);
  if (!history.info.modelChecksum.empty()) {
    // The run stored the model's checksum: a model file changed since (re-exported, or another
    // model under the same name) would draw wrong shapes without any error.
    const std::string now = sail::fileChecksum(modelPath);
    if (now != history.info.modelChecksum)
      throw sail::InputError(modelPath + " is not the model " + (runDir / "states.h5").string() +
                             " was recorded with: its checksum is " + now + ", the run recorded " +
                             history.info.modelChecksum +
                             " (the model file changed since the run); re-run the scenario or "
                             "pass the original model with --model FILE.h5");
  }
  sail::ModalModel model = sail::readModalModel(modelPath);
  if (model.numModes() < history.info.modes)
    throw sail::IoError(modelPath + " has " + std::to_string(model.numModes()) +
                        " modes, fewer than the " + std::to_string(history.info.modes) + " of " +
                        (runDir / "states.h5").string());
  return model;
}

// --scale, or the largest displacement of the whole run (every saved state, whatever --every)
// drawn as 3 % of the sail side: the PNG frames, the glTF and the VTK field of one run agree.
double runExaggeration(const Args& args, const sail::ModalModel& model,
                       const sail::RunDeformation& deformation) {
  if (args.has("--scale")) return args.number("--scale", 0, 1e-12, 1e12);
  return sail::calcRunExaggeration(model, deformation);
}

// The states --gltf and --vtk write: --every K, else every K-th with K the smallest that keeps
// at most kGltfDefaultFrames frames and the viewer page under kGltfSizeLimitBytes.
int exportEvery(const Args& args, const sail::ModalModel& model, int rows) {
  if (args.has("--every")) return args.integer("--every", 1, 1, 1000000);
  const double threeJs = 1.2e6;  // three.js, its loader and controls, inlined in the page
  int every = std::max(1, (rows + sail::kGltfDefaultFrames - 1) / sail::kGltfDefaultFrames);
  while (every < rows && sail::estimateGltfBytes(model, (rows + every - 1) / every) + threeJs >
                             sail::kGltfSizeLimitBytes)
    ++every;
  return every;
}

std::vector<sail::StateRecord> everyRow(const sail::StateHistory& history, int every) {
  std::vector<sail::StateRecord> rows;
  for (int i = 0; i < history.numRows(); i += every) rows.push_back(history.row(i));
  return rows;
}

void writeRunVtk(const Args& args, const sail::ModalModel& model, int modes,
                 const sail::StateHistory& history, int every, double scale,
                 const fs::path& runDir) {
  sail::VtkOptions opt;
  opt.exaggeration = scale;
  fs::path leaf = runDir.lexically_normal();
  if (leaf.filename().empty()) leaf = leaf.parent_path();
  const std::string name = leaf.filename().empty() ? "run" : leaf.filename().string();
  const std::string pvd = sail::writeSailVtkSeries(model, modes, everyRow(history, every), opt,
                                                   args.str("--vtk"), name);
  std::cerr << "sail_render: wrote " << pvd << " (" << (history.numRows() + every - 1) / every
            << " pieces, every " << every << ". saved state)\n";
}

void writeRunGltf(const Args& args, const sail::ModalModel& model, int modes,
                  const sail::StateHistory& history, int every, double scale,
                  const sail::RunDeformation& deformation, const fs::path& runDir) {
  std::vector<sail::StateRecord> rows;
  sail::GltfOptions opt;
  opt.exaggeration = scale;
  opt.every = every;
  // Symmetric about 0, as the run's PNG frames colour (one range for the run).
  const double w = std::max({std::abs(deformation.wMin), std::abs(deformation.wMax), 1e-12});
  opt.wRange = {-w, w};
  opt.title = "run " + runDir.filename().string() + ": " + history.info.scenario + " / " +
              history.info.controller;
  for (int i = 0; i < history.numRows(); i += every) {
    rows.push_back(history.row(i));
    const Eigen::Vector4d q = rows.back().q.head<4>();
    const SimTK::Vec3 e =
        SimTK::Rotation(SimTK::Quaternion(q[0], q[1], q[2], q[3])).convertRotationToBodyFixedXYZ() *
        (180.0 / sail::kPi);
    char buf[160];
    std::snprintf(buf, sizeof buf, "t = %.1f s   Euler XYZ %.1f, %.1f, %.1f deg", history.time[i],
                  e[0], e[1], e[2]);
    opt.captions.push_back(buf);
  }
  writeGltfAndViewer(args, model, modes, rows, opt);
}

// --stats: frame coverage (fraction of pixels that are not background, without the overlay)
// and the angle between the line of sight and the sail plane, over all frames.
struct FrameStats {
  sail::Image background;
  double minCover = 1, sumCover = 0, minSight = 90;

  void add(sail::SailView& view, sail::Renderer& renderer, const sail::Camera& camera) {
    const sail::Image bare = view.render(renderer, camera, sail::Overlay{});
    long n = 0;
    for (std::size_t p = 0; p < bare.rgba.size(); p += 4)
      for (int c = 0; c < 3; ++c)
        if (std::abs(int(bare.rgba[p + c]) - int(background.rgba[p + c])) > 6) {
          ++n;
          break;
        }
    const double cover = double(n) / (double(bare.width) * bare.height);
    const sail::CameraPose pose =
        camera.calcPose(view.updSystem().getMatterSubsystem(), view.updState());
    const SimTK::Transform& X = view.getSail().getBody().getBodyTransform(view.updState());
    const SimTK::UnitVec3 sight(X.p() - pose.p_IC);
    const double angle =
        std::asin(std::min(1.0, std::abs(~sight * (X.R() * SimTK::Vec3(0, 0, 1))))) * 180 /
        sail::kPi;
    minCover = std::min(minCover, cover);
    sumCover += cover;
    minSight = std::min(minSight, angle);
  }
};

// Renders every `every`-th state to \p frames/frame_NNNNNN.png (and the video).
void renderRunFramesInto(const Args& args, const sail::ModalModel& model, int modes, double scale,
                         const sail::StateHistory& history, const fs::path& runDir,
                         const std::string& modelPath, const fs::path& frames) {
  const int every = args.integer("--every", 1, 1, 1000000);
  const int width = args.integer("--width", 1280, 1, 8192);
  const int height = args.integer("--height", 720, 1, 8192);
  const sail::Camera::Mode mode = parseCamera(args.str("--camera", "chase"));
  const sail::MembraneColoring coloring = parseColoring(args);
  sail::SailView view(model, modes, scale);
  view.setColoring(coloring);
  // One colour range for the whole run (as the exaggeration): a colour means the same
  // displacement in every frame. Over every saved state, not only the frames' rows, so that the
  // frames' legend and the glTF viewer's (which scans every state) agree.
  view.setColorRange(sail::calcRunColorRange(model, modes, history, 1));
  const sail::Camera camera = view.makeCamera(mode, width, height);
  sail::Renderer renderer(sail::makeSailRenderOptions(view.getSail(), coloring));
  fs::create_directories(frames);
  const int total = (history.numRows() + every - 1) / every;
  std::cerr << "sail_render: " << total << " frames of " << (runDir / "states.h5").string()
            << " (model " << modelPath << ", " << modes << " modes, exaggeration x" << scale
            << ", one colour range for the run) to " << frames.string() << "\n";
  const bool stats = args.has("--stats");
  FrameStats st;
  if (stats) {
    view.setRecord(history.row(0));
    st.background =
        renderer.renderGeometry({}, view.updSystem().getMatterSubsystem(), view.updState(), camera);
  }
  int index = 0;
  for (int i = 0; i < history.numRows(); i += every, ++index) {
    view.setRecord(history.row(i));
    if (stats) st.add(view, renderer, camera);
    const sail::Image image = view.render(
        renderer, camera, view.makeOverlay(history.info.controller, history.info.scenario));
    sail::writePng(image, (frames / sail::makeFrameName(index)).string());
    if (index % 25 == 0 || index + 1 == total)
      std::cerr << "sail_render: frame " << index + 1 << "/" << total << " (t = " << history.time[i]
                << " s)\n";
  }
  if (stats)
    std::cout << "frames: " << index << ", sail coverage min " << 100 * st.minCover << " %, mean "
              << 100 * st.sumCover / std::max(1, index) << " %; line of sight >= " << st.minSight
              << " deg off the sail plane\n";
  finishVideo(args, frames, "run.mp4");
}

// The frames (and video) are rendered into a temporary folder beside --frames and published
// as a whole by rename (sail::publishFile) when they are all there: a renderer that fails or
// is stopped never leaves a partial frames folder (a killed one leaves "<frames>.tmp-<pid>-N",
// which the job that started it removes). An older frames folder stays until then.
void renderRunFrames(const Args& args, const sail::ModalModel& model, int modes, double scale,
                     const sail::StateHistory& history, const fs::path& runDir,
                     const std::string& modelPath) {
  const fs::path frames = fs::path(args.str("--frames")).lexically_normal();
  const fs::path leaf = frames.filename().empty() ? frames.parent_path() : frames;
  if (leaf.has_parent_path()) fs::create_directories(leaf.parent_path());
  const std::string tmp = sail::temporaryPathFor(leaf.string());
  try {
    renderRunFramesInto(args, model, modes, scale, history, runDir, modelPath, tmp);
    sail::publishFile(tmp, leaf.string(), "the frames");
  } catch (...) {
    sail::removeQuietly(tmp);
    throw;
  }
}

int runHistory(const Args& args) {
  const fs::path runDir = args.str("--run");
  checkGltfArgs(args);
  if (!args.has("--frames") && !args.has("--gltf") && !args.has("--vtk"))
    throw UsageError("--run needs --frames OUTDIR, --gltf FILE.gltf and/or --vtk OUTDIR");
  // Every argument is checked before any file is read.
  args.integer("--every", 1, 1, 1000000);
  args.integer("--width", 1280, 1, 8192);
  args.integer("--height", 720, 1, 8192);
  parseCamera(args.str("--camera", "chase"));
  parseColoring(args);
  args.number("--scale", 1, 1e-12, 1e12);
  args.number("--fps", 25, 0.01, 1000);

  const sail::StateHistory history = sail::readStateHistory((runDir / "states.h5").string());
  if (history.numRows() == 0)
    throw sail::IoError((runDir / "states.h5").string() + " has no saved states");
  std::string modelPath;
  const sail::ModalModel model = loadRunModel(args, runDir, history, modelPath);
  const int modes = history.info.modes > 0 ? history.info.modes : model.numModes();
  const sail::RunDeformation deformation = sail::calcRunDeformation(model, history.eta);
  const double scale = runExaggeration(args, model, deformation);
  const int every = exportEvery(args, model, history.numRows());
  if (args.has("--gltf"))
    writeRunGltf(args, model, modes, history, every, scale, deformation, runDir);
  if (args.has("--vtk")) writeRunVtk(args, model, modes, history, every, scale, runDir);
  if (!args.has("--frames")) return 0;
  renderRunFrames(args, model, modes, scale, history, runDir, modelPath);
  return 0;
}

std::vector<std::string> splitList(const std::string& s) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == ',') {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

int renderComparisonMode(const Args& args) {
  std::vector<std::string> dirs = splitList(args.str("--comparison"));
  sail::ComparisonOptions opt;
  opt.width = args.integer("--width", 1280, 320, 8192);
  opt.height = args.integer("--height", 720, 240, 8192);
  opt.frames = args.integer("--count", 84, 2, 1000000);
  opt.jobs = args.integer("--jobs", 0, 0, 256);
  opt.supersample = args.integer("--supersample", 2, 1, 4);
  opt.scale = args.number("--scale", 0, 1e-12, 1e12);
  opt.fps = args.number("--fps", 12, 0.01, 1000);
  opt.coloring = parseColoring(args);
  opt.model = args.str("--model");
  opt.mp4 = !args.has("--no-mp4");
  for (const std::string& d : dirs)
    if (d.empty())
      throw UsageError("--comparison: empty folder name in '" + args.str("--comparison") + "'");
  if (dirs.size() == 1 && !fs::exists(fs::path(dirs[0]) / "states.h5")) {
    if (!fs::is_directory(dirs[0]))
      throw sail::IoError("--comparison " + dirs[0] + ": no such folder");
    std::vector<std::string> subs;
    for (const auto& e : fs::directory_iterator(dirs[0]))
      if (e.is_directory() && fs::exists(e.path() / "states.h5")) subs.push_back(e.path().string());
    std::sort(subs.begin(), subs.end());
    if (subs.empty())
      throw sail::IoError("--comparison " + dirs[0] +
                          ": neither it nor any subfolder holds a states.h5");
    dirs = subs;
  }
  if (dirs.size() > 6)
    throw UsageError("--comparison: at most 6 runs, got " + std::to_string(dirs.size()));
  std::vector<std::string> labels;
  if (args.has("--labels")) {
    labels = splitList(args.str("--labels"));
    if (labels.size() != dirs.size())
      throw UsageError("--labels has " + std::to_string(labels.size()) + " names for " +
                       std::to_string(dirs.size()) + " runs");
  }
  std::vector<sail::ComparisonRun> runs;
  for (std::size_t k = 0; k < dirs.size(); ++k)
    runs.push_back({dirs[k], labels.empty() ? "" : labels[k]});
  fs::path parent = fs::path(dirs[0]).lexically_normal();
  if (parent.filename().empty()) parent = parent.parent_path();
  const std::string frames =
      args.has("--frames") ? args.str("--frames") : (parent.parent_path() / "comparison").string();
  std::cerr << "sail_render: comparison of " << runs.size() << " runs, " << opt.frames
            << " frames to " << frames << "\n";
  const sail::ComparisonResult r = sail::renderComparison(runs, frames, opt);
  std::cout << "comparison: " << r.frames << " frames " << opt.width << "x" << opt.height << " in "
            << r.renderSeconds << " s (reading + rendering + PNG)";
  if (!r.mp4.empty()) std::cout << "; " << r.mp4 << " in " << r.mp4Seconds << " s";
  std::cout << "\n";
  return 0;
}

// "mode k of N: f = ... Hz (character)".
std::string modeTitle(const sail::ModalModel& model, int k, double f) {
  std::string title = "mode " + std::to_string(k) + " of " + std::to_string(model.numModes());
  char buf[200];
  std::snprintf(buf, sizeof buf, ": f = %.4g Hz", f);
  title += buf;
  if (static_cast<int>(model->mode_character.size()) > k - 1 &&
      !model->mode_character[k - 1].empty())
    title += " (" + model->mode_character[k - 1] + ")";
  return title;
}

// One period of the mode (steps + 1 states) as an animated glTF (and viewer page).
void writeModeGltf(const Args& args, const sail::ModalModel& model, const Eigen::VectorXd& unit,
                   double f, int steps, double scale, const std::string& title,
                   const std::string& caption, const std::string& modelPath) {
  std::vector<sail::StateRecord> rows;
  sail::GltfOptions opt;
  opt.exaggeration = scale;
  opt.title = title + "   (" + fs::path(modelPath).filename().string() + ")";
  for (int i = 0; i <= steps; ++i) {
    sail::StateRecord r;
    r.time = f > 0 ? i / (f * steps) : double(i);
    r.eta = std::sin(2 * sail::kPi * i / steps) * unit;
    r.etaDot = Eigen::VectorXd::Zero(model.numModes());
    rows.push_back(r);
    opt.captions.push_back(caption);
  }
  writeGltfAndViewer(args, model, model.numModes(), rows, opt);
}

// One colour range for every frame of a mode's animation: that of amplitude 1.
Eigen::Vector2d modeColorRange(const sail::ModalModel& model, const Eigen::VectorXd& unit) {
  double m = 1e-12;
  const Eigen::VectorXd w = model->Phi_nodes * unit;
  for (int n = 0; n < model.numNodes(); ++n) m = std::max(m, std::abs(w[3 * n + 2]));
  return {-m, m};
}

int renderMode(const Args& args) {
  if (!args.has("--mode")) throw UsageError("--model needs --mode K");
  checkGltfArgs(args);
  if (!args.has("--out") && !args.has("--animate") && !args.has("--gltf") && !args.has("--vtk"))
    throw UsageError(
        "--model needs --out FILE.png (and/or --animate --frames OUTDIR, --gltf FILE.gltf, "
        "--vtk OUTDIR)");
  // Every argument is checked before any file is read.
  const std::string modelPath = args.str("--model");
  const int k = args.integer("--mode", 1, 1, 1000000);
  const int width = args.integer("--width", 1280, 1, 8192);
  const int height = args.integer("--height", 720, 1, 8192);
  const int steps = args.integer("--steps", 48, 2, 100000);
  const sail::MembraneColoring coloring = parseColoring(args);
  args.number("--scale", 1, 1e-12, 1e12);
  args.number("--fps", 25, 0.01, 1000);
  if (args.has("--animate") && !args.has("--frames"))
    throw UsageError("--animate needs --frames OUTDIR");
  const sail::ModalModel model = sail::readModalModel(modelPath);
  if (k > model.numModes())
    throw sail::InputError("--mode " + std::to_string(k) + ": " + modelPath + " has modes 1.." +
                           std::to_string(model.numModes()));
  Eigen::VectorXd unit = Eigen::VectorXd::Zero(model.numModes());
  unit[k - 1] = 1.0;
  const double maxDisp = sail::calcMaxNodalDisplacement(model, unit);
  const double side = sail::calcSailSide(model);
  double scale = args.number("--scale", 0, 1e-12, 1e12);
  if (!args.has("--scale")) scale = maxDisp > 0 ? 0.05 * side / maxDisp : 1.0;

  sail::SailView view(model, -1, scale);
  view.setColoring(coloring);
  view.setColorRange(modeColorRange(model, unit));
  // The body sits at the origin unrotated: the tighter body-fixed framing shows the shape best.
  const sail::Camera camera = view.makeCamera(sail::Camera::Mode::FollowBody, width, height);
  sail::Renderer renderer(sail::makeSailRenderOptions(view.getSail(), coloring));
  const double f = model->omega[k - 1] / (2 * sail::kPi);
  const std::string title = modeTitle(model, k, f);
  char buf[200];
  std::snprintf(buf, sizeof buf, "deflection x %.4g: largest displacement %.3g m shown as %.3g m",
                scale, maxDisp, scale * maxDisp);
  auto frame = [&](double amplitude) {
    sail::StateRecord r;
    r.eta = amplitude * unit;
    r.etaDot = Eigen::VectorXd::Zero(model.numModes());
    view.setRecord(r);
    sail::Overlay o;
    o.caption = {title, buf, "model: " + fs::path(modelPath).filename().string()};
    o.legend = view.makeOverlay("").legend;  // the animation's one range (bands: the frame's)
    return view.render(renderer, camera, o);
  };
  if (args.has("--gltf")) writeModeGltf(args, model, unit, f, steps, scale, title, buf, modelPath);
  if (args.has("--vtk")) {
    sail::VtkOptions vopt;
    vopt.exaggeration = scale;
    const std::string name = fs::path(modelPath).stem().string() + "_mode" + std::to_string(k);
    std::cerr << "sail_render: wrote "
              << sail::writeModeVtk(model, k, vopt, args.str("--vtk"), name) << " (" << title
              << ")\n";
  }
  if (args.has("--out")) {
    sail::writePng(frame(1.0), args.str("--out"));
    std::cerr << "sail_render: wrote " << args.str("--out") << " (" << title << ")\n";
  }
  if (args.has("--animate")) {
    const fs::path frames = args.str("--frames");
    fs::create_directories(frames);
    for (int i = 0; i < steps; ++i) {
      sail::writePng(frame(std::sin(2 * sail::kPi * i / steps)),
                     (frames / sail::makeFrameName(i)).string());
      if (i % 12 == 0 || i + 1 == steps)
        std::cerr << "sail_render: frame " << i + 1 << "/" << steps << "\n";
    }
    finishVideo(args, frames, "mode_" + std::to_string(k) + ".mp4");
  }
  return 0;
}

// The mode the options select, after the checks that need no file.
int dispatch(const Args& args) {
  if (args.has("--run") && args.has("--model") && args.has("--mode"))
    throw UsageError(
        "--run and --mode cannot be combined: --run renders a saved run, "
        "--model FILE.h5 --mode K renders a mode shape");
  if (args.has("--run") && args.has("--mode"))
    throw UsageError("--mode K belongs to --model FILE.h5 --mode K; it cannot be used with --run");
  if (args.has("--run") && args.has("--out"))
    throw UsageError(
        "--out FILE.png belongs to --model FILE.h5 --mode K; --run writes frames "
        "to --frames OUTDIR");
  if (args.has("--out")) {
    std::error_code ec;
    if (fs::is_directory(args.str("--out"), ec))
      throw UsageError("--out '" + args.str("--out") +
                       "' is a directory, expected a file name (e.g. mode.png)");
  }
  if (args.has("--comparison")) return renderComparisonMode(args);
  if (args.has("--run")) return runHistory(args);
  if (args.has("--model")) return renderMode(args);
  throw UsageError("give --run DIR, --model FILE.h5 or --comparison DIRS");
}

}  // namespace

int main(int argc, char** argv) {
  sail::cli::Tool tool("sail_render", kUsage, kDescription);
  const Args args(tool.app());
  return tool.run(argc, argv, [&] {
    try {
      return dispatch(args);
    } catch (const UsageError&) {
      throw;
    } catch (const std::exception& e) {
      std::cerr << "sail_render: error: " << e.what() << "\n";
      return 1;
    }
  });
}
