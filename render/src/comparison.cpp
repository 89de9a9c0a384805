#include "sail/render/comparison.h"

#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>

#include "sail/common/child_process.h"
#include "sail/common/errors.h"
#include "sail/render/frame_reporter.h"
#include "sail/render/renderer.h"
#include "sail/render/state_history.h"

namespace sail {
namespace {

namespace fs = std::filesystem;

// ---- CPU drawing helpers ------------------------------------------------------------------

void blendPixel(Image& im, int x, int y, const Rgb& c, double a) {
  if (x < 0 || y < 0 || x >= im.width || y >= im.height) return;
  std::uint8_t* p = im.pixel(x, y);
  for (int k = 0; k < 3; ++k)
    p[k] = static_cast<std::uint8_t>(std::lround((1 - a) * p[k] + a * 255.0 * c[k]));
}

void fill(Image& im, int x0, int y0, int w, int h, const Rgb& c, double a = 1.0) {
  for (int y = std::max(0, y0); y < std::min(im.height, y0 + h); ++y)
    for (int x = std::max(0, x0); x < std::min(im.width, x0 + w); ++x) blendPixel(im, x, y, c, a);
}

/// A line of width \p w [px] from (x0, y0) to (x1, y1).
void line(Image& im, double x0, double y0, double x1, double y1, const Rgb& c, int w = 2) {
  const int steps =
      std::max(1, static_cast<int>(std::ceil(std::max(std::abs(x1 - x0), std::abs(y1 - y0)))));
  for (int k = 0; k <= steps; ++k) {
    const double t = static_cast<double>(k) / steps;
    fill(im, static_cast<int>(std::lround(x0 + t * (x1 - x0))) - w / 2,
         static_cast<int>(std::lround(y0 + t * (y1 - y0))) - w / 2, w, w, c);
  }
}

void blit(Image& dst, const Image& src, int x0, int y0) {
  for (int y = 0; y < src.height; ++y) {
    if (y0 + y < 0 || y0 + y >= dst.height) continue;
    for (int x = 0; x < src.width; ++x) {
      if (x0 + x < 0 || x0 + x >= dst.width) continue;
      std::copy_n(src.pixel(x, y), 4, dst.pixel(x0 + x, y0 + y));
    }
  }
}

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

const Rgb kRunColors[6] = {{1.0, 0.62, 0.2}, {0.3, 0.8, 1.0},   {0.95, 0.45, 0.95},
                           {0.5, 0.95, 0.4}, {1.0, 0.35, 0.35}, {0.9, 0.9, 0.9}};

// ---- inputs --------------------------------------------------------------------------------

std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream is(line);
  while (std::getline(is, cell, ',')) {
    while (!cell.empty() && (cell.back() == '\r' || cell.back() == ' ')) cell.pop_back();
    while (!cell.empty() && cell.front() == ' ') cell.erase(cell.begin());
    out.push_back(cell);
  }
  return out;
}

std::string resolveModelPath(const std::string& name, const fs::path& runDir) {
  if (fs::path(name).is_absolute() || fs::exists(name)) return name;
  if (fs::exists(runDir / name)) return (runDir / name).string();
  if (fs::exists(runDir / fs::path(name).filename()))
    return (runDir / fs::path(name).filename()).string();
  throw sail::IoError("model file '" + name + "' named in " + (runDir / "states.h5").string() +
                      " not found (tried it from the current directory and from " +
                      runDir.string() + "); give the model file explicitly");
}

struct RunData {
  std::string label;
  StateHistory history;
  std::vector<double> stateTime;  ///< history.time as a std::vector
  ComparisonSeries series;
};

int nearestRow(const std::vector<double>& t, double time) {
  const auto it = std::lower_bound(t.begin(), t.end(), time);
  if (it == t.begin()) return 0;
  if (it == t.end()) return static_cast<int>(t.size()) - 1;
  const int i = static_cast<int>(it - t.begin());
  return (time - t[i - 1] <= t[i] - time) ? i - 1 : i;
}

// ---- strip charts --------------------------------------------------------------------------

struct ChartBox {
  int x0, y0, x1, y1;  ///< plot area [px] in the chart image
  double vmax;         ///< value at the top (bottom is 0)
};

struct Charts {
  Image base;
  ChartBox boxes[2];
  double tEnd;
  double xOf(double t) const {
    return boxes[0].x0 + (boxes[0].x1 - boxes[0].x0) * std::clamp(t / tEnd, 0.0, 1.0);
  }
  double yOf(int c, double v) const {
    const ChartBox& b = boxes[c];
    return b.y1 - (b.y1 - b.y0) * std::clamp(v / b.vmax, 0.0, 1.0);
  }
};

/// A "nice" upper axis limit >= v (1, 2, 2.5 or 5 times a power of ten).
double niceCeil(double v) {
  if (!(v > 0)) return 1;
  const double p = std::pow(10.0, std::floor(std::log10(v)));
  for (double m : {1.0, 1.2, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0})
    if (m * p >= v * (1 - 1e-12)) return m * p;
  return 10 * p;
}

// One run's curve in chart c: one vertex per pixel column, the min/max of the samples in it (no
// aliasing of spikes), joined to the previous column's vertex.
void drawCurve(Charts& ch, int c, const RunData& r, const Rgb& color, int s) {
  const double tEnd = ch.tEnd;
  const auto& v = c == 0 ? r.series.attErrorDeg : r.series.b1VelMmS;
  int lastX = -1;
  double lo = 0, hi = 0, prevX = -1, prevY = -1;
  auto flush = [&]() {
    const double y0 = ch.yOf(c, hi), y1 = ch.yOf(c, lo), mid = 0.5 * (y0 + y1);
    if (prevX >= 0) line(ch.base, prevX, prevY, lastX, mid, color, s);
    line(ch.base, lastX, y0, lastX, y1, color, s);
    prevX = lastX;
    prevY = mid;
  };
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (r.series.time[i] > tEnd * (1 + 1e-12)) break;
    if (!std::isfinite(v[i])) continue;
    const int x = static_cast<int>(ch.xOf(r.series.time[i]));
    if (x != lastX) {
      if (lastX >= 0) flush();
      lastX = x;
      lo = hi = v[i];
    } else {
      lo = std::min(lo, v[i]);
      hi = std::max(hi, v[i]);
    }
  }
  if (lastX >= 0) flush();
}

// Chart c (0: attitude error, 1: b1-tip velocity): its box, grid, value labels and curves.
void drawChart(Charts& ch, int c, const std::vector<RunData>& runs, int left, int right, int top,
               int h, int gap, int s) {
  const double tEnd = ch.tEnd;
  double vmax = 0;
  for (const RunData& r : runs) {
    const auto& v = c == 0 ? r.series.attErrorDeg : r.series.b1VelMmS;
    for (std::size_t i = 0; i < v.size(); ++i)
      if (r.series.time[i] <= tEnd * (1 + 1e-12) && std::isfinite(v[i]))
        vmax = std::max(vmax, v[i]);
  }
  ChartBox b{left, top + c * (h + gap), right, top + c * (h + gap) + h, niceCeil(vmax)};
  ch.boxes[c] = b;
  fill(ch.base, b.x0, b.y0, b.x1 - b.x0, b.y1 - b.y0, {0.06, 0.07, 0.12});
  for (int g = 0; g <= 4; ++g) {  // grid
    const int y = b.y1 - (b.y1 - b.y0) * g / 4;
    fill(ch.base, b.x0, y, b.x1 - b.x0, 1, {0.3, 0.32, 0.4}, 0.6);
  }
  for (int g = 0; g <= 10; ++g) {
    const int x = b.x0 + (b.x1 - b.x0) * g / 10;
    fill(ch.base, x, b.y0, 1, b.y1 - b.y0, {0.3, 0.32, 0.4}, 0.4);
  }
  const std::string topLabel = fmt("%g", b.vmax);
  drawText(ch.base, b.x0 - measureText(topLabel, s)[0] - 2 * s, b.y0 - 1, topLabel, s,
           {0.85, 0.85, 0.85});
  drawText(ch.base, b.x0 - measureText("0", s)[0] - 2 * s, b.y1 - 7 * s, "0", s,
           {0.85, 0.85, 0.85});
  for (std::size_t k = 0; k < runs.size(); ++k) drawCurve(ch, c, runs[k], kRunColors[k], s);
}

// Rows of the strip charts [text scale units]: a title row above each chart (the title at the
// left, the run key at the right of the first), the time tick labels under the second chart and
// a row under them for the cursor's time, so that no text is drawn over a curve or a tick.
constexpr int kTitleRow = 10, kTickRow = 9, kCursorRow = 10;

// Chart titles and the run key above the charts, the time axis labels under the second.
void drawChartLabels(Charts& ch, const std::vector<RunData>& runs, int s) {
  const char* titles[2] = {"principal attitude error [deg]", "b1-tip elastic velocity [mm/s]"};
  for (int c = 0; c < 2; ++c)
    drawText(ch.base, ch.boxes[c].x0, ch.boxes[c].y0 - (kTitleRow - 1) * s, titles[c], s,
             {1, 1, 1});
  int kx = ch.boxes[0].x1;
  for (std::size_t k = runs.size(); k-- > 0;) {
    const int w = measureText(runs[k].label, s)[0];
    kx -= w;
    drawText(ch.base, kx, ch.boxes[0].y0 - (kTitleRow - 1) * s, runs[k].label, s, kRunColors[k]);
    kx -= 8 * s;
  }
  const ChartBox& b = ch.boxes[1];
  for (int g = 0; g <= 5; ++g) {
    const double t = ch.tEnd * g / 5;
    std::string label = fmt("%.0f", t);
    if (g == 5) label += " s";
    const int w = measureText(label, s)[0];
    const int x = b.x0 + (b.x1 - b.x0) * g / 5 - (g == 0 ? 0 : g == 5 ? w - 12 * s : w / 2);
    drawText(ch.base, x, b.y1 + 2 * s, label, s, {0.85, 0.85, 0.85});
  }
}

Charts makeCharts(const std::vector<RunData>& runs, int width, int height, double tEnd,
                  const Legend& legend) {
  Charts ch;
  ch.tEnd = tEnd;
  ch.base = Image(width, height, 10, 12, 22);
  const int s = std::max(1, height / 120);  // text scale (2 at 245 px)
  const int legendW = 100 * s;
  const int left = 44 * s, right = width - legendW - 10 * s;
  const int top = kTitleRow * s, bottom = height - (kTickRow + kCursorRow) * s;
  const int gap = (kTitleRow + 2) * s;
  const int h = (bottom - top - gap) / 2;
  for (int c = 0; c < 2; ++c) drawChart(ch, c, runs, left, right, top, h, gap, s);
  drawChartLabels(ch, runs, s);
  // The membrane colour legend at the right.
  Image legendImage(legendW + 10 * s, height, 10, 12, 22);
  Overlay o;
  o.legend = legend;
  o.textScale = s;
  drawOverlay(legendImage, o);
  blit(ch.base, legendImage, width - legendImage.width, 0);
  return ch;
}

void drawCursor(Image& im, const Charts& ch, const std::vector<RunData>& runs, double t) {
  const int s = std::max(1, im.height / 120);
  const double x = ch.xOf(t);
  for (int c = 0; c < 2; ++c) {
    const ChartBox& b = ch.boxes[c];
    fill(im, static_cast<int>(std::lround(x)) - s / 2, b.y0, std::max(1, s), b.y1 - b.y0, {1, 1, 1},
         0.9);
    for (std::size_t k = 0; k < runs.size(); ++k) {
      const RunData& r = runs[k];
      if (r.series.time.empty()) continue;
      const int i = nearestRow(r.series.time, t);
      const double v = c == 0 ? r.series.attErrorDeg[i] : r.series.b1VelMmS[i];
      const int y = static_cast<int>(std::lround(ch.yOf(c, v)));
      fill(im, static_cast<int>(std::lround(x)) - 3 * s, y - 3 * s, 6 * s, 6 * s, {0, 0, 0});
      fill(im, static_cast<int>(std::lround(x)) - 2 * s, y - 2 * s, 4 * s, 4 * s, kRunColors[k]);
    }
  }
  // The time under the cursor, in its own row under the tick labels (never over them).
  const std::string label = fmt("t = %.0f s", t);
  const auto ts = measureText(label, s);
  const int lx = std::clamp(static_cast<int>(x) - ts[0] / 2, 0, im.width - ts[0]);
  const int ly = ch.boxes[1].y1 + (kTickRow + 1) * s;
  drawText(im, lx, ly, label, s, {1, 1, 1});
}

}  // namespace

ComparisonSeries readComparisonSeries(const std::string& csvPath) {
  std::ifstream in(csvPath);
  if (!in) throw sail::IoError(csvPath + ": cannot open (expected a run's timeseries.csv)");
  std::string lineText;
  std::vector<std::string> header;
  while (std::getline(in, lineText)) {
    if (lineText.empty() || lineText[0] == '#') continue;
    header = splitCsv(lineText);
    break;
  }
  if (header.empty()) throw sail::IoError(csvPath + ": no header row");
  auto column = [&](const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end())
      throw sail::IoError(csvPath + ": column '" + name + "' missing from the header");
    return static_cast<std::size_t>(it - header.begin());
  };
  const std::size_t ct = column("time_s"), ce = column("att_error_deg"),
                    c1 = column("b1_vel_e1_m_s"), c2 = column("b1_vel_e2_m_s"),
                    c3 = column("b1_vel_e3_m_s");
  ComparisonSeries s;
  int row = 0;
  while (std::getline(in, lineText)) {
    ++row;
    if (lineText.empty() || lineText[0] == '#') continue;
    const std::vector<std::string> cells = splitCsv(lineText);
    auto num = [&](std::size_t c) {
      if (c >= cells.size())
        throw sail::IoError(csvPath + ": data row " + std::to_string(row) + " has " +
                            std::to_string(cells.size()) + " cells, fewer than the header's " +
                            std::to_string(header.size()));
      char* end = nullptr;
      const double v = std::strtod(cells[c].c_str(), &end);
      if (end == cells[c].c_str() || *end != '\0')
        throw sail::IoError(csvPath + ": data row " + std::to_string(row) + ", column '" +
                            header[c] + "': '" + cells[c] + "' is not a number");
      return v;
    };
    const double t = num(ct);
    if (!s.time.empty() && !(t >= s.time.back()))
      throw sail::IoError(csvPath + ": data row " + std::to_string(row) +
                          ": time_s = " + cells[ct] + " decreases");
    s.time.push_back(t);
    s.attErrorDeg.push_back(num(ce));
    s.b1VelMmS.push_back(1e3 *
                         std::sqrt(num(c1) * num(c1) + num(c2) * num(c2) + num(c3) * num(c3)));
  }
  if (s.time.empty()) throw sail::IoError(csvPath + ": no data rows");
  return s;
}

Image composeComparisonFrame(const std::vector<Image>& panels, const Image& charts) {
  int w = 0, h = panels.empty() ? 0 : panels[0].height;
  for (const Image& p : panels) {
    if (p.height != h) throw sail::InputError("composeComparisonFrame: panels differ in height");
    w += p.width;
  }
  if (w != charts.width)
    throw sail::InputError("composeComparisonFrame: panels are " + std::to_string(w) +
                           " px wide in total, the charts " + std::to_string(charts.width));
  Image frame(w, h + charts.height);
  int x = 0;
  for (const Image& p : panels) {
    blit(frame, p, x, 0);
    x += p.width;
  }
  blit(frame, charts, 0, h);
  return frame;
}

namespace {

void checkComparisonOptions(const std::vector<ComparisonRun>& runs, const ComparisonOptions& opt) {
  auto bad = [](const std::string& what, double v, const std::string& range) {
    std::ostringstream os;
    os << "renderComparison: " << what << " = " << v << " outside " << range;
    throw sail::InputError(os.str());
  };
  if (runs.empty() || runs.size() > 6) bad("number of runs", double(runs.size()), "[1, 6]");
  if (opt.width < 320 || opt.width > 8192) bad("width", opt.width, "[320, 8192] px");
  if (opt.height < 240 || opt.height > 8192) bad("height", opt.height, "[240, 8192] px");
  if (opt.frames < 2 || opt.frames > 1000000) bad("frames", opt.frames, "[2, 1000000]");
  if (opt.jobs < 0 || opt.jobs > 256) bad("jobs", opt.jobs, "[0, 256]");
  if (opt.supersample < 1 || opt.supersample > 4) bad("supersample", opt.supersample, "[1, 4]");
  if (!(opt.scale >= 0) || !std::isfinite(opt.scale)) bad("scale", opt.scale, "[0, inf)");
  if (!(opt.fps > 0) || !std::isfinite(opt.fps)) bad("fps", opt.fps, "(0, inf)");
}

// Every run's states.h5 and timeseries.csv, read and checked (one model for all).
std::vector<RunData> readComparisonRuns(const std::vector<ComparisonRun>& runs) {
  std::vector<RunData> data;
  for (const ComparisonRun& r : runs) {
    RunData d;
    const fs::path dir(r.dir);
    d.history = readStateHistory((dir / "states.h5").string());
    if (d.history.numRows() == 0)
      throw sail::IoError((dir / "states.h5").string() + " has no saved states");
    d.stateTime.assign(d.history.time.data(), d.history.time.data() + d.history.time.size());
    d.series = readComparisonSeries((dir / "timeseries.csv").string());
    d.label = !r.label.empty()                     ? r.label
              : !d.history.info.controller.empty() ? d.history.info.controller
                                                   : dir.filename().string();
    if (!data.empty() && d.history.info.modes != data[0].history.info.modes)
      throw sail::IoError((dir / "states.h5").string() + " has " +
                          std::to_string(d.history.info.modes) + " modes, " + runs[0].dir +
                          "/states.h5 " + std::to_string(data[0].history.info.modes) +
                          "; the runs must share one model");
    data.push_back(std::move(d));
  }
  return data;
}

// What every frame shows: its time, each run's state row, one exaggeration and one colour range
// for every panel and frame.
struct FramePlan {
  double tEnd = 0;
  std::vector<double> times;
  std::vector<std::vector<int>> rows;  // [run][frame]
  double scale = 1;
  Eigen::Vector2d range;  // [m] w colour range
};

FramePlan planFrames(const std::vector<RunData>& data, const ModalModel& model, int modes,
                     const ComparisonOptions& opt) {
  FramePlan fp;
  double tEnd = 1e300;
  for (const RunData& d : data) tEnd = std::min({tEnd, d.stateTime.back(), d.series.time.back()});
  if (!(tEnd > 0)) throw sail::IoError("renderComparison: the runs span no time (t_end = 0)");
  fp.tEnd = tEnd;
  const int n = opt.frames;
  fp.times.resize(n);
  for (int i = 0; i < n; ++i) fp.times[i] = tEnd * i / (n - 1);
  fp.rows.assign(data.size(), std::vector<int>(n));
  double maxDisp = 0, maxW = 0;
  const ModalModel& used = model;
  for (std::size_t k = 0; k < data.size(); ++k)
    for (int i = 0; i < n; ++i) {
      const int row = nearestRow(data[k].stateTime, fp.times[i]);
      fp.rows[k][i] = row;
      if (used.numNodes() == 0 || modes == 0) continue;
      const Eigen::VectorXd disp =
          used->Phi_nodes.leftCols(modes) * data[k].history.eta.row(row).transpose();
      for (int j = 0; j < used.numNodes(); ++j) {
        maxDisp = std::max(maxDisp, disp.segment<3>(3 * j).norm());
        maxW = std::max(maxW, std::abs(disp[3 * j + 2]));
      }
    }
  const double side = calcSailSide(model);
  fp.scale = opt.scale > 0 ? opt.scale : maxDisp > 0 ? 0.03 * side / maxDisp : 1.0;
  fp.range = Eigen::Vector2d(-std::max(maxW, 1e-12), std::max(maxW, 1e-12));
  return fp;
}

// Frames (and their temporaries) of an older video, and temporaries of a killed encoder.
void removeStaleFrames(const std::string& framesDir) {
  fs::create_directories(framesDir);
  for (const auto& e : fs::directory_iterator(framesDir)) {
    const std::string name = e.path().filename().string();
    const bool frame = name.rfind("frame_", 0) == 0 && e.path().extension() == ".png";
    const bool frameTmp =
        name.rfind("frame_", 0) == 0 && name.find(".png.tmp-") != std::string::npos;
    const bool videoTmp = name.rfind(".comparison.mp4.tmp-", 0) == 0;
    if (frame || frameTmp || videoTmp) fs::remove(e.path());
  }
}

// The temporaries of frames whose writer was stopped (writePng's "<frame>.tmp-<pid>").
void removeFrameTemporaries(const std::string& framesDir) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(framesDir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("frame_", 0) == 0 && name.find(".png.tmp-") != std::string::npos)
      fs::remove(e.path(), ec);
  }
}

// Everything a rendering process needs.
struct ComparisonJob {
  const ModalModel& model;
  int modes;
  const ComparisonOptions& opt;
  const std::vector<RunData>& data;
  const FramePlan& plan;
  const Charts& charts;
  std::vector<int> panelW;
  int panelH;
  int jobs;
  std::string framesDir;
};

// The chase camera of each panel, keeping the horizontal field of view of the 16:9 default on a
// narrower panel.
std::vector<Camera> panelCameras(SailView& view, const ComparisonJob& job) {
  std::vector<Camera> cams;
  for (std::size_t k = 0; k < job.panelW.size(); ++k) {
    Camera c = view.makeCamera(Camera::Mode::ChaseBody, job.panelW[k], job.panelH);
    const double aspect = double(job.panelW[k]) / job.panelH;
    const double tanH = std::tan(0.5 * c.getFieldOfView()) * (16.0 / 9.0);
    c.setFieldOfView(std::min(2.0 * std::atan(tanH / aspect), 1.4));
    cams.push_back(c);
  }
  return cams;
}

// The work of one process: frames i = first, first + jobs, ...
void renderSlice(const ComparisonJob& job, int first) {
  const ComparisonOptions& opt = job.opt;
  const auto& data = job.data;
  const int m = static_cast<int>(data.size());
  const int n = static_cast<int>(job.plan.times.size());
  SailView view(job.model, job.modes, job.plan.scale);
  view.setColoring(opt.coloring);
  RenderOptions ro = makeSailRenderOptions(view.getSail(), opt.coloring);
  ro.supersample = opt.supersample;
  Renderer renderer(ro);
  const std::vector<Camera> cams = panelCameras(view, job);
  const int s = std::max(1, job.panelH / 230);
  for (int i = first; i < n; i += job.jobs) {
    const double t = job.plan.times[i];
    std::vector<Image> panels;
    for (int k = 0; k < m; ++k) {
      const StateRecord rec = data[k].history.row(job.plan.rows[k][i]);
      view.setRecord(rec);
      Overlay o;
      o.textScale = s;
      const int si = nearestRow(data[k].series.time, t);
      o.caption = {data[k].label, fmt("error %.2f deg", data[k].series.attErrorDeg[si])};
      o.triad = makeInertialTriad(view.getSail(), view.updState());
      o.triadTitle = "";
      std::vector<ColoredMesh> extra;
      if (opt.coloring == MembraneColoring::Smooth)
        extra.push_back(makeSmoothMembrane(view.getSail(), view.updState(), job.plan.range));
      Image p = renderer.render(view.updSystem(), view.updState(), cams[k], o, extra);
      fill(p, 0, 0, p.width, 2 * s, kRunColors[k]);             // run colour on top
      if (k > 0) fill(p, 0, 0, 1, p.height, {0.3, 0.3, 0.35});  // separator
      panels.push_back(std::move(p));
    }
    Image chartsNow = job.charts.base;
    drawCursor(chartsNow, job.charts, data, t);
    writePng(composeComparisonFrame(panels, chartsNow),
             (fs::path(job.framesDir) / makeFrameName(i)).string());
  }
}

struct SliceTask {
  const ComparisonJob* job = nullptr;
  int slice = 0;
};

// The body of a rendering process (sail::startWorker): its exit status.
int renderSliceProcess(void* data) {
  const SliceTask& t = *static_cast<const SliceTask*>(data);
  try {
    // Each process renders on one core; llvmpipe would otherwise start a thread per CPU in
    // every process.
    setenv("LP_NUM_THREADS", "1", 0);
    renderSlice(*t.job, t.slice);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "renderComparison: process %d: %s\n", t.slice, e.what());
    return 1;
  }
  return 0;
}

// Always in child processes, also for one job: a process that has used llvmpipe (OSMesa)
// cannot create a working GL context in a forked child (its threads are not copied), so this
// process never makes one here.
//
// The children die with this process: PR_SET_PDEATHSIG (SIGKILL) when it is killed outright,
// and SIGINT/SIGTERM that reach it while they render are passed on to them (SignalCatcher);
// it waits for every child, removes the temporaries of frames they were writing and throws
// InterruptedError. No renderer is ever left writing frames for a job that has ended.
void renderInChildProcesses(const ComparisonJob& job) {
  std::cout.flush();
  std::cerr.flush();
  std::fflush(nullptr);
  std::vector<pid_t> children;
  SignalCatcher signals;  // before the first fork: no signal is missed
  std::vector<SliceTask> tasks(static_cast<size_t>(job.jobs));
  sail::ProcessOptions options;
  options.deathSignal = SIGKILL;
  for (int j = 0; j < job.jobs && !signals.caught(); ++j) {
    tasks[static_cast<size_t>(j)] = {&job, j};
    pid_t pid = -1;
    try {
      pid = sail::startWorker(renderSliceProcess, &tasks[static_cast<size_t>(j)], options);
    } catch (...) {
      for (pid_t c : children) ::kill(c, SIGTERM), waitpid(c, nullptr, 0);
      throw;
    }
    children.push_back(pid);
    signals.forwardTo(pid);
  }
  int failed = 0;
  for (pid_t c : children) {
    int status = 0;
    pid_t r;
    while ((r = waitpid(c, &status, 0)) < 0 && errno == EINTR) {
    }
    if (r < 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) ++failed;
  }
  if (signals.caught()) {
    removeFrameTemporaries(job.framesDir);
    throw InterruptedError(signals.caught(),
                           "renderComparison: interrupted by " + signalName(signals.caught()) +
                               " while rendering the frames in " + job.framesDir +
                               "; the rendering processes were stopped, no video made");
  }
  if (failed)
    throw sail::IoError("renderComparison: " + std::to_string(failed) + " of " +
                        std::to_string(job.jobs) + " rendering processes failed writing " +
                        job.framesDir + " (see the messages above)");
}

}  // namespace

ComparisonResult renderComparison(const std::vector<ComparisonRun>& runs,
                                  const std::string& framesDir, const ComparisonOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  checkComparisonOptions(runs, opt);
  // Every input is read and checked first.
  const std::vector<RunData> data = readComparisonRuns(runs);
  const std::string modelPath =
      !opt.model.empty() ? opt.model
                         : resolveModelPath(data[0].history.info.modelFile, fs::path(runs[0].dir));
  const ModalModel model = readModalModel(modelPath);
  const int modes = data[0].history.info.modes > 0 ? data[0].history.info.modes : model.numModes();
  if (model.numModes() < modes)
    throw sail::IoError(modelPath + " has " + std::to_string(model.numModes()) +
                        " modes, fewer than the " + std::to_string(modes) + " of the runs");
  const FramePlan plan = planFrames(data, model, modes, opt);
  const int n = opt.frames;

  // Layout: panels on top, charts (34 % of the height) below.
  const int chartH = static_cast<int>(std::lround(0.34 * opt.height));
  const int panelH = opt.height - chartH;
  const int m = static_cast<int>(data.size());
  std::vector<int> panelW(m, opt.width / m);
  for (int k = 0; k < opt.width % m; ++k) ++panelW[k];
  Legend legend{plan.range[0], plan.range[1], "w elastic [m]", {}};
  if (opt.coloring == MembraneColoring::Smooth) legend.colormap = calcSmoothColor;
  const Charts charts = makeCharts(data, opt.width, chartH, plan.tEnd, legend);

  removeStaleFrames(framesDir);
  long cpus = sysconf(_SC_NPROCESSORS_ONLN);
  const int jobs =
      std::max(1, std::min(n, opt.jobs > 0 ? opt.jobs : static_cast<int>(std::max(1L, cpus))));
  renderInChildProcesses({model, modes, opt, data, plan, charts, panelW, panelH, jobs, framesDir});

  ComparisonResult result;
  result.frames = n;
  result.scale = plan.scale;
  const auto t1 = std::chrono::steady_clock::now();
  result.renderSeconds = std::chrono::duration<double>(t1 - t0).count();
  if (opt.mp4) {
    const std::string mp4 = (fs::path(framesDir) / "comparison.mp4").string();
    if (assembleMp4(framesDir, mp4, opt.fps)) result.mp4 = mp4;
    result.mp4Seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  }
  return result;
}

}  // namespace sail
