#pragma once
/// \file gltf.h
/// The sail as an animated glTF 2.0 file, and a self-contained HTML viewer for it (three.js
/// inlined, so the page works offline from a file:// URL).
///
/// \par What the glTF holds (one .gltf JSON file, the binary buffer embedded as a base64 data URI)
/// - Scene root node "Ground (z up)": rotation -90 deg about x, so Ground's z (the Sun of the
///   paper maneuver) is glTF's y up; below it the inertial triad and Sun direction (mesh
///   "inertial", LINES with COLOR_0) and the node "sail" (the body frame B at the CM).
/// - Mesh "sail": primitive 0 the membranes (TRIANGLES; POSITION = undeformed node positions
///   in B [m], NORMAL, COLOR_0 = displacement colours of the most deformed frame), primitive 1
///   the booms (grey ribbons 0.4 % of a boom length wide in the sail plane, TRIANGLES: three.js
///   morphs triangle meshes only). One morph target per frame (POSITION displacements =
///   exaggeration x Phi eta of that frame, in B), so the deformation is exact at every frame and
///   linearly blended between frames.
/// - Animation "run": node "sail" rotation (the attitude quaternion, LINEAR = slerp) and its
///   morph weights (frame k: weight 1 on target k), sampled at the frames' playback times; node
///   "chase_frame" rotation: R_IF of the PNG frames' chase camera (Camera::calcChaseRotation,
///   Camera::makeSailView(side, ChaseBody)), whose pose in F is `extras.camera`.
/// - Primitive 2 of mesh "sail": the four vanes (calcVaneTriangle_B at their angles, moved with
///   the exaggerated tip displacement; morph targets like the membranes; unlit light grey).
/// - `extras` of the asset: simulation times of the frames (`simTime`), playback seconds,
///   exaggeration, the w range [m] of the colours, the title, and per-frame caption lines,
///   which the viewer shows and uses to recolour the membranes by the blended displacement.
/// Translation of the CM is not animated (the sail stays at the origin of the view).

#include <array>
#include <string>
#include <vector>

#include "sail/modal_model/modal_model.h"
#include "sail/render/state_history.h"

namespace sail {

struct GltfOptions {
  double exaggeration = 1;               ///< [-] > 0, deflection scale of the morph targets
  double playbackSeconds = 20;           ///< [s] > 0, animation length (frames evenly in it if the
                                         ///< simulation times are all equal, else proportional)
  std::string title;                     ///< shown by the viewer
  std::vector<std::string> captions;     ///< one line per frame (or empty)
  std::array<double, 3> sun_I{0, 0, 1};  ///< Sun direction in Ground (drawn yellow)
  /// [m] colour range of the membranes (w elastic, unscaled) and of the viewer's legend; when
  /// wRange[0] >= wRange[1], the range of w over the frames written.
  std::array<double, 2> wRange{0, 0};
  int every = 1;  ///< recorded in extras: the frames are every `every`-th saved state
};

/// Size limit of the files of writeSailGltf and writeViewerHtml that sail_render keeps by
/// choosing the frame count (a browser opens a 50 MB page in seconds; 333 MB took 73 s).
inline constexpr double kGltfSizeLimitBytes = 50e6;
/// Frames that sail_render --gltf writes by default (at most; fewer if the size limit needs it).
inline constexpr int kGltfDefaultFrames = 400;
/// Upper bound [bytes] of writeSailGltf's file for \p frames frames of \p model (base64 buffer:
/// morph targets and the frames x frames weights, plus the JSON per frame).
double estimateGltfBytes(const ModalModel& model, int frames);

/// Writes \p frames (>= 1 states of a sail of \p model with \p modes modes; eta sizes must be
/// \p modes) as an animated glTF 2.0 file to \p path (atomically). sail::InputError
/// naming the problem for bad input (no mesh, sizes, options).
void writeSailGltf(const ModalModel& model, int modes, const std::vector<StateRecord>& frames,
                   const GltfOptions& options, const std::string& path);

/// Writes a self-contained viewer page \p htmlPath for the glTF file \p gltfPath (its text is
/// embedded): three.js, GLTFLoader and OrbitControls read from \p threeDir (the folder of
/// Debian's libjs-three: build/three.min.js, examples/js/loaders/GLTFLoader.js,
/// examples/js/controls/OrbitControls.js) and inlined. Controls: play/pause, a time slider,
/// orbit (drag), zoom (wheel). URL hash `#t=F` (F in [0, 1]) shows that fraction of the
/// animation, paused. Throws sail::IoError naming a missing file.
void writeViewerHtml(const std::string& gltfPath, const std::string& htmlPath,
                     const std::string& threeDir);

/// Default folder of three.js (Debian libjs-three), set at build time (SAIL_THREE_JS_DIR).
std::string defaultThreeJsDir();

}  // namespace sail
