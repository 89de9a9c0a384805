#include "sail/render/gltf.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "sail/common/errors.h"
#include "sail/common/files.h"
#include "sail/render/overlay.h"

#ifndef SAIL_THREE_JS_DIR
#define SAIL_THREE_JS_DIR "/usr/share/javascript/three"
#endif

namespace sail {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string base64(const std::vector<std::uint8_t>& data) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((data.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < data.size(); i += 3) {
    const std::uint32_t b0 = data[i], b1 = i + 1 < data.size() ? data[i + 1] : 0,
                        b2 = i + 2 < data.size() ? data[i + 2] : 0;
    const std::uint32_t v = (b0 << 16) | (b1 << 8) | b2;
    out += k[(v >> 18) & 63];
    out += k[(v >> 12) & 63];
    out += i + 1 < data.size() ? k[(v >> 6) & 63] : '=';
    out += i + 2 < data.size() ? k[v & 63] : '=';
  }
  return out;
}

/// The binary buffer and the JSON arrays that describe it.
struct Builder {
  std::vector<std::uint8_t> bin;
  json bufferViews = json::array(), accessors = json::array();

  int view(std::size_t offset, std::size_t length, int target = 0) {
    json v = {{"buffer", 0}, {"byteOffset", offset}, {"byteLength", length}};
    if (target) v["target"] = target;
    bufferViews.push_back(v);
    return static_cast<int>(bufferViews.size()) - 1;
  }
  std::size_t append(const void* p, std::size_t bytes) {
    while (bin.size() % 4) bin.push_back(0);
    const std::size_t at = bin.size();
    bin.resize(at + bytes);
    std::memcpy(bin.data() + at, p, bytes);
    return at;
  }
  /// Float accessor of \p comps components (1, 3 or 4) over floats \p v, own buffer view.
  int floats(const std::vector<float>& v, int comps, bool minmax, int target = 0) {
    const std::size_t at = append(v.data(), v.size() * sizeof(float));
    return floatsInView(view(at, v.size() * sizeof(float), target), 0, v, comps, minmax);
  }
  int floatsInView(int viewIndex, std::size_t byteOffset, const std::vector<float>& v, int comps,
                   bool minmax) {
    static const char* types[] = {"", "SCALAR", "VEC2", "VEC3", "VEC4"};
    json a = {{"bufferView", viewIndex},
              {"componentType", 5126},
              {"count", v.size() / comps},
              {"type", types[comps]}};
    if (byteOffset) a["byteOffset"] = byteOffset;
    if (minmax) {
      std::vector<float> lo(comps, std::numeric_limits<float>::max()),
          hi(comps, std::numeric_limits<float>::lowest());
      for (std::size_t i = 0; i < v.size(); ++i) {
        lo[i % comps] = std::min(lo[i % comps], v[i]);
        hi[i % comps] = std::max(hi[i % comps], v[i]);
      }
      a["min"] = lo;
      a["max"] = hi;
    }
    accessors.push_back(a);
    return static_cast<int>(accessors.size()) - 1;
  }
  int indices(const std::vector<std::uint32_t>& v) {
    const std::size_t at = append(v.data(), v.size() * 4);
    const int bv = view(at, v.size() * 4, 34963);
    std::uint32_t lo = v.empty() ? 0 : *std::min_element(v.begin(), v.end());
    std::uint32_t hi = v.empty() ? 0 : *std::max_element(v.begin(), v.end());
    accessors.push_back({{"bufferView", bv},
                         {"componentType", 5125},
                         {"count", v.size()},
                         {"type", "SCALAR"},
                         {"min", {lo}},
                         {"max", {hi}}});
    return static_cast<int>(accessors.size()) - 1;
  }
};

void writeAtomically(const std::string& path, const std::string& text) {
  const fs::path p(path);
  if (p.has_parent_path()) fs::create_directories(p.parent_path());
  sail::writeFileAtomically(path, text);
}

void checkGltfInputs(const ModalModel& model, int modes, const std::vector<StateRecord>& frames,
                     const GltfOptions& opt, const std::string& path) {
  const ModalModelData& d = model.data();
  if (model.numNodes() == 0 || d.triangles.rows() == 0)
    throw sail::InputError("writeSailGltf(" + path + "): model '" + model.source() +
                           "' has no mesh (nodes and triangles) to draw");
  if (modes < 0 || modes > model.numModes())
    throw sail::InputError("writeSailGltf(" + path + "): modes = " + std::to_string(modes) +
                           " outside [0, " + std::to_string(model.numModes()) + "]");
  if (frames.empty()) throw sail::InputError("writeSailGltf(" + path + "): no frames");
  if (!(opt.exaggeration > 0) || !std::isfinite(opt.exaggeration))
    throw sail::InputError("writeSailGltf(" + path + "): exaggeration = " +
                           sail::formatNumber(opt.exaggeration) + " must be finite and > 0");
  if (!(opt.playbackSeconds > 0) || !std::isfinite(opt.playbackSeconds))
    throw sail::InputError("writeSailGltf(" + path + "): playbackSeconds = " +
                           sail::formatNumber(opt.playbackSeconds) + " must be finite and > 0");
  if (!opt.captions.empty() && opt.captions.size() != frames.size())
    throw sail::InputError("writeSailGltf(" + path + "): " + std::to_string(opt.captions.size()) +
                           " captions for " + std::to_string(frames.size()) + " frames");
  for (std::size_t f = 0; f < frames.size(); ++f)
    if (frames[f].eta.size() != modes)
      throw sail::InputError("writeSailGltf(" + path + "): frame " + std::to_string(f) + " has " +
                             std::to_string(frames[f].eta.size()) +
                             " modal coordinates, expected " + std::to_string(modes));
}

// Vertices of the two primitives: membrane nodes (used by triangles) and boom nodes.
struct SailVertices {
  std::vector<int> memNodes, boomNodes;
  std::vector<std::uint32_t> triIdx, boomIdx;
  std::vector<std::array<double, 3>> boomOffset;  // [m] of each boom vertex from its node
};

SailVertices sailVertices(const ModalModelData& d, int numNodes) {
  SailVertices v;
  std::vector<int> memOf(numNodes, -1);
  for (int e = 0; e < d.triangles.rows(); ++e)
    for (int c = 0; c < 3; ++c) {
      const int k = d.triangles(e, c);
      if (memOf[k] < 0) {
        memOf[k] = static_cast<int>(v.memNodes.size());
        v.memNodes.push_back(k);
      }
      v.triIdx.push_back(static_cast<std::uint32_t>(memOf[k]));
    }
  // Booms as flat ribbons in the sail plane (three.js morphs triangle meshes, not lines):
  // two vertices per segment end, at the node +- half a ribbon width across the segment.
  const double ribbon = 0.004 * (d.boom_length > 0 ? d.boom_length : 1.0);
  for (int e = 0; e < d.boom_segments.rows(); ++e) {
    const int a = d.boom_segments(e, 0), c = d.boom_segments(e, 1);
    const Eigen::Vector3d dir = (d.nodes.row(c) - d.nodes.row(a)).transpose();
    Eigen::Vector3d across = dir.cross(Eigen::Vector3d::UnitZ());
    if (across.norm() < 1e-12) across = Eigen::Vector3d::UnitX();
    across = 0.5 * ribbon * across.normalized();
    const std::uint32_t base = static_cast<std::uint32_t>(v.boomNodes.size());
    for (int k : {a, c})
      for (double side : {-1.0, 1.0}) {
        v.boomNodes.push_back(k);
        v.boomOffset.push_back({side * across[0], side * across[1], side * across[2]});
      }
    v.boomIdx.insert(v.boomIdx.end(), {base, base + 1, base + 3, base, base + 3, base + 2});
  }
  return v;
}

// Nodal displacements of every frame (unscaled) and the out-of-plane range of the membrane.
struct FrameDisplacements {
  std::vector<Eigen::VectorXd> disp;
  double wRange = 0;     // [m] largest |w| over the frames (1e-12 if none)
  int mostDeformed = 0;  // the frame where it occurs
};

FrameDisplacements frameDisplacements(const ModalModel& model, int modes,
                                      const std::vector<StateRecord>& frames,
                                      const std::vector<int>& memNodes) {
  const ModalModelData& d = model.data();
  const int nf = static_cast<int>(frames.size());
  FrameDisplacements fd;
  fd.disp.resize(nf);
  double maxW = 0;
  for (int f = 0; f < nf; ++f) {
    fd.disp[f] = modes > 0 ? Eigen::VectorXd(d.Phi_nodes.leftCols(modes) * frames[f].eta)
                           : Eigen::VectorXd::Zero(3 * model.numNodes());
    double m = 0;
    for (int k : memNodes) m = std::max(m, std::abs(fd.disp[f][3 * k + 2]));
    if (m > maxW) {
      maxW = m;
      fd.mostDeformed = f;
    }
  }
  fd.wRange = maxW > 0 ? maxW : 1e-12;
  return fd;
}

std::vector<float> positionsOf(const ModalModelData& d, const std::vector<int>& nodes,
                               const std::vector<std::array<double, 3>>* offset = nullptr) {
  std::vector<float> p;
  for (std::size_t i = 0; i < nodes.size(); ++i)
    for (int c = 0; c < 3; ++c)
      p.push_back(static_cast<float>(d.nodes(nodes[i], c) + (offset ? (*offset)[i][c] : 0.0)));
  return p;
}

// Morph targets: all frames of a primitive in one buffer view.
json addMorphTargets(Builder& b, const std::vector<int>& nodes, const FrameDisplacements& fd,
                     double exaggeration) {
  const int nf = static_cast<int>(fd.disp.size());
  json list = json::array();
  const std::size_t bytes = nodes.size() * 3 * sizeof(float);
  std::vector<std::vector<float>> all(nf);
  for (int f = 0; f < nf; ++f)
    for (int k : nodes)
      for (int c = 0; c < 3; ++c)
        all[f].push_back(static_cast<float>(exaggeration * fd.disp[f][3 * k + c]));
  std::size_t first = 0;
  for (int f = 0; f < nf; ++f) {
    const std::size_t at = b.append(all[f].data(), bytes);
    if (f == 0) first = at;
  }
  const int view = b.view(first, bytes * nf, 34962);
  for (int f = 0; f < nf; ++f)
    list.push_back({{"POSITION", b.floatsInView(view, bytes * f, all[f], 3, true)}});
  return list;
}

// The membrane and boom primitives of the sail mesh (attributes, indices, morph targets).
json addSailPrimitives(Builder& b, const ModalModelData& d, const SailVertices& v,
                       const FrameDisplacements& fd, double exaggeration) {
  const bool booms = !v.boomIdx.empty();
  std::vector<float> memColor, memNormal, boomColor;
  for (int k : v.memNodes) {
    const Rgb c = calcSmoothColor(fd.disp[fd.mostDeformed][3 * k + 2], -fd.wRange, fd.wRange);
    memColor.insert(memColor.end(), {float(c[0]), float(c[1]), float(c[2])});
    memNormal.insert(memNormal.end(), {0.f, 0.f, 1.f});
  }
  for (std::size_t k = 0; k < v.boomNodes.size(); ++k)
    boomColor.insert(boomColor.end(), {0.62f, 0.62f, 0.68f});

  json memAttr = {{"POSITION", b.floats(positionsOf(d, v.memNodes), 3, true, 34962)},
                  {"NORMAL", b.floats(memNormal, 3, false, 34962)},
                  {"COLOR_0", b.floats(memColor, 3, false, 34962)}};
  const int memIndices = b.indices(v.triIdx);
  json boomAttr;
  int boomIndices = -1;
  if (booms) {
    std::vector<float> boomNormal;
    for (std::size_t k = 0; k < v.boomNodes.size(); ++k)
      boomNormal.insert(boomNormal.end(), {0.f, 0.f, 1.f});
    boomAttr = {{"POSITION", b.floats(positionsOf(d, v.boomNodes, &v.boomOffset), 3, true, 34962)},
                {"NORMAL", b.floats(boomNormal, 3, false, 34962)},
                {"COLOR_0", b.floats(boomColor, 3, false, 34962)}};
    boomIndices = b.indices(v.boomIdx);
  }
  json memTargets = addMorphTargets(b, v.memNodes, fd, exaggeration);
  json boomTargets = booms ? addMorphTargets(b, v.boomNodes, fd, exaggeration) : json::array();
  json sailPrims = json::array();
  sailPrims.push_back({{"attributes", memAttr},
                       {"indices", memIndices},
                       {"material", 0},
                       {"mode", 4},
                       {"targets", memTargets}});
  if (booms)
    sailPrims.push_back({{"attributes", boomAttr},
                         {"indices", boomIndices},
                         {"material", 0},
                         {"mode", 4},
                         {"targets", boomTargets}});
  return sailPrims;
}

// Inertial triad (x red, y green, z blue, 0.4 boom lengths) and the Sun direction (yellow):
// the accessors of its positions and colours.
std::pair<int, int> addTriad(Builder& b, const ModalModelData& d, const GltfOptions& opt,
                             const std::string& path) {
  const double L = d.boom_length > 0 ? d.boom_length : 1.0;
  std::vector<float> triadPos, triadCol;
  const double sn = std::sqrt(opt.sun_I[0] * opt.sun_I[0] + opt.sun_I[1] * opt.sun_I[1] +
                              opt.sun_I[2] * opt.sun_I[2]);
  if (!(sn > 0) || !std::isfinite(sn))
    throw sail::InputError("writeSailGltf(" + path + "): Sun direction must be non-zero");
  const float sx = float(1.5 * opt.sun_I[0] / sn), sy = float(1.5 * opt.sun_I[1] / sn),
              sz = float(1.5 * opt.sun_I[2] / sn);
  const float axes[4][6] = {{1, 0, 0, 0.95f, 0.3f, 0.3f},
                            {0, 1, 0, 0.35f, 0.9f, 0.35f},
                            {0, 0, 1, 0.45f, 0.6f, 1.0f},
                            {sx, sy, sz, 1.0f, 0.8f, 0.0f}};
  for (const auto& a : axes) {
    const float len = static_cast<float>(0.45 * L);
    triadPos.insert(triadPos.end(), {0, 0, 0, len * a[0], len * a[1], len * a[2]});
    for (int k = 0; k < 2; ++k) triadCol.insert(triadCol.end(), {a[3], a[4], a[5]});
  }
  const int triadPosAcc = b.floats(triadPos, 3, true, 34962);
  const int triadColAcc = b.floats(triadCol, 3, false, 34962);
  return {triadPosAcc, triadColAcc};
}

// Animation samplers' accessors: key times, attitude (x, y, z, w), morph weights.
struct AnimationAccessors {
  int time, rotation, weights;
};

AnimationAccessors addAnimation(Builder& b, const std::vector<StateRecord>& frames,
                                const GltfOptions& opt, const std::string& path) {
  const int nf = static_cast<int>(frames.size());
  const double t0 = frames.front().time, t1 = frames.back().time;
  std::vector<float> times(nf), rot, weights;
  for (int f = 0; f < nf; ++f)
    times[f] = static_cast<float>(t1 > t0 ? opt.playbackSeconds * (frames[f].time - t0) / (t1 - t0)
                                          : (nf > 1 ? opt.playbackSeconds * f / (nf - 1) : 0.0));
  for (int f = 1; f < nf; ++f)
    if (!(times[f] > times[f - 1]))
      throw sail::InputError("writeSailGltf(" + path + "): frame times must increase (frame " +
                             std::to_string(f) + ")");
  Eigen::Vector4d prev(1, 0, 0, 0);
  for (int f = 0; f < nf; ++f) {
    Eigen::Vector4d q = frames[f].q.head<4>();  // (w, x, y, z)
    const double n = q.norm();
    if (!(n > 0)) throw sail::InputError("writeSailGltf(" + path + "): zero quaternion");
    q /= n;
    if (q.dot(prev) < 0) q = -q;  // same hemisphere: LINEAR is the short slerp
    prev = q;
    rot.insert(rot.end(), {float(q[1]), float(q[2]), float(q[3]), float(q[0])});
    for (int g = 0; g < nf; ++g) weights.push_back(g == f ? 1.f : 0.f);
  }
  const int timeAcc = b.floats(times, 1, true);
  const int rotAcc = b.floats(rot, 4, false);
  const int weightAcc = b.floats(weights, 1, false);
  return {timeAcc, rotAcc, weightAcc};
}

// The glTF document: scene graph, meshes, materials, the animation and the embedded buffer.
json gltfDocument(const Builder& b, const json& sailPrims, std::pair<int, int> triad,
                  const AnimationAccessors& anim, const std::vector<StateRecord>& frames,
                  const GltfOptions& opt, double wRange) {
  const int nf = static_cast<int>(frames.size());
  std::vector<float> w0(nf, 0.f);
  w0[0] = 1.f;
  json meshes =
      json::array({{{"name", "sail"}, {"primitives", sailPrims}, {"weights", w0}},
                   {{"name", "inertial"},
                    {"primitives",
                     {{{"attributes", {{"POSITION", triad.first}, {"COLOR_0", triad.second}}},
                       {"material", 1},
                       {"mode", 1}}}}}});
  json simTimes = json::array();
  for (const auto& fr : frames) simTimes.push_back(fr.time);
  const Eigen::Vector4d q0 = frames.front().q.head<4>().normalized();
  return {{"asset",
           {{"version", "2.0"},
            {"generator", "sailsim sail_render"},
            {"extras",
             {{"title", opt.title},
              {"simTime", simTimes},
              {"playbackSeconds", opt.playbackSeconds},
              {"exaggeration", opt.exaggeration},
              {"wRange", {-wRange, wRange}},
              {"captions", opt.captions}}}}},
          {"scene", 0},
          {"scenes", {{{"nodes", {0}}}}},
          {"nodes",
           {{{"name", "Ground (z up)"},
             {"rotation", {-std::sqrt(0.5), 0.0, 0.0, std::sqrt(0.5)}},
             {"children", {1, 2}}},
            {{"name", "sail"}, {"mesh", 0}, {"rotation", {q0[1], q0[2], q0[3], q0[0]}}},
            {{"name", "inertial"}, {"mesh", 1}}}},
          {"meshes", meshes},
          {"materials",
           {{{"name", "membrane"},
             {"doubleSided", true},
             {"pbrMetallicRoughness", {{"metallicFactor", 0.0}, {"roughnessFactor", 0.8}}}},
            {{"name", "lines"},
             {"pbrMetallicRoughness", {{"metallicFactor", 0.0}, {"roughnessFactor", 1.0}}}}}},
          {"animations",
           {{{"name", "run"},
             {"samplers",
              {{{"input", anim.time}, {"output", anim.rotation}, {"interpolation", "LINEAR"}},
               {{"input", anim.time}, {"output", anim.weights}, {"interpolation", "LINEAR"}}}},
             {"channels",
              {{{"sampler", 0}, {"target", {{"node", 1}, {"path", "rotation"}}}},
               {{"sampler", 1}, {"target", {{"node", 1}, {"path", "weights"}}}}}}}}},
          {"accessors", b.accessors},
          {"bufferViews", b.bufferViews},
          {"buffers",
           {{{"byteLength", b.bin.size()},
             {"uri", "data:application/octet-stream;base64," + base64(b.bin)}}}}};
}

}  // namespace

std::string defaultThreeJsDir() { return SAIL_THREE_JS_DIR; }

void writeSailGltf(const ModalModel& model, int modes, const std::vector<StateRecord>& frames,
                   const GltfOptions& opt, const std::string& path) {
  checkGltfInputs(model, modes, frames, opt, path);
  const ModalModelData& d = model.data();
  const SailVertices v = sailVertices(d, model.numNodes());
  const FrameDisplacements fd = frameDisplacements(model, modes, frames, v.memNodes);
  Builder b;
  const json sailPrims = addSailPrimitives(b, d, v, fd, opt.exaggeration);
  const std::pair<int, int> triad = addTriad(b, d, opt, path);
  const AnimationAccessors anim = addAnimation(b, frames, opt, path);
  writeAtomically(path, gltfDocument(b, sailPrims, triad, anim, frames, opt, fd.wRange).dump());
}

namespace {

// The viewer page up to the embedded glTF (which follows in a <script type="application/json">).
const char* const kViewerHead = R"(<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>sailsim viewer</title>
<style>
 html,body{margin:0;height:100%;background:#05070f;color:#ddd;font:14px sans-serif;overflow:hidden}
 #bar{position:absolute;left:0;right:0;bottom:0;padding:8px 12px;background:rgba(0,0,0,.55);
      display:flex;gap:12px;align-items:center}
 #slider{flex:1} #info{position:absolute;left:12px;top:10px;white-space:pre;
      background:rgba(0,0,0,.45);padding:6px 10px} button{font:14px sans-serif;width:80px}
</style></head><body>
<div id="info"></div>
<div id="bar"><button id="play">pause</button>
<input id="slider" type="range" min="0" max="1000" value="0"><span id="time"></span></div>
<script type="application/json" id="gltf">)";

// The viewer's own script (after three.js, its loaders and the colour table VIRIDIS).
const char* const kViewerScript = R"(
// sailsim viewer: plays the glTF animation, recolours the membranes by the blended
// out-of-plane displacement each frame, a slider sets the time, #t=F (0..1) a fixed time.
const renderer = new THREE.WebGLRenderer({antialias: true, preserveDrawingBuffer: true});
renderer.setPixelRatio(window.devicePixelRatio);
renderer.setSize(window.innerWidth, window.innerHeight);
document.body.appendChild(renderer.domElement);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0x070a16);
scene.add(new THREE.AmbientLight(0xffffff, 0.45));
const key = new THREE.DirectionalLight(0xffffff, 0.7);
const camera = new THREE.PerspectiveCamera(35, window.innerWidth / window.innerHeight, 1, 1e5);
camera.add(key); key.position.set(-1, 1, 1); scene.add(camera);
const controls = new THREE.OrbitControls(camera, renderer.domElement);
const slider = document.getElementById('slider'), playBtn = document.getElementById('play');
const timeLabel = document.getElementById('time'), info = document.getElementById('info');
let mixer = null, action = null, clipLength = 1, playing = true, extras = {}, sailMesh = null;
let baseZ = null, lastT = -1;
const clock = new THREE.Clock();
function viridis(x) {
  x = Math.min(1, Math.max(0, x)) * 16; const i = Math.min(15, Math.floor(x)), f = x - i;
  const a = VIRIDIS[i], b = VIRIDIS[i + 1];
  return [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]), a[2] + f * (b[2] - a[2])];
}
function recolour() {
  if (!sailMesh || !sailMesh.morphTargetInfluences) return;
  const g = sailMesh.geometry, pos = g.attributes.position, col = g.attributes.color;
  const morphs = g.morphAttributes.position, infl = sailMesh.morphTargetInfluences;
  const relative = !!g.morphTargetsRelative, n = pos.count;
  const w = new Float32Array(n), range = extras.wRange || [-1, 1], s = extras.exaggeration || 1;
  for (let k = 0; k < infl.length; ++k) {
    if (infl[k] === 0) continue;
    const m = morphs[k].array;
    for (let v = 0; v < n; ++v) w[v] += infl[k] * (relative ? m[3 * v + 2] : m[3 * v + 2] - baseZ[v]);
  }
  for (let v = 0; v < n; ++v) {
    const c = viridis((w[v] / s - range[0]) / (range[1] - range[0]));
    col.array[3 * v] = c[0]; col.array[3 * v + 1] = c[1]; col.array[3 * v + 2] = c[2];
  }
  col.needsUpdate = true;
}
function showTime(t) {
  const times = extras.simTime || [0], n = times.length;
  const f = clipLength > 0 ? Math.min(1, Math.max(0, t / clipLength)) : 0;
  const x = f * (n - 1), i = Math.min(n - 1, Math.round(x));
  const sim = n > 1 ? times[Math.floor(x)] + (x - Math.floor(x)) * ((times[Math.min(n - 1, Math.floor(x) + 1)]) - times[Math.floor(x)]) : times[0];
  timeLabel.textContent = 't = ' + sim.toFixed(1) + ' s';
  const cap = (extras.captions && extras.captions[i]) || '';
  info.textContent = (extras.title || '') + (cap ? '\n' + cap : '') +
      '\ndeflection x ' + Number(extras.exaggeration || 1).toPrecision(4) + ', drag to orbit, wheel to zoom';
  slider.value = Math.round(1000 * f);
}
function setTime(t) { if (!mixer) return; mixer.setTime(t); lastT = t; recolour(); showTime(t); }
playBtn.onclick = () => { playing = !playing; playBtn.textContent = playing ? 'pause' : 'play'; };
slider.oninput = () => { playing = false; playBtn.textContent = 'play'; setTime(slider.value / 1000 * clipLength); };
function hashTime() {
  const m = /t=([0-9.]+)/.exec(window.location.hash);
  return m ? Math.min(1, Math.max(0, parseFloat(m[1]))) : null;
}
window.addEventListener('hashchange', () => { const f = hashTime(); if (f !== null) { playing = false; playBtn.textContent = 'play'; setTime(f * clipLength); } });
window.addEventListener('resize', () => {
  camera.aspect = window.innerWidth / window.innerHeight; camera.updateProjectionMatrix();
  renderer.setSize(window.innerWidth, window.innerHeight);
});
new THREE.GLTFLoader().parse(document.getElementById('gltf').textContent, '', (gltf) => {
  extras = (gltf.parser && gltf.parser.json.asset.extras) || {};
  scene.add(gltf.scene);
  gltf.scene.traverse((o) => { if (o.isMesh && o.morphTargetInfluences && !sailMesh) sailMesh = o; });
  if (sailMesh) {
    const p = sailMesh.geometry.attributes.position.array; baseZ = new Float32Array(p.length / 3);
    for (let v = 0; v < baseZ.length; ++v) baseZ[v] = p[3 * v + 2];
    if (sailMesh.material) { sailMesh.material.vertexColors = THREE.VertexColors; sailMesh.material.needsUpdate = true; }
  }
  const box = new THREE.Box3().setFromObject(gltf.scene), size = box.getSize(new THREE.Vector3()).length();
  const c = box.getCenter(new THREE.Vector3());
  controls.target.copy(c);
  // Oblique view from 35 deg above the initial sail plane (Ground z is glTF y).
  camera.position.set(c.x + 0.55 * size, c.y + 0.75 * size, c.z + 1.0 * size); controls.update();
  if (gltf.animations.length) {
    mixer = new THREE.AnimationMixer(gltf.scene);
    action = mixer.clipAction(gltf.animations[0]); action.play();
    clipLength = gltf.animations[0].duration;
  }
  const f = hashTime();
  if (f !== null) { playing = false; playBtn.textContent = 'play'; }
  setTime((f || 0) * clipLength);
  renderer.render(scene, camera);
  document.title = 'sailsim viewer ready';
}, (err) => { info.textContent = 'glTF error: ' + err; document.title = 'sailsim viewer error'; });
function animate() {
  requestAnimationFrame(animate);
  if (mixer && playing) { let t = lastT + clock.getDelta(); if (t > clipLength) t = 0; setTime(t); } else clock.getDelta();
  controls.update();
  renderer.render(scene, camera);
}
animate();
</script></body></html>
)";

}  // namespace

void writeViewerHtml(const std::string& gltfPath, const std::string& htmlPath,
                     const std::string& threeDir) {
  const fs::path dir(threeDir);
  const std::string three = readText((dir / "build" / "three.min.js").string());
  const std::string loader = readText((dir / "examples/js/loaders/GLTFLoader.js").string());
  const std::string orbit = readText((dir / "examples/js/controls/OrbitControls.js").string());
  std::string gltf = readText(gltfPath);
  // Inside a <script> element only "</" could end it early; JSON never needs it unescaped.
  for (std::size_t at = 0; (at = gltf.find("</", at)) != std::string::npos; at += 3)
    gltf.replace(at, 2, "<\\/");
  json viridis = json::array();
  for (int i = 0; i <= 16; ++i) {
    const Rgb c = calcSmoothColor(i / 16.0, 0, 1);
    viridis.push_back({c[0], c[1], c[2]});
  }
  std::ostringstream h;
  h << kViewerHead << gltf << "</script>\n<script>\n"
    << three << "\n</script>\n<script>\n"
    << loader << "\n</script>\n<script>\n"
    << orbit << "\n</script>\n<script>\nconst VIRIDIS = " << viridis.dump() << ";\n"
    << kViewerScript;
  writeAtomically(htmlPath, h.str());
}

}  // namespace sail
