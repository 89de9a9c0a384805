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

#include "base64.h"
#include "sail/common/errors.h"
#include "sail/common/files.h"
#include "sail/geometry/constants.h"
#include "sail/render/camera.h"
#include "sail/render/overlay.h"
#include "sail/render/sail_view.h"

#ifndef SAIL_THREE_JS_DIR
#define SAIL_THREE_JS_DIR "/usr/share/javascript/three"
#endif

namespace sail {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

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

// Nodal displacements of every frame (unscaled) and the out-of-plane colour range.
struct FrameDisplacements {
  std::vector<Eigen::VectorXd> disp;
  double wMin = 0, wMax = 0;  // [m] colour range (options.wRange, else over the frames' nodes)
  int mostDeformed = 0;       // the frame of the largest |w| of a membrane node
};

FrameDisplacements frameDisplacements(const ModalModel& model, int modes,
                                      const std::vector<StateRecord>& frames,
                                      const std::vector<int>& memNodes, const GltfOptions& opt) {
  const ModalModelData& d = model.data();
  const int nf = static_cast<int>(frames.size());
  FrameDisplacements fd;
  fd.disp.resize(nf);
  double maxW = 0, lo = 0, hi = 0;
  for (int f = 0; f < nf; ++f) {
    fd.disp[f] = modes > 0 ? Eigen::VectorXd(d.Phi_nodes.leftCols(modes) * frames[f].eta)
                           : Eigen::VectorXd::Zero(3 * model.numNodes());
    double m = 0;
    for (int k : memNodes) m = std::max(m, std::abs(fd.disp[f][3 * k + 2]));
    for (int k = 0; k < model.numNodes(); ++k) {
      lo = std::min(lo, fd.disp[f][3 * k + 2]);
      hi = std::max(hi, fd.disp[f][3 * k + 2]);
    }
    if (m > maxW) {
      maxW = m;
      fd.mostDeformed = f;
    }
  }
  if (opt.wRange[0] < opt.wRange[1]) {
    lo = opt.wRange[0];
    hi = opt.wRange[1];
  }
  if (!(hi > lo)) {  // a flat sail: a symmetric range around 0 (all one colour)
    lo = -1e-12;
    hi = 1e-12;
  }
  fd.wMin = lo;
  fd.wMax = hi;
  return fd;
}

// The vanes of every frame: 3 vertices per vane (calcVaneTriangle_B at the frame's angles, moved
// by the exaggerated displacement of the tip node), in B; base = the vanes at zero angles.
struct VaneFrames {
  std::vector<float> base;                 // 12 x 3
  std::vector<std::vector<float>> offset;  // per frame: 12 x 3 morph displacements
};

VaneFrames vaneFrames(const ModalModel& model, const std::vector<StateRecord>& frames,
                      const FrameDisplacements& fd, double exaggeration) {
  VaneFrames v;
  std::array<int, kNumVanes> tip;
  for (int i = 0; i < kNumVanes; ++i) {
    tip[i] = findTipNode(model, i);
    for (const Eigen::Vector3d& p : calcVaneTriangle_B(model, i, 0, 0))
      for (int c = 0; c < 3; ++c) v.base.push_back(float(p[c]));
  }
  for (std::size_t f = 0; f < frames.size(); ++f) {
    std::vector<float> off;
    for (int i = 0; i < kNumVanes; ++i) {
      const Eigen::Vector3d move =
          tip[i] >= 0 ? Eigen::Vector3d(exaggeration * fd.disp[f].segment<3>(3 * tip[i]))
                      : Eigen::Vector3d::Zero();
      const auto tri =
          calcVaneTriangle_B(model, i, frames[f].alpha[2 * i], frames[f].alpha[2 * i + 1]);
      for (const Eigen::Vector3d& p : tri)
        for (int c = 0; c < 3; ++c) off.push_back(float(p[c] + move[c]) - v.base[off.size()]);
    }
    v.offset.push_back(off);
  }
  return v;
}

std::vector<float> positionsOf(const ModalModelData& d, const std::vector<int>& nodes,
                               const std::vector<std::array<double, 3>>* offset = nullptr) {
  std::vector<float> p;
  for (std::size_t i = 0; i < nodes.size(); ++i)
    for (int c = 0; c < 3; ++c)
      p.push_back(static_cast<float>(d.nodes(nodes[i], c) + (offset ? (*offset)[i][c] : 0.0)));
  return p;
}

// Morph targets given per frame (floats x 3 per vertex): all frames in one buffer view.
json addTargets(Builder& b, const std::vector<std::vector<float>>& all) {
  const int nf = static_cast<int>(all.size());
  json list = json::array();
  const std::size_t bytes = all.front().size() * sizeof(float);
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

// Morph targets of mesh nodes: exaggeration x Phi eta of each frame at \p nodes.
json addMorphTargets(Builder& b, const std::vector<int>& nodes, const FrameDisplacements& fd,
                     double exaggeration) {
  const int nf = static_cast<int>(fd.disp.size());
  std::vector<std::vector<float>> all(nf);
  for (int f = 0; f < nf; ++f)
    for (int k : nodes)
      for (int c = 0; c < 3; ++c)
        all[f].push_back(static_cast<float>(exaggeration * fd.disp[f][3 * k + c]));
  return addTargets(b, all);
}

// The vanes' primitive (12 vertices, 4 triangles, unlit material 2).
json addVanePrimitive(Builder& b, const VaneFrames& v) {
  std::vector<float> color, normal;
  for (std::size_t k = 0; k < v.base.size() / 3; ++k) {
    color.insert(color.end(), {0.85f, 0.85f, 0.9f});
    normal.insert(normal.end(), {0.f, 0.f, 1.f});
  }
  std::vector<std::uint32_t> idx;
  for (std::uint32_t k = 0; k < v.base.size() / 3; ++k) idx.push_back(k);
  json attr = {{"POSITION", b.floats(v.base, 3, true, 34962)},
               {"NORMAL", b.floats(normal, 3, false, 34962)},
               {"COLOR_0", b.floats(color, 3, false, 34962)}};
  const int indices = b.indices(idx);
  return {{"attributes", attr},
          {"indices", indices},
          {"material", 2},
          {"mode", 4},
          {"targets", addTargets(b, v.offset)}};
}

// The membrane and boom primitives of the sail mesh (attributes, indices, morph targets).
json addSailPrimitives(Builder& b, const ModalModelData& d, const SailVertices& v,
                       const FrameDisplacements& fd, double exaggeration) {
  const bool booms = !v.boomIdx.empty();
  std::vector<float> memColor, memNormal, boomColor;
  for (int k : v.memNodes) {
    const Rgb c = calcSmoothColor(fd.disp[fd.mostDeformed][3 * k + 2], fd.wMin, fd.wMax);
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
  int time, rotation, weights, chase;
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
  Eigen::Vector4d prev(1, 0, 0, 0), prevChase(1, 0, 0, 0);
  std::vector<float> chase;
  const Camera camera = Camera::makeSailView(1.0, Camera::Mode::ChaseBody);
  for (int f = 0; f < nf; ++f) {
    Eigen::Vector4d q = frames[f].q.head<4>();  // (w, x, y, z)
    const double n = q.norm();
    if (!(n > 0)) throw sail::InputError("writeSailGltf(" + path + "): zero quaternion");
    q /= n;
    if (q.dot(prev) < 0) q = -q;  // same hemisphere: LINEAR is the short slerp
    prev = q;
    rot.insert(rot.end(), {float(q[1]), float(q[2]), float(q[3]), float(q[0])});
    for (int g = 0; g < nf; ++g) weights.push_back(g == f ? 1.f : 0.f);
    const SimTK::Quaternion qf =
        camera.calcChaseRotation(SimTK::Rotation(SimTK::Quaternion(q[0], q[1], q[2], q[3])))
            .convertRotationToQuaternion();
    Eigen::Vector4d c(qf[0], qf[1], qf[2], qf[3]);
    if (c.dot(prevChase) < 0) c = -c;
    prevChase = c;
    chase.insert(chase.end(), {float(c[1]), float(c[2]), float(c[3]), float(c[0])});
  }
  const int timeAcc = b.floats(times, 1, true);
  const int rotAcc = b.floats(rot, 4, false);
  const int weightAcc = b.floats(weights, 1, false);
  const int chaseAcc = b.floats(chase, 4, false);
  return {timeAcc, rotAcc, weightAcc, chaseAcc};
}

// The glTF document: scene graph, meshes, materials, the animation and the embedded buffer.
json gltfDocument(const Builder& b, const json& sailPrims, std::pair<int, int> triad,
                  const AnimationAccessors& anim, const std::vector<StateRecord>& frames,
                  const GltfOptions& opt, const FrameDisplacements& fd, double side) {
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
  // The PNG frames' chase camera (Camera::makeSailView) for this sail, its pose in F.
  const Camera cam = Camera::makeSailView(side, Camera::Mode::ChaseBody);
  auto vec = [](const SimTK::Vec3& v) { return json::array({v[0], v[1], v[2]}); };
  const json camera = {{"position_F", vec(cam.getPosition())},
                       {"target_F", vec(cam.getTarget())},
                       {"up_F", vec(cam.getUp())},
                       {"fovYDeg", cam.getFieldOfView() * 180 / 3.14159265358979323846},
                       {"chaseLagFraction", cam.getChaseLagFraction()},
                       {"chaseMaxTiltDeg", cam.getChaseMaxTilt() * 180 / 3.14159265358979323846}};
  return {{"asset",
           {{"version", "2.0"},
            {"generator", "sailsim sail_render"},
            {"extras",
             {{"title", opt.title},
              {"simTime", simTimes},
              {"playbackSeconds", opt.playbackSeconds},
              {"exaggeration", opt.exaggeration},
              {"every", opt.every},
              {"wRange", {fd.wMin, fd.wMax}},
              {"legend", "w elastic [m]"},
              {"camera", camera},
              {"captions", opt.captions}}}}},
          {"extensionsUsed", {"KHR_materials_unlit"}},
          {"scene", 0},
          {"scenes", {{{"nodes", {0}}}}},
          {"nodes",
           {{{"name", "Ground (z up)"},
             {"rotation", {-std::sqrt(0.5), 0.0, 0.0, std::sqrt(0.5)}},
             {"children", {1, 2, 3}}},
            {{"name", "sail"}, {"mesh", 0}, {"rotation", {q0[1], q0[2], q0[3], q0[0]}}},
            {{"name", "inertial"}, {"mesh", 1}},
            {{"name", "chase_frame"}}}},
          {"meshes", meshes},
          {"materials",
           {{{"name", "membrane"},
             {"doubleSided", true},
             {"pbrMetallicRoughness", {{"metallicFactor", 0.0}, {"roughnessFactor", 0.8}}}},
            {{"name", "lines"},
             {"pbrMetallicRoughness", {{"metallicFactor", 0.0}, {"roughnessFactor", 1.0}}}},
            {{"name", "vanes"},
             {"doubleSided", true},
             {"extensions", {{"KHR_materials_unlit", json::object()}}},
             {"pbrMetallicRoughness", {{"metallicFactor", 0.0}, {"roughnessFactor", 1.0}}}}}},
          {"animations",
           {{{"name", "run"},
             {"samplers",
              {{{"input", anim.time}, {"output", anim.rotation}, {"interpolation", "LINEAR"}},
               {{"input", anim.time}, {"output", anim.weights}, {"interpolation", "LINEAR"}},
               {{"input", anim.time}, {"output", anim.chase}, {"interpolation", "LINEAR"}}}},
             {"channels",
              {{{"sampler", 0}, {"target", {{"node", 1}, {"path", "rotation"}}}},
               {{"sampler", 1}, {"target", {{"node", 1}, {"path", "weights"}}}},
               {{"sampler", 2}, {"target", {{"node", 3}, {"path", "rotation"}}}}}}}}},
          {"accessors", b.accessors},
          {"bufferViews", b.bufferViews},
          {"buffers",
           {{{"byteLength", b.bin.size()},
             {"uri", "data:application/octet-stream;base64," + encodeBase64(b.bin)}}}}};
}

}  // namespace

std::string defaultThreeJsDir() { return SAIL_THREE_JS_DIR; }

void writeSailGltf(const ModalModel& model, int modes, const std::vector<StateRecord>& frames,
                   const GltfOptions& opt, const std::string& path) {
  checkGltfInputs(model, modes, frames, opt, path);
  const ModalModelData& d = model.data();
  const SailVertices v = sailVertices(d, model.numNodes());
  const FrameDisplacements fd = frameDisplacements(model, modes, frames, v.memNodes, opt);
  Builder b;
  json sailPrims = addSailPrimitives(b, d, v, fd, opt.exaggeration);
  sailPrims.push_back(addVanePrimitive(b, vaneFrames(model, frames, fd, opt.exaggeration)));
  const std::pair<int, int> triad = addTriad(b, d, opt, path);
  const AnimationAccessors anim = addAnimation(b, frames, opt, path);
  writeAtomically(
      path, gltfDocument(b, sailPrims, triad, anim, frames, opt, fd, calcSailSide(model)).dump());
}

double estimateGltfBytes(const ModalModel& model, int frames) {
  const ModalModelData& d = model.data();
  std::vector<bool> used(model.numNodes(), false);
  for (int e = 0; e < d.triangles.rows(); ++e)
    for (int c = 0; c < 3; ++c) used[d.triangles(e, c)] = true;
  const double vertices = double(std::count(used.begin(), used.end(), true)) +
                          4.0 * d.boom_segments.rows() + 3.0 * kNumVanes;
  const double f = frames;
  // Binary: morph targets, weights (f x f), rotations and times; JSON: 3 morph accessors of
  // about 260 characters and a caption per frame; base64 is 4/3 of the binary.
  const double binary = f * (12.0 * vertices + 4.0 * f + 36.0) + 36.0 * vertices +
                        12.0 * d.triangles.rows() + 24.0 * d.boom_segments.rows();
  return 4.0 / 3.0 * binary + f * (3 * 260.0 + 100.0) + 20000.0;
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
      background:rgba(0,0,0,.45);padding:6px 10px} button,select{font:14px sans-serif}
 #play{width:80px}
 #legend{position:absolute;right:14px;top:50%;transform:translateY(-50%);background:rgba(0,0,0,.45);
      padding:8px 10px;text-align:center}
 #legbody{display:flex;gap:6px;align-items:stretch;margin-top:6px}
 #legbar{width:22px;height:260px;border:1px solid #999}
 #leglabels{position:relative;width:70px;height:260px;text-align:left}
 #leglabels span{position:absolute;left:0;transform:translateY(-50%);white-space:nowrap}
 #nowebgl{display:none;position:absolute;left:10%;right:10%;top:30%;padding:20px;
      background:#402020;border:1px solid #c66;font-size:16px;line-height:1.5}
</style></head><body>
<div id="nowebgl"><b>This viewer needs WebGL, which this browser does not provide.</b><br>
Turn on hardware acceleration (or software WebGL) in the browser's settings, or open the page in
another browser; the .gltf file written beside it opens in any glTF viewer (e.g. Blender).</div>
<div id="info"></div>
<div id="legend"><div id="legtitle">w elastic [m]</div><div id="legbody"><div id="legbar"></div>
<div id="leglabels"><span id="legmax" style="top:0%"></span><span id="legzero"></span>
<span id="legmin" style="top:100%"></span></div></div></div>
<div id="bar"><button id="play">pause</button>
<select id="view"><option value="chase">chase camera</option><option value="inertial">fixed in space</option></select>
<input id="slider" type="range" min="0" max="1000" value="0"><span id="time"></span></div>
<script type="application/json" id="gltf">)";

// The viewer's own script (after three.js, its loaders and the colour table VIRIDIS).
const char* const kViewerScript = R"(
// sailsim viewer: plays the glTF animation, recolours the membranes by the blended
// out-of-plane displacement each frame, a slider sets the time, #t=F (0..1) a fixed time.
// The camera is the PNG frames' chase camera (extras.camera in the animated "chase_frame"),
// orbit and zoom move it within that frame; "fixed in space" keeps it in Ground instead.
function webglAvailable() {
  try {
    const c = document.createElement('canvas');
    return !!(window.WebGLRenderingContext && (c.getContext('webgl') || c.getContext('experimental-webgl')));
  } catch (e) { return false; }
}
function noWebgl(why) {
  document.getElementById('nowebgl').style.display = 'block';
  document.getElementById('bar').style.display = 'none';
  document.getElementById('legend').style.display = 'none';
  document.title = 'sailsim viewer: no WebGL';
  if (why) console.log('no WebGL: ' + why);
}
function viridis(x) {
  x = Math.min(1, Math.max(0, x)) * 16; const i = Math.min(15, Math.floor(x)), f = x - i;
  const a = VIRIDIS[i], b = VIRIDIS[i + 1];
  return [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]), a[2] + f * (b[2] - a[2])];
}
function fmt(v) { return Math.abs(v) < 1e-300 ? '0' : Number(v).toPrecision(3); }
function drawLegend(extras) {
  const r = extras.wRange || [-1, 1], stops = [];
  for (let i = 0; i <= 16; ++i) {
    const c = VIRIDIS[i];
    stops.push('rgb(' + Math.round(255 * c[0]) + ',' + Math.round(255 * c[1]) + ',' + Math.round(255 * c[2]) + ') ' + (100 * i / 16) + '%');
  }
  document.getElementById('legbar').style.background = 'linear-gradient(to top,' + stops.join(',') + ')';
  document.getElementById('legtitle').textContent = extras.legend || 'w elastic [m]';
  document.getElementById('legmax').textContent = fmt(r[1]);
  document.getElementById('legmin').textContent = fmt(r[0]);
  const z = document.getElementById('legzero'), f = (r[1] - 0) / (r[1] - r[0]);
  if (r[0] < 0 && r[1] > 0 && f > 0.12 && f < 0.88) { z.style.top = (100 * f) + '%'; z.textContent = '- 0'; }
}
function startViewer() {
let renderer;
try {
  renderer = new THREE.WebGLRenderer({antialias: true, preserveDrawingBuffer: true});
} catch (e) { noWebgl(e); return; }
renderer.setPixelRatio(window.devicePixelRatio);
renderer.setSize(window.innerWidth, window.innerHeight);
document.body.insertBefore(renderer.domElement, document.body.firstChild);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0x070a16);
scene.add(new THREE.AmbientLight(0xffffff, 0.45));
const key = new THREE.DirectionalLight(0xffffff, 0.7);
const camera = new THREE.PerspectiveCamera(35, window.innerWidth / window.innerHeight, 1, 1e5);
camera.add(key); key.position.set(-1, 1, 1); scene.add(camera);
// The orbit camera lives in the chase frame F (Ground axes, z up); `camera` is it placed by F.
const local = new THREE.PerspectiveCamera(35, window.innerWidth / window.innerHeight, 1, 1e5);
let controls = null;  // made once the frame's up vector is known (OrbitControls reads it then)
const slider = document.getElementById('slider'), playBtn = document.getElementById('play');
const viewSel = document.getElementById('view');
const timeLabel = document.getElementById('time'), info = document.getElementById('info');
let mixer = null, action = null, clipLength = 1, playing = true, extras = {}, sailMesh = null;
let baseZ = null, lastT = -1, chaseNode = null, rootNode = null;
const clock = new THREE.Clock(), qTmp = new THREE.Quaternion();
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
function placeCamera() {
  if (controls) controls.update();
  const frame = viewSel.value === 'chase' ? chaseNode : rootNode;
  if (frame) frame.getWorldQuaternion(qTmp); else qTmp.set(0, 0, 0, 1);
  camera.position.copy(local.position).applyQuaternion(qTmp);
  camera.quaternion.copy(qTmp).multiply(local.quaternion);
  camera.updateMatrixWorld(true);
}
function draw() { if (rootNode) rootNode.updateMatrixWorld(true); placeCamera(); renderer.render(scene, camera); }
function setTime(t) { if (!mixer) return; mixer.setTime(t); lastT = t; recolour(); showTime(t); }
playBtn.onclick = () => { playing = !playing; playBtn.textContent = playing ? 'pause' : 'play'; };
slider.oninput = () => { playing = false; playBtn.textContent = 'play'; setTime(slider.value / 1000 * clipLength); };
function hashTime() {
  const m = /t=([0-9.]+)/.exec(window.location.hash);
  return m ? Math.min(1, Math.max(0, parseFloat(m[1]))) : null;
}
if (/view=inertial/.test(window.location.hash)) viewSel.value = 'inertial';
window.addEventListener('hashchange', () => { const f = hashTime(); if (f !== null) { playing = false; playBtn.textContent = 'play'; setTime(f * clipLength); } });
// The PNG frames are 16:9: a narrower page widens the vertical field to see as much across.
let baseFov = 35;
function fitView() {
  const aspect = window.innerWidth / window.innerHeight, wide = 16 / 9;
  camera.aspect = local.aspect = aspect;
  camera.fov = local.fov = aspect >= wide ? baseFov
      : 2 * Math.atan(Math.tan(baseFov * Math.PI / 360) * wide / aspect) * 180 / Math.PI;
  camera.updateProjectionMatrix(); local.updateProjectionMatrix();
}
window.addEventListener('resize', () => {
  fitView();
  renderer.setSize(window.innerWidth, window.innerHeight);
});
new THREE.GLTFLoader().parse(document.getElementById('gltf').textContent, '', (gltf) => {
  extras = (gltf.parser && gltf.parser.json.asset.extras) || {};
  scene.add(gltf.scene);
  gltf.scene.traverse((o) => {
    if (o.isMesh && o.morphTargetInfluences && !sailMesh) sailMesh = o;
    if (o.name === 'chase_frame') chaseNode = o;
  });
  rootNode = chaseNode ? chaseNode.parent : gltf.scene;
  drawLegend(extras);
  if (sailMesh) {
    const p = sailMesh.geometry.attributes.position.array; baseZ = new Float32Array(p.length / 3);
    for (let v = 0; v < baseZ.length; ++v) baseZ[v] = p[3 * v + 2];
    if (sailMesh.material) { sailMesh.material.vertexColors = THREE.VertexColors; sailMesh.material.needsUpdate = true; }
  }
  const cam = extras.camera, target = new THREE.Vector3();
  if (cam) {
    local.up.fromArray(cam.up_F); local.position.fromArray(cam.position_F);
    target.fromArray(cam.target_F);
    baseFov = cam.fovYDeg;
  } else {  // a glTF without the camera: an oblique view of its bounding box
    const box = new THREE.Box3().setFromObject(gltf.scene), size = box.getSize(new THREE.Vector3()).length();
    local.up.set(0, 0, 1); local.position.set(0.55 * size, -0.75 * size, 0.6 * size);
  }
  const d = local.position.distanceTo(target);
  camera.near = local.near = d / 100; camera.far = local.far = d * 100;
  fitView();
  controls = new THREE.OrbitControls(local, renderer.domElement);
  controls.target.copy(target);
  if (gltf.animations.length) {
    mixer = new THREE.AnimationMixer(gltf.scene);
    action = mixer.clipAction(gltf.animations[0]); action.play();
    clipLength = gltf.animations[0].duration;
  }
  const f = hashTime();
  if (f !== null) { playing = false; playBtn.textContent = 'play'; }
  setTime((f || 0) * clipLength);
  draw();
  document.title = 'sailsim viewer ready';
}, (err) => { info.textContent = 'glTF error: ' + err; document.title = 'sailsim viewer error'; });
function animate() {
  requestAnimationFrame(animate);
  if (mixer && playing) { let t = lastT + clock.getDelta(); if (t > clipLength) t = 0; setTime(t); } else clock.getDelta();
  draw();
}
animate();
}
if (webglAvailable()) startViewer(); else noWebgl('no WebGL context');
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
