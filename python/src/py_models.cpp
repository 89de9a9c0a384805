// sailsim.Model and sailsim.export_model: the modal model files (docs/modal_model.md).
#include <cmath>

#include "common.h"
#include "sail/common/errors.h"
#include "sail/fem_export/fem_modal.h"
#include "sail/fem_export/sail_description.h"
#include "sail/fem_export/sail_fem.h"
#include "sail/geometry/constants.h"

namespace sailpy {
namespace {

constexpr const char* kModelDoc = R"(A reduced modal model of the flexible sail (immutable).

All arrays are read-only NumPy views into the model's memory (no copies); they stay valid as
long as any of them or the Model is alive. SI units, body frame B (mean axes at the CM) unless
stated; the N elastic modes are mass-normalised, so modal coordinates eta are in kg^1/2 m.
Vane force columns: (f1, f2, f3) per vane 1..4 in boom-tip frame K_i components (12 columns);
the 8 lateral columns are `lateral_columns`. Schema: docs/modal_model.md.)";

using Data = sail::ModalModelData;

// A property returning a read-only view of a member of the model's data.
template <class Getter>
void viewProperty(py::class_<PyModel>& c, const char* name, Getter get, const char* doc) {
  c.def_property_readonly(
      name,
      [get](py::object self) {
        const PyModel& m = self.cast<const PyModel&>();
        return get(m.model.data(), self);
      },
      doc);
}

py::dict provenanceDict(const sail::Provenance& p) {
  py::dict d;
  d["software"] = p.software;
  d["created_utc"] = p.created_utc;
  d["source_file"] = p.source_file;
  d["options"] = p.options;
  return d;
}

PyModel loadModel(const std::string& path) {
  requireReadableFile(path, "cannot open modal model file");
  return translateErrors([&] {
    py::gil_scoped_release nogil;
    return PyModel{sail::readModalModel(path), path};
  });
}

PyModel exportModel(py::object sail, int modes, const std::string& select, py::object fmax,
                    py::object out, bool staticCorrection, bool tensionField, int pool) {
  sail::ExportOptions opt;
  if (modes < 1)
    throw py::value_error("export_model: modes = " + std::to_string(modes) +
                          ": expected an integer in [1, 1000000]");
  opt.modes = modes;
  if (!fmax.is_none()) {
    opt.fmax = fmax.cast<double>();
    if (!(opt.fmax > 0) || !std::isfinite(opt.fmax))
      throw py::value_error("export_model: fmax = " + py::str(fmax).cast<std::string>() +
                            ": expected a positive number [Hz]");
  }
  const std::string sel = select.empty() ? (opt.fmax > 0 ? "fmax" : "count") : select;
  if (const auto s = sail::modeSelections().find(sel))
    opt.selection = *s;
  else
    throw py::value_error("export_model: select " +
                          sail::notOneOf(sel, sail::modeSelections().names()));
  if (opt.selection == sail::ModeSelection::Fmax && !(opt.fmax > 0))
    throw py::value_error("export_model: select 'fmax' needs fmax=HZ");
  if (pool < 0)
    throw py::value_error("export_model: pool = " + std::to_string(pool) + ": expected >= 0");
  opt.pool = pool;
  opt.static_correction = staticCorrection;
  opt.tension_field = tensionField;

  // The sail: a file name, or a dict with the same keys (handed over as JSON, which is YAML).
  std::string text, source;
  bool fromFile = false;
  if (py::isinstance<py::dict>(sail)) {
    text = py::module_::import("json").attr("dumps")(sail).cast<std::string>();
    source = "<dict>";
  } else {
    source = py::str(py::module_::import("os").attr("fspath")(sail)).cast<std::string>();
    requireReadableFile(source, "cannot open sail description");
    fromFile = true;
  }
  opt.source_file = source;
  opt.command_line = "sailsim.export_model(" + source + ", modes=" + std::to_string(modes) +
                     ", select=" + sel + ")";
  std::string outPath;
  if (!out.is_none())
    outPath = py::str(py::module_::import("os").attr("fspath")(out)).cast<std::string>();

  return translateErrors([&] {
    py::gil_scoped_release nogil;
    const sail::SailDescription d =
        fromFile ? sail::loadSailDescription(source) : sail::parseSailDescription(text, source);
    const sail::SailFem fem = sail::buildSailFem(d);
    sail::SailModalExport ex = sail::exportSailModalModel(fem, opt);
    PyModel m{sail::ModalModel::fromData(std::move(ex.data), source), outPath};
    if (!outPath.empty()) sail::writeModalModel(m.model, outPath);
    return m;
  });
}

}  // namespace

namespace {

// Model.load, save, truncated and repr.
void bindModelMethods(py::class_<PyModel>& c) {
  c.def_static("load", &loadModel, py::arg("path"),
               "Reads and validates a modal model file (.h5 written by fem_export or "
               "export_model). Raises OSError if it cannot be read and ValueError naming the "
               "file and the dataset for invalid content.");
  c.def(
      "save",
      [](const PyModel& self, const std::string& path) {
        translateErrors([&] {
          py::gil_scoped_release nogil;
          sail::writeModalModel(self.model, path);
          return 0;
        });
      },
      py::arg("path"),
      "Writes the model to an HDF5 file (atomically: temporary name, then rename).");
  c.def(
      "truncated",
      [](const PyModel& self, int n) {
        return translateErrors([&] { return PyModel{self.model.truncated(n), ""}; });
      },
      py::arg("n"), "The first n elastic modes only (1 <= n <= modes).");
  c.def("__repr__", [](const PyModel& s) {
    return "<sailsim.Model " + std::to_string(s.model.numModes()) + " modes, " +
           std::to_string(s.model.numNodes()) + " nodes, mass " +
           sail::formatNumber(s.model->mass) + " kg, from " + s.model.source() + ">";
  });
}

// Counts, scalars, names and provenance.
void bindModelScalars(py::class_<PyModel>& c) {
  c.def_property_readonly(
      "modes", [](const PyModel& s) { return s.model.numModes(); }, "Number N of elastic modes.");
  c.def_property_readonly(
      "num_nodes", [](const PyModel& s) { return s.model.numNodes(); }, "Number of mesh nodes.");
  c.def_property_readonly(
      "path", [](const PyModel& s) { return s.path; },
      "File the model was read from or written to ('' if none).");
  c.def_property_readonly(
      "source", [](const PyModel& s) { return s.model.source(); },
      "Where the model came from (file name, sail file or '<memory>').");
  c.def_property_readonly(
      "mass", [](const PyModel& s) { return s.model->mass; }, "[kg] total mass m.");
  c.def_property_readonly(
      "boom_length", [](const PyModel& s) { return s.model->boom_length; }, "[m] boom length L_b.");
  c.def_property_readonly(
      "vane_area", [](const PyModel& s) { return s.model->vane_area; },
      "[m^2] area A_v of one vane.");
  c.def_property_readonly(
      "area", [](const PyModel& s) { return s.model->area; }, "[m^2] total membrane area.");
  c.def_property_readonly(
      "mode_character", [](const PyModel& s) { return s.model->mode_character; },
      "(N) list of str: what each mode is ('membrane', 'boom out-of-plane', ...).");
  c.def_property_readonly(
      "sail_parameters", [](const PyModel& s) { return s.model->sail_parameters; },
      "The sail description the model was built from (YAML text).");
  c.def_property_readonly(
      "provenance", [](const PyModel& s) { return provenanceDict(s.model->provenance); },
      "dict: software, created_utc, source_file, options.");
  c.def_property_readonly(
      "lateral_columns",
      [](const PyModel& s) {
        return std::vector<int>(s.model->lateral_columns.begin(), s.model->lateral_columns.end());
      },
      "The 8 lateral columns (0-based) of the 12 vane force columns.");
  c.def_property_readonly(
      "frequencies_hz",
      [](const PyModel& s) {
        return py::array_t<double>(s.model->omega.size(), s.model->omega.data())
            .attr("__truediv__")(2 * sail::kPi);
      },
      "[Hz] (N) natural frequencies omega / 2 pi (a new array).");
}

// The model's matrices as read-only NumPy views.
void bindModelArrays(py::class_<PyModel>& c) {
  viewProperty(
      c, "omega", [](const Data& d, py::handle o) { return vectorView(d.omega, o); },
      "[rad/s] (N) natural frequencies, ascending.");
  viewProperty(
      c, "zeta", [](const Data& d, py::handle o) { return vectorView(d.zeta, o); },
      "[-] (N) modal damping ratios.");
  viewProperty(
      c, "inertia", [](const Data& d, py::handle o) { return matrixView(d.inertia, o); },
      "[kg m^2] (3, 3) inertia J about the CM in B.");
  viewProperty(
      c, "B_U", [](const Data& d, py::handle o) { return matrixView(d.B_U, o); },
      "[-] (3, 12) net force in B per unit vane force component (Eq. 9).");
  viewProperty(
      c, "B_Theta", [](const Data& d, py::handle o) { return matrixView(d.B_Theta, o); },
      "[m] (3, 12) torque about the CM in B per unit vane force component (Eq. 9).");
  viewProperty(
      c, "B_hat", [](const Data& d, py::handle o) { return matrixView(d.B_hat, o); },
      "[kg^-1/2] (N, 12) modal participation of the vane forces (Eq. 15-16).");
  viewProperty(
      c, "R", [](const Data& d, py::handle o) { return matrixView(d.R, o); },
      "[1/m] (3, 8) (B_Theta_l B_Theta_l^T)^-1 B_Theta_l (Eq. 19).");
  viewProperty(
      c, "Q_hat", [](const Data& d, py::handle o) { return matrixView(d.Q_hat, o); },
      "[m^2 kg^-1/2] (N, 3) modal load per Pa of traction along each B axis.");
  viewProperty(
      c, "area_first_moment",
      [](const Data& d, py::handle o) { return vectorView(d.area_first_moment, o); },
      "[m^3] (3,) integral of p_B dA over the membrane.");
  viewProperty(
      c, "S_U", [](const Data& d, py::handle o) { return matrixView(d.S_U, o); },
      "[kg^-1/2] (3, N) hub translation per unit eta, in B.");
  viewProperty(
      c, "S_Theta", [](const Data& d, py::handle o) { return matrixView(d.S_Theta, o); },
      "[rad m^-1 kg^-1/2] (3, N) hub rotation per unit eta, in B.");
  viewProperty(
      c, "S_b1_tip", [](const Data& d, py::handle o) { return matrixView(d.S_b1_tip, o); },
      "[kg^-1/2] (3, N) boom-1 tip elastic translation per unit eta, in B.");
  viewProperty(
      c, "S_s1", [](const Data& d, py::handle o) { return matrixView(d.S_s1, o); },
      "[kg^-1/2] (3, N) elastic translation of point s1 per unit eta, in B.");
  viewProperty(
      c, "p_tip_B", [](const Data& d, py::handle o) { return matrixView(d.p_tip_B, o); },
      "[m] (4, 3) undeformed boom tip (vane) positions in B, row i = vane i+1.");
  viewProperty(
      c, "p_s1_B", [](const Data& d, py::handle o) { return vectorView(d.p_s1_B, o); },
      "[m] (3,) point s1 in B.");
  viewProperty(
      c, "nodes", [](const Data& d, py::handle o) { return matrixView(d.nodes, o); },
      "[m] (nodes, 3) undeformed mesh node coordinates in B.");
  viewProperty(
      c, "mode_shapes",
      [](const Data& d, py::handle o) {
        // Phi_nodes is (3 nodes x N), column-major: element (3 i + k, j) at (3 i + k) + j 3 nodes.
        const py::ssize_t s = sizeof(double), rows = d.Phi_nodes.rows();
        return readonlyView<double>(d.Phi_nodes.data(), {rows / 3, 3, d.Phi_nodes.cols()},
                                    {3 * s, s, rows * s}, o);
      },
      "[kg^-1/2] (nodes, 3, N) nodal mode shapes: [i, k, j] = translation of node i along "
      "B axis k per unit eta_j (the file's Phi_nodes).");
  viewProperty(
      c, "triangles", [](const Data& d, py::handle o) { return matrixView(d.triangles, o); },
      "(T, 3) int32 node indices (0-based) of the membrane triangles.");
  viewProperty(
      c, "triangle_quadrant",
      [](const Data& d, py::handle o) { return vectorView(d.triangle_quadrant, o); },
      "(T,) int32 quadrant 1..4 of each triangle.");
  viewProperty(
      c, "boom_segments",
      [](const Data& d, py::handle o) { return matrixView(d.boom_segments, o); },
      "(S, 2) int32 node indices (0-based) of the boom elements.");
}

}  // namespace

void bindModels(py::module_& m) {
  py::class_<PyModel> c(m, "Model", kModelDoc);
  bindModelMethods(c);
  bindModelScalars(c);
  bindModelArrays(c);

  m.def("export_model", &exportModel, py::arg("sail"), py::arg("modes") = 100,
        py::arg("select") = "", py::arg("fmax") = py::none(), py::arg("out") = py::none(),
        py::arg("static_correction") = false, py::arg("tension_field") = false, py::arg("pool") = 0,
        R"(Builds the pre-stressed FEM of a sail and exports its modal model (what fem_export does).

sail: a sail description file (YAML, e.g. fem_export/sails/paper_150m.yaml) or a dict with the
same keys (missing keys keep their defaults). modes: elastic modes kept; select: 'count'
(lowest N, default), 'fmax' (every mode up to fmax [Hz]) or 'participation'; out: if given,
the .h5 file written (atomically). Returns the Model. The GIL is released while it computes.
Raises ValueError (bad key/value, named with its range) or OSError (unreadable file).)");
}

}  // namespace sailpy
