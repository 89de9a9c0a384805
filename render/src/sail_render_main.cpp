// sail_render: renders a saved run (states.h5) to PNG frames (and an MP4 where ffmpeg is
// installed), or a mode shape of a model file to a PNG or a short animated sequence.
// Usage: sail_render --help.
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "sail/checksum.h"
#include "sail/errors.h"
#include "sail/frame_reporter.h"
#include "sail/renderer.h"
#include "sail/sail_view.h"
#include "sail/state_history.h"

namespace {

namespace fs = std::filesystem;

const char* kUsage = R"(usage:
  sail_render --run DIR --frames OUTDIR [--every K] [--width W] [--height H] [--scale S]
              [--camera track|fixed|body] [--model FILE.h5] [--fps F] [--no-mp4]
      Renders every K-th state of DIR/states.h5 (default K = 1) to OUTDIR/frame_000000.png...
      and, where ffmpeg is on the PATH, OUTDIR/run.mp4. The model is the one named in the
      file (relative names are tried from the current directory, then from DIR) unless
      --model is given. --scale: deflection exaggeration (default: the largest displacement
      of the whole run drawn as 3 % of the sail side). --camera: track (default; Ground-fixed
      orientation, follows the centre of mass), fixed (in Ground), body (turns with the sail).
  sail_render --model FILE.h5 --mode K --out FILE.png [--width W] [--height H] [--scale S]
              [--animate --frames OUTDIR [--steps N] [--fps F] [--no-mp4]]
      Renders elastic mode K (1 = lowest) with eta_K = 1, exaggerated so that the largest
      displacement is 5 % of the sail side (or by --scale S). --animate also writes one
      period of eta_K = sin(2 pi i / N), N = --steps (default 48) frames.
  Image size defaults to 1280 x 720. Progress goes to stderr; errors exit with status 1,
  usage errors with status 2.
)";

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// --key value and --flag arguments.
class Args {
 public:
  Args(int argc, char** argv, const std::set<std::string>& flags,
       const std::set<std::string>& keys) {
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      if (a == "--help" || a == "-h") throw UsageError("");
      if (flags.count(a)) {
        flags_.insert(a);
      } else if (keys.count(a)) {
        if (i + 1 >= argc) throw UsageError(a + " needs a value");
        values_[a] = argv[++i];
      } else {
        throw UsageError("unknown argument '" + a + "'");
      }
    }
  }
  bool has(const std::string& k) const { return values_.count(k) || flags_.count(k); }
  std::string str(const std::string& k, const std::string& def = "") const {
    const auto it = values_.find(k);
    return it == values_.end() ? def : it->second;
  }
  double number(const std::string& k, double def, double lo, double hi) const {
    if (!values_.count(k)) return def;
    const std::string& s = values_.at(k);
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (end == s.c_str() || *end != '\0' || !std::isfinite(v) || v < lo || v > hi)
      throw UsageError(k + " = '" + s + "': expected a number in [" + std::to_string(lo) + ", " +
                       std::to_string(hi) + "]");
    return v;
  }
  int integer(const std::string& k, int def, int lo, int hi) const {
    const double v = number(k, def, lo, hi);
    if (v != std::floor(v)) throw UsageError(k + " = '" + str(k) + "': expected an integer");
    return static_cast<int>(v);
  }

 private:
  std::map<std::string, std::string> values_;
  std::set<std::string> flags_;
};

sail::Camera::Mode parseCamera(const std::string& name) {
  if (name == "track") return sail::Camera::Mode::TrackBody;
  if (name == "fixed") return sail::Camera::Mode::FixedInGround;
  if (name == "body") return sail::Camera::Mode::FollowBody;
  throw UsageError("--camera '" + name + "': expected track, fixed or body");
}

std::string resolveModel(const std::string& name, const fs::path& runDir) {
  if (fs::path(name).is_absolute() || fs::exists(name)) return name;
  const fs::path beside = runDir / name;
  if (fs::exists(beside)) return beside.string();
  const fs::path sameDir = runDir / fs::path(name).filename();
  if (fs::exists(sameDir)) return sameDir.string();
  throw std::runtime_error("model file '" + name + "' named in " + (runDir / "states.h5").string() +
                           " not found (tried it from the current directory and from " +
                           runDir.string() + "); pass --model FILE.h5");
}

void finishVideo(const Args& args, const fs::path& frames, const std::string& name) {
  if (args.has("--no-mp4")) return;
  const fs::path mp4 = frames / name;
  if (sail::assembleMp4(frames.string(), mp4.string(), args.number("--fps", 25, 0.01, 1000)))
    std::cerr << "sail_render: wrote " << mp4.string() << "\n";
}

int runHistory(const Args& args) {
  const fs::path runDir = args.str("--run");
  if (!args.has("--frames")) throw UsageError("--run needs --frames OUTDIR");
  const fs::path frames = args.str("--frames");
  const int every = args.integer("--every", 1, 1, 1000000);
  const int width = args.integer("--width", 1280, 1, 8192);
  const int height = args.integer("--height", 720, 1, 8192);
  const sail::Camera::Mode mode = parseCamera(args.str("--camera", "track"));
  args.number("--scale", 1, 1e-12, 1e12);
  args.number("--fps", 25, 0.01, 1000);

  const sail::StateHistory history = sail::readStateHistory((runDir / "states.h5").string());
  if (history.numRows() == 0)
    throw std::runtime_error((runDir / "states.h5").string() + " has no saved states");
  const std::string modelPath =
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
  const sail::ModalModel model = sail::readModalModel(modelPath);
  if (model.numModes() < history.info.modes)
    throw std::runtime_error(modelPath + " has " + std::to_string(model.numModes()) +
                             " modes, fewer than the " + std::to_string(history.info.modes) +
                             " of " + (runDir / "states.h5").string());
  const int modes = history.info.modes > 0 ? history.info.modes : model.numModes();

  double scale = args.number("--scale", 0, 1e-12, 1e12);
  if (!args.has("--scale")) {
    double maxDisp = 0;
    const sail::ModalModel used = model.truncated(modes);
    for (int i = 0; i < history.numRows(); i += every)
      maxDisp = std::max(maxDisp, sail::calcMaxNodalDisplacement(used, history.eta.row(i)));
    scale = maxDisp > 0 ? 0.03 * sail::calcSailSide(model) / maxDisp : 1.0;
  }
  sail::SailView view(model, modes, scale);
  const sail::Camera camera = view.makeCamera(mode, width, height);
  sail::Renderer renderer;
  fs::create_directories(frames);
  const int total = (history.numRows() + every - 1) / every;
  std::cerr << "sail_render: " << total << " frames of " << (runDir / "states.h5").string()
            << " (model " << modelPath << ", " << modes << " modes, exaggeration x" << scale
            << ") to " << frames.string() << "\n";
  int index = 0;
  for (int i = 0; i < history.numRows(); i += every, ++index) {
    view.setRecord(history.row(i));
    const sail::Image image =
        renderer.render(view.updSystem(), view.updState(), camera,
                        view.makeOverlay(history.info.controller, history.info.scenario));
    sail::writePng(image, (frames / sail::makeFrameName(index)).string());
    if (index % 25 == 0 || index + 1 == total)
      std::cerr << "sail_render: frame " << index + 1 << "/" << total << " (t = " << history.time[i]
                << " s)\n";
  }
  finishVideo(args, frames, "run.mp4");
  return 0;
}

int renderMode(const Args& args) {
  if (!args.has("--mode")) throw UsageError("--model needs --mode K");
  if (!args.has("--out") && !args.has("--animate"))
    throw UsageError("--model needs --out FILE.png (and/or --animate --frames OUTDIR)");
  // Every argument is checked before any file is read.
  const std::string modelPath = args.str("--model");
  const int k = args.integer("--mode", 1, 1, 1000000);
  const int width = args.integer("--width", 1280, 1, 8192);
  const int height = args.integer("--height", 720, 1, 8192);
  const int steps = args.integer("--steps", 48, 2, 100000);
  args.number("--scale", 1, 1e-12, 1e12);
  args.number("--fps", 25, 0.01, 1000);
  if (args.has("--animate") && !args.has("--frames"))
    throw UsageError("--animate needs --frames OUTDIR");
  const sail::ModalModel model = sail::readModalModel(modelPath);
  if (k > model.numModes())
    throw std::invalid_argument("--mode " + std::to_string(k) + ": " + modelPath +
                                " has modes 1.." + std::to_string(model.numModes()));
  Eigen::VectorXd unit = Eigen::VectorXd::Zero(model.numModes());
  unit[k - 1] = 1.0;
  const double maxDisp = sail::calcMaxNodalDisplacement(model, unit);
  const double side = sail::calcSailSide(model);
  double scale = args.number("--scale", 0, 1e-12, 1e12);
  if (!args.has("--scale")) scale = maxDisp > 0 ? 0.05 * side / maxDisp : 1.0;

  sail::SailView view(model, -1, scale);
  // The body sits at the origin unrotated: the tighter body-fixed framing shows the shape best.
  const sail::Camera camera = view.makeCamera(sail::Camera::Mode::FollowBody, width, height);
  sail::Renderer renderer;
  const double f = model->omega[k - 1] / (2 * SimTK::Pi);
  std::string title = "mode " + std::to_string(k) + " of " + std::to_string(model.numModes());
  char buf[200];
  std::snprintf(buf, sizeof buf, ": f = %.4g Hz", f);
  title += buf;
  if (static_cast<int>(model->mode_character.size()) > k - 1 &&
      !model->mode_character[k - 1].empty())
    title += " (" + model->mode_character[k - 1] + ")";
  std::snprintf(buf, sizeof buf, "deflection x %.4g: largest displacement %.3g m shown as %.3g m",
                scale, maxDisp, scale * maxDisp);
  auto frame = [&](double amplitude) {
    sail::StateRecord r;
    r.eta = amplitude * unit;
    r.etaDot = Eigen::VectorXd::Zero(model.numModes());
    view.setRecord(r);
    sail::Overlay o;
    o.caption = {title, buf, "model: " + fs::path(modelPath).filename().string()};
    const Eigen::Vector2d range = view.getSail().calcOutOfPlaneRange(view.updState());
    if (range[1] > range[0]) o.legend = sail::Legend{range[0], range[1], "w elastic [m]", {}};
    return renderer.render(view.updSystem(), view.updState(), camera, o);
  };
  if (args.has("--out")) {
    sail::writePng(frame(1.0), args.str("--out"));
    std::cerr << "sail_render: wrote " << args.str("--out") << " (" << title << ")\n";
  }
  if (args.has("--animate")) {
    const fs::path frames = args.str("--frames");
    fs::create_directories(frames);
    for (int i = 0; i < steps; ++i) {
      sail::writePng(frame(std::sin(2 * SimTK::Pi * i / steps)),
                     (frames / sail::makeFrameName(i)).string());
      if (i % 12 == 0 || i + 1 == steps)
        std::cerr << "sail_render: frame " << i + 1 << "/" << steps << "\n";
    }
    finishVideo(args, frames, "mode_" + std::to_string(k) + ".mp4");
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const Args args(argc, argv, {"--animate", "--no-mp4"},
                    {"--run", "--frames", "--every", "--width", "--height", "--scale", "--camera",
                     "--model", "--mode", "--out", "--steps", "--fps"});
    if (args.has("--run") && args.has("--model") && args.has("--mode"))
      throw UsageError("--run and --mode cannot be combined: --run renders a saved run, "
                       "--model FILE.h5 --mode K renders a mode shape");
    if (args.has("--run") && args.has("--mode"))
      throw UsageError("--mode K belongs to --model FILE.h5 --mode K; it cannot be used with "
                       "--run");
    if (args.has("--run") && args.has("--out"))
      throw UsageError("--out FILE.png belongs to --model FILE.h5 --mode K; --run writes frames "
                       "to --frames OUTDIR");
    if (args.has("--out")) {
      std::error_code ec;
      if (fs::is_directory(args.str("--out"), ec))
        throw UsageError("--out '" + args.str("--out") +
                         "' is a directory, expected a file name (e.g. mode.png)");
    }
    if (args.has("--run")) return runHistory(args);
    if (args.has("--model")) return renderMode(args);
    throw UsageError("give --run DIR or --model FILE.h5");
  } catch (const UsageError& e) {
    if (*e.what()) std::cerr << "sail_render: " << e.what() << "\n";
    std::cerr << kUsage;
    return *e.what() ? 2 : 0;
  } catch (const std::exception& e) {
    std::cerr << "sail_render: error: " << e.what() << "\n";
    return 1;
  }
}
