/// \file modal_model_io.cpp
/// HDF5 writer and reader of the modal model file (docs/theory.md section 5 "Storage", schema in
/// docs/modal_model.md). Every dataset sits at the root under its ModalModelData field name;
/// matrices are stored row-major with the shapes h5py shows, so a column-major Eigen matrix is
/// copied into a row-major buffer before writing and mapped back after reading.

#include <H5Cpp.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "sail/common/errors.h"
#include "sail/common/files.h"
#include "sail/hdf5/hdf5_util.h"
#include "sail/modal_model/modal_model.h"

namespace sail {
namespace {

using RowMajorXd = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using RowMajorXi = Eigen::Matrix<int, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using Dims = std::vector<hsize_t>;

/// Datasets up to this size [bytes] are stored compact, in their object header (the limit of
/// compact storage is 64 KiB including the header).
constexpr hsize_t kCompactBytes = 16 * 1024;

constexpr const char* kDescription =
    "Reduced modal model of a flexible square solar sail with four tip vanes (sailsim). "
    "Frames, units and shapes: docs/modal_model.md and docs/frames.md. Matrices are row-major, "
    "indices 0-based, all vectors in the body frame B unless stated.";

// Units of each dataset (the `units` attribute). Modal coordinates eta are in [kg^1/2 m]
// (mass-normalised modes, phi^T M phi = 1), so mode shapes are in [kg^-1/2].
namespace units {
constexpr const char* kNone = "1";
constexpr const char* kIndex = "index (0-based)";
constexpr const char* kText = "text";
constexpr const char* kModeShape = "kg^-1/2";
}  // namespace units

using hdf5::fixedStringType;
using Hdf5ErrorCapture = hdf5::ErrorCapture;

std::string dimsStr(const Dims& d) {
  if (d.empty()) return "() (scalar)";
  std::ostringstream s;
  s << "(";
  for (size_t i = 0; i < d.size(); ++i) s << (i ? " x " : "") << d[i];
  s << ")";
  return s.str();
}

hsize_t numElements(const Dims& d) {
  hsize_t n = 1;
  for (hsize_t x : d) n *= x;
  return n;
}

// ---------------------------------------------------------------------------------------
// Writer
// ---------------------------------------------------------------------------------------

class Writer {
 public:
  explicit Writer(H5::H5File& file) : file_(file) {}

  /// Name of the dataset or attribute being written, for error messages.
  const std::string& current() const { return current_; }

  void stringAttribute(H5::H5Object& obj, const std::string& name, const std::string& value) {
    hdf5::writeStringAttribute(obj, name, value);
  }

  void real(const std::string& name, const double* row_major, const Dims& dims, const char* unit) {
    write(name, row_major, dims, H5::PredType::IEEE_F64LE, H5::PredType::NATIVE_DOUBLE, unit);
  }

  void integer(const std::string& name, const int* row_major, const Dims& dims, const char* unit) {
    write(name, row_major, dims, H5::PredType::STD_I32LE, H5::PredType::NATIVE_INT, unit);
  }

  /// 0/1 flags, stored as uint8 (HDF5 converts from int on writing).
  void flags(const std::string& name, const int* values, const Dims& dims, const char* unit) {
    write(name, values, dims, H5::PredType::STD_U8LE, H5::PredType::NATIVE_INT, unit);
  }

  void scalar(const std::string& name, double v, const char* unit) { real(name, &v, {}, unit); }

  template <class M>
  void matrix(const std::string& name, const Eigen::MatrixBase<M>& m, const char* unit) {
    const RowMajorXd rm = m;  // Eigen stores column-major: copy into the file's row order
    real(name, rm.data(), {static_cast<hsize_t>(rm.rows()), static_cast<hsize_t>(rm.cols())}, unit);
  }

  template <class V>
  void vector(const std::string& name, const Eigen::MatrixBase<V>& v, const char* unit) {
    const Eigen::VectorXd c = v;
    real(name, c.data(), {static_cast<hsize_t>(c.size())}, unit);
  }

  template <class M>
  void indexMatrix(const std::string& name, const Eigen::MatrixBase<M>& m, const char* unit) {
    const RowMajorXi rm = m;
    integer(name, rm.data(), {static_cast<hsize_t>(rm.rows()), static_cast<hsize_t>(rm.cols())},
            unit);
  }

  void strings(const std::string& name, const std::vector<std::string>& s, const Dims& dims,
               const char* unit) {
    current_ = name;
    size_t len = 0;
    for (const std::string& x : s) len = std::max(len, x.size());
    const H5::StrType t = fixedStringType(len);
    H5::DataSet ds =
        file_.createDataSet(name, t, dataSpace(dims), creationProperties(dims, t.getSize()));
    std::vector<char> buf(s.size() * t.getSize(), '\0');
    for (size_t i = 0; i < s.size(); ++i)
      std::copy(s[i].begin(), s[i].end(),
                buf.begin() + static_cast<std::ptrdiff_t>(i * t.getSize()));
    if (!buf.empty()) ds.write(buf.data(), t);
    stringAttribute(ds, "units", unit);
  }

 private:
  static H5::DataSpace dataSpace(const Dims& dims) {
    if (dims.empty()) return H5::DataSpace(H5S_SCALAR);
    return H5::DataSpace(static_cast<int>(dims.size()), dims.data());
  }

  /// Storage chosen so that HDF5 can detect corruption instead of parsing it: small datasets
  /// live inside their (checksummed, version-2) object header; larger ones are one chunk with
  /// a Fletcher-32 checksum. Empty datasets have no data to protect.
  static H5::DSetCreatPropList creationProperties(const Dims& dims, size_t element_size) {
    H5::DSetCreatPropList p;
    H5Pset_obj_track_times(p.getId(), false);
    const hsize_t n = numElements(dims);
    if (n == 0) return p;
    if (dims.empty() || n * element_size <= kCompactBytes) {
      p.setLayout(H5D_COMPACT);
    } else {
      p.setChunk(static_cast<int>(dims.size()), dims.data());
      p.setFletcher32();
    }
    return p;
  }

  void write(const std::string& name, const void* buf, const Dims& dims,
             const H5::PredType& file_type, const H5::PredType& mem_type, const char* unit) {
    current_ = name;
    H5::DataSet ds = file_.createDataSet(name, file_type, dataSpace(dims),
                                         creationProperties(dims, file_type.getSize()));
    if (numElements(dims) > 0) ds.write(buf, mem_type);
    stringAttribute(ds, "units", unit);
  }

  H5::H5File& file_;
  std::string current_;
};

/// The optional group /convergence (docs/modal_model.md): the verdict of fem_export
/// --convergence on each mode.
void writeConvergence(Writer& w, H5::H5File& file, const ModeConvergence& c) {
  // No object time stamps, as for the root group and the datasets (the same bytes each time).
  const hid_t gcpl = H5Pcreate(H5P_GROUP_CREATE);
  H5Pset_obj_track_times(gcpl, false);
  const hid_t gid = H5Gcreate2(file.getId(), "convergence", H5P_DEFAULT, gcpl, H5P_DEFAULT);
  H5Pclose(gcpl);
  if (gid < 0) throw H5::GroupIException("H5Gcreate2", "cannot create the group convergence");
  H5::Group g(gid);
  H5Idec_ref(gid);  // g holds its own reference
  w.stringAttribute(g, "family", c.family);
  w.stringAttribute(g, "criterion", c.criterion);
  const bool straight = c.family == "straight";
  w.vector("convergence/mesh_parameter", c.mesh_parameter, straight ? "divisions" : "m");
  w.flags("convergence/converged", c.converged.data(), {static_cast<hsize_t>(c.converged.size())},
          "1: converged, 0: not");
  w.vector("convergence/relative_change", c.relative_change, units::kNone);
  w.vector("convergence/extrapolated_error", c.extrapolated_error, units::kNone);
  w.vector("convergence/observed_order", c.observed_order, units::kNone);
  w.vector("convergence/subspace_mac", c.subspace_mac, units::kNone);
  w.matrix("convergence/frequency", c.frequency, "Hz");
}

void writeAll(Writer& w, H5::H5File& file, const ModalModelData& d) {
  const hsize_t N = static_cast<hsize_t>(d.omega.size());
  const hsize_t n_nodes = static_cast<hsize_t>(d.nodes.rows());

  H5::Group root = file.openGroup("/");
  const int version = kModalModelSchemaVersion;
  {
    H5::Attribute a =
        root.createAttribute("schema_version", H5::PredType::STD_I32LE, H5::DataSpace(H5S_SCALAR));
    a.write(H5::PredType::NATIVE_INT, &version);
  }
  w.stringAttribute(root, "software", d.provenance.software);
  w.stringAttribute(root, "created_utc", d.provenance.created_utc);
  w.stringAttribute(root, "source_file", d.provenance.source_file);
  w.stringAttribute(root, "options", d.provenance.options);
  w.stringAttribute(root, "description", kDescription);

  w.scalar("mass", d.mass, "kg");
  w.matrix("inertia", d.inertia, "kg m^2");
  w.vector("omega", d.omega, "rad/s");
  w.vector("zeta", d.zeta, units::kNone);
  w.strings("mode_character", d.mode_character, {N}, units::kText);

  w.matrix("B_U", d.B_U, units::kNone);
  w.matrix("B_Theta", d.B_Theta, "m");
  w.matrix("B_hat", d.B_hat, units::kModeShape);
  w.integer("lateral_columns", d.lateral_columns.data(), {kNumLateral}, units::kIndex);
  w.matrix("R", d.R, "1/m");

  w.matrix("Q_hat", d.Q_hat, "m^2 kg^-1/2");
  w.scalar("area", d.area, "m^2");
  w.vector("area_first_moment", d.area_first_moment, "m^3");

  w.matrix("S_U", d.S_U, units::kModeShape);
  w.matrix("S_Theta", d.S_Theta, "rad m^-1 kg^-1/2");
  w.matrix("S_b1_tip", d.S_b1_tip, units::kModeShape);
  w.matrix("S_s1", d.S_s1, units::kModeShape);

  w.matrix("p_tip_B", d.p_tip_B, "m");
  w.vector("p_s1_B", d.p_s1_B, "m");
  w.scalar("boom_length", d.boom_length, "m");
  w.scalar("vane_area", d.vane_area, "m^2");

  w.matrix("nodes", d.nodes, "m");
  {
    // Phi_nodes is (3*nodes x N) in memory with row 3*i+k = node i, axis k; its row-major
    // copy is exactly the C-order (nodes x 3 x N) array of the file.
    const RowMajorXd rm = d.Phi_nodes;
    w.real("Phi_nodes", rm.data(), {n_nodes, 3, N}, units::kModeShape);
  }
  w.indexMatrix("triangles", d.triangles, units::kIndex);
  w.integer("triangle_quadrant", d.triangle_quadrant.data(),
            {static_cast<hsize_t>(d.triangle_quadrant.size())}, "quadrant number 1..4");
  w.indexMatrix("boom_segments", d.boom_segments, units::kIndex);
  w.strings("sail_parameters", {d.sail_parameters}, {}, units::kText);
  if (!d.sail_resolved.empty()) w.strings("sail_resolved", {d.sail_resolved}, {}, units::kText);
  if (d.convergence) writeConvergence(w, file, *d.convergence);
}

// ---------------------------------------------------------------------------------------
// Reader
// ---------------------------------------------------------------------------------------

constexpr long long kAny = -1;  // a dimension that is not known in advance

class Reader : public InputChecker {
 public:
  Reader(const std::string& path, H5::H5File& file)
      : InputChecker(path, "dataset"), path_(path), file_(file) {}

  const std::string& current() const { return current_; }

  // "<file>: dataset '<name>' = <got>: <what>, expected <expected>" (InputChecker's format).
  [[noreturn]] void bad(const std::string& name, const std::string& what, const std::string& got,
                        const std::string& expected) const {
    fail(name, got, "", what + ", expected " + expected);
  }

  /// Whether \p name is a dataset at the root. A link that exists but cannot be followed is
  /// damage, not absence: that throws (and becomes an IoError naming the dataset).
  bool has(const std::string& name) {
    current_ = name;
    const htri_t exists = H5Lexists(file_.getId(), name.c_str(), H5P_DEFAULT);
    if (exists < 0) throw H5::FileIException("H5Lexists", "cannot look up the link");
    return exists > 0 && file_.childObjType(name) == H5O_TYPE_DATASET;
  }

  /// Whether \p name is a group at the root (damage throws, as in has()).
  bool hasGroup(const std::string& name) {
    current_ = name;
    const htri_t exists = H5Lexists(file_.getId(), name.c_str(), H5P_DEFAULT);
    if (exists < 0) throw H5::FileIException("H5Lexists", "cannot look up the link");
    return exists > 0 && file_.childObjType(name) == H5O_TYPE_GROUP;
  }

  /// A string attribute of the root group \p group; required.
  std::string groupStringAttribute(const std::string& group, const std::string& name) {
    current_ = group + " attribute " + name;
    H5::Group g = file_.openGroup(group);
    if (!g.attrExists(name))
      throw sail::InputError(path_ + ": group '" + group + "': attribute '" + name +
                             "' missing, got no attribute, expected a string");
    H5::Attribute a = g.openAttribute(name);
    if (a.getTypeClass() != H5T_STRING)
      throw sail::InputError(path_ + ": group '" + group + "': attribute '" + name +
                             "': wrong type, got a non-string attribute, expected a string");
    return hdf5::readStringAttribute(a);
  }

  /// Reads a floating-point dataset of the expected shape into a row-major buffer.
  std::vector<double> real(const std::string& name, const std::vector<long long>& expected,
                           Dims* actual = nullptr) {
    H5::DataSet ds = open(name);
    expectClass(name, ds, H5T_FLOAT, "floating point (float64)");
    const Dims dims = checkShape(name, ds, expected);
    std::vector<double> buf(numElements(dims));
    if (!buf.empty()) ds.read(buf.data(), H5::PredType::NATIVE_DOUBLE);
    if (actual) *actual = dims;
    return buf;
  }

  std::vector<int> integer(const std::string& name, const std::vector<long long>& expected,
                           Dims* actual = nullptr) {
    H5::DataSet ds = open(name);
    expectClass(name, ds, H5T_INTEGER, "integer (int32)");
    const Dims dims = checkShape(name, ds, expected);
    std::vector<int> buf(numElements(dims));
    if (!buf.empty()) ds.read(buf.data(), H5::PredType::NATIVE_INT);
    if (actual) *actual = dims;
    return buf;
  }

  double scalar(const std::string& name) { return real(name, {})[0]; }

  template <class M>
  void matrix(const std::string& name, long long rows, long long cols, M& out) {
    Dims dims;
    const std::vector<double> buf = real(name, {rows, cols}, &dims);
    out = Eigen::Map<const RowMajorXd>(buf.data(), static_cast<Eigen::Index>(dims[0]),
                                       static_cast<Eigen::Index>(dims[1]));
  }

  template <class V>
  void vector(const std::string& name, long long n, V& out) {
    Dims dims;
    const std::vector<double> buf = real(name, {n}, &dims);
    out = Eigen::Map<const Eigen::VectorXd>(buf.data(), static_cast<Eigen::Index>(dims[0]));
  }

  template <class M>
  void indexMatrix(const std::string& name, long long rows, long long cols, M& out) {
    Dims dims;
    const std::vector<int> buf = integer(name, {rows, cols}, &dims);
    out = Eigen::Map<const RowMajorXi>(buf.data(), static_cast<Eigen::Index>(dims[0]),
                                       static_cast<Eigen::Index>(dims[1]));
  }

  /// Variable-length or fixed-length strings (h5py, MATLAB and Octave write either).
  std::vector<std::string> strings(const std::string& name,
                                   const std::vector<long long>& expected) {
    H5::DataSet ds = open(name);
    expectClass(name, ds, H5T_STRING, "string");
    const Dims dims = checkShape(name, ds, expected);
    const size_t n = numElements(dims);
    std::vector<std::string> out(n);
    if (n == 0) return out;
    const H5::StrType file_type = ds.getStrType();
    if (file_type.isVariableStr()) {
      H5::StrType mem(H5::PredType::C_S1, H5T_VARIABLE);
      mem.setCset(file_type.getCset());
      std::vector<char*> ptrs(n, nullptr);
      ds.read(ptrs.data(), mem);
      for (size_t i = 0; i < n; ++i) out[i] = ptrs[i] ? ptrs[i] : "";
      H5::DataSpace space = ds.getSpace();
      H5::DataSet::vlenReclaim(ptrs.data(), mem, space);
    } else {
      const size_t len = file_type.getSize();
      H5::StrType mem(H5::PredType::C_S1, len);
      mem.setStrpad(H5T_STR_NULLPAD);
      mem.setCset(file_type.getCset());
      std::vector<char> buf(n * len, '\0');
      ds.read(buf.data(), mem);
      for (size_t i = 0; i < n; ++i) {
        const char* s = buf.data() + i * len;
        size_t k = 0;
        while (k < len && s[k] != '\0') ++k;
        out[i].assign(s, k);
      }
    }
    return out;
  }

  /// A root string attribute; absent means empty (provenance is informative only).
  std::string rootStringAttribute(const std::string& name) {
    current_ = "attribute " + name;
    H5::Group root = file_.openGroup("/");
    if (!root.attrExists(name)) return {};
    H5::Attribute a = root.openAttribute(name);
    if (a.getTypeClass() != H5T_STRING)
      throw sail::InputError(path_ + ": root attribute '" + name +
                             "': wrong type, got a non-string attribute, expected a string");
    return hdf5::readStringAttribute(a);
  }

  void checkSchemaVersion() {
    current_ = "attribute schema_version";
    H5::Group root = file_.openGroup("/");
    const std::string where = path_ + ": root attribute 'schema_version': ";
    if (!root.attrExists("schema_version"))
      throw sail::InputError(where + "missing, got no attribute, expected the integer " +
                             std::to_string(kModalModelSchemaVersion) +
                             " (is this a sailsim modal model file?)");
    H5::Attribute a = root.openAttribute("schema_version");
    if (a.getTypeClass() != H5T_INTEGER || a.getSpace().getSimpleExtentNpoints() != 1)
      throw sail::InputError(where +
                             "wrong type, got a non-integer or non-scalar attribute, "
                             "expected a scalar integer");
    int v = 0;
    a.read(H5::PredType::NATIVE_INT, &v);
    if (v != kModalModelSchemaVersion)
      throw sail::InputError(where + "unsupported schema version, got " + std::to_string(v) +
                             ", expected " + std::to_string(kModalModelSchemaVersion));
  }

 private:
  H5::DataSet open(const std::string& name) {
    current_ = name;
    if (!has(name)) fail(name, "missing: no such dataset at the file root");
    return file_.openDataSet(name);
  }

  void expectClass(const std::string& name, const H5::DataSet& ds, H5T_class_t cls,
                   const char* expected) {
    const H5T_class_t got = ds.getTypeClass();
    if (got == cls) return;
    const char* got_name = got == H5T_FLOAT     ? "floating point"
                           : got == H5T_INTEGER ? "integer"
                           : got == H5T_STRING  ? "string"
                                                : "another HDF5 type class";
    bad(name, "wrong type", got_name, expected);
  }

  Dims checkShape(const std::string& name, const H5::DataSet& ds,
                  const std::vector<long long>& expected) {
    const H5::DataSpace space = ds.getSpace();
    std::ostringstream exp;
    exp << "(";
    for (size_t i = 0; i < expected.size(); ++i) {
      exp << (i ? " x " : "");
      if (expected[i] == kAny)
        exp << "any";
      else
        exp << expected[i];
    }
    exp << ")";
    const std::string exp_str = expected.empty() ? "() (scalar)" : exp.str();
    const H5S_class_t cls = space.getSimpleExtentType();
    if (cls != H5S_SCALAR && cls != H5S_SIMPLE)
      bad(name, "wrong shape", "an empty (null) dataspace", exp_str);
    const int rank = cls == H5S_SCALAR ? 0 : space.getSimpleExtentNdims();
    Dims dims(static_cast<size_t>(rank));
    if (rank > 0) space.getSimpleExtentDims(dims.data());
    if (static_cast<size_t>(rank) != expected.size())
      bad(name, "wrong rank", std::to_string(rank) + "-d " + dimsStr(dims),
          std::to_string(expected.size()) + "-d " + exp_str);
    for (size_t i = 0; i < dims.size(); ++i)
      if (expected[i] != kAny && dims[i] != static_cast<hsize_t>(expected[i]))
        bad(name, "wrong shape", dimsStr(dims), exp_str);
    return dims;
  }

  const std::string& path_;
  H5::H5File& file_;
  std::string current_;
};

/// The optional group /convergence; its values are checked by validateModalModel.
ModeConvergence readConvergence(Reader& r, long long N) {
  ModeConvergence c;
  c.family = r.groupStringAttribute("convergence", "family");
  c.criterion = r.groupStringAttribute("convergence", "criterion");
  Dims dims;
  const std::vector<double> mp = r.real("convergence/mesh_parameter", {kAny}, &dims);
  c.mesh_parameter =
      Eigen::Map<const Eigen::VectorXd>(mp.data(), static_cast<Eigen::Index>(dims[0]));
  const long long L = c.mesh_parameter.size();
  const std::vector<int> flags = r.integer("convergence/converged", {N});
  c.converged = Eigen::Map<const Eigen::VectorXi>(flags.data(), static_cast<Eigen::Index>(N));
  r.vector("convergence/relative_change", N, c.relative_change);
  r.vector("convergence/extrapolated_error", N, c.extrapolated_error);
  r.vector("convergence/observed_order", N, c.observed_order);
  r.vector("convergence/subspace_mac", N, c.subspace_mac);
  r.matrix("convergence/frequency", N, L, c.frequency);
  return c;
}

ModalModelData readAll(Reader& r) {
  ModalModelData d;
  r.checkSchemaVersion();
  d.provenance.software = r.rootStringAttribute("software");
  d.provenance.created_utc = r.rootStringAttribute("created_utc");
  d.provenance.source_file = r.rootStringAttribute("source_file");
  d.provenance.options = r.rootStringAttribute("options");

  // The sizes that every other shape refers to: N from omega, the node, triangle and boom
  // segment counts from the mesh datasets.
  Dims dims;
  std::vector<double> omega = r.real("omega", {kAny}, &dims);
  d.omega = Eigen::Map<const Eigen::VectorXd>(omega.data(), static_cast<Eigen::Index>(dims[0]));
  const long long N = d.omega.size();
  r.matrix("nodes", kAny, 3, d.nodes);
  const long long n_nodes = d.nodes.rows();
  r.indexMatrix("triangles", kAny, 3, d.triangles);
  const long long T = d.triangles.rows();
  r.indexMatrix("boom_segments", kAny, 2, d.boom_segments);

  d.mass = r.scalar("mass");
  r.matrix("inertia", 3, 3, d.inertia);
  if (r.has("zeta")) r.vector("zeta", N, d.zeta);  // optional: absent means undamped
  if (r.has("mode_character")) d.mode_character = r.strings("mode_character", {N});

  r.matrix("B_U", 3, kNumVaneForces, d.B_U);
  r.matrix("B_Theta", 3, kNumVaneForces, d.B_Theta);
  r.matrix("B_hat", N, kNumVaneForces, d.B_hat);
  {
    const std::vector<int> lc = r.integer("lateral_columns", {kNumLateral});
    std::copy(lc.begin(), lc.end(), d.lateral_columns.begin());
  }
  r.matrix("R", 3, kNumLateral, d.R);

  r.matrix("Q_hat", N, 3, d.Q_hat);
  d.area = r.scalar("area");
  r.vector("area_first_moment", 3, d.area_first_moment);

  r.matrix("S_U", 3, N, d.S_U);
  r.matrix("S_Theta", 3, N, d.S_Theta);
  r.matrix("S_b1_tip", 3, N, d.S_b1_tip);
  r.matrix("S_s1", 3, N, d.S_s1);

  r.matrix("p_tip_B", kNumVanes, 3, d.p_tip_B);
  r.vector("p_s1_B", 3, d.p_s1_B);
  d.boom_length = r.scalar("boom_length");
  d.vane_area = r.scalar("vane_area");

  {
    const std::vector<double> phi = r.real("Phi_nodes", {n_nodes, 3, N});
    d.Phi_nodes = Eigen::Map<const RowMajorXd>(phi.data(), 3 * n_nodes, N);
  }
  {
    const std::vector<int> q = r.integer("triangle_quadrant", {T});
    d.triangle_quadrant = Eigen::Map<const Eigen::VectorXi>(q.data(), T);
  }
  d.sail_parameters = r.strings("sail_parameters", {})[0];
  if (r.has("sail_resolved")) d.sail_resolved = r.strings("sail_resolved", {})[0];  // optional
  if (r.hasGroup("convergence")) d.convergence = readConvergence(r, N);             // optional
  return d;
}

}  // namespace

void writeModalModel(const ModalModel& model, const std::string& path) {
  // Built in memory (core driver), then written with plain write(2) calls to a temporary that
  // is renamed: HDF5 never meets a full disk (hdf5_util.h says why), no reader ever sees a
  // partial file and a failure leaves nothing behind.
  std::vector<char> image;
  {
    const Hdf5ErrorCapture errors;
    std::string stage = "creating the in-memory file";
    try {
      // The 1.8 file format (readable by HDF5 >= 1.8, h5py, MATLAB R2011a+, Octave) has
      // checksums on all metadata, so a damaged file fails cleanly rather than being parsed.
      // No object time stamps (root group and datasets): the same model gives the same bytes.
      H5::FileCreatPropList fcpl;
      H5Pset_obj_track_times(fcpl.getId(), false);
      H5::H5File file(path, H5F_ACC_TRUNC, fcpl, hdf5::inMemoryAccess());
      Writer w(file);
      try {
        writeAll(w, file, model.data());
      } catch (const H5::Exception& e) {
        stage = "writing '" + w.current() + "'";
        throw;
      }
      stage = "building the file image";
      image = hdf5::fileImage(file);
      file.close();
    } catch (const H5::Exception& e) {
      throw IoError(path + ": cannot write modal model: HDF5 error while " + stage + ": " +
                    errors.detail(e));
    }
  }
  writeFileAtomically(path, image, "modal model");
}

namespace {

/// Reads and validates an open file; \p name is used in messages.
ModalModel readOpenFile(H5::H5File& file, const std::string& name, Hdf5ErrorCapture& errors) {
  const std::string prefix = name + ": cannot read modal model: ";
  ModalModelData data;
  Reader r(name, file);
  try {
    data = readAll(r);
  } catch (const H5::Exception& e) {
    throw IoError(prefix + "HDF5 error while reading '" + r.current() +
                  "' (truncated or corrupt file?): " + errors.detail(e));
  }
  return ModalModel::fromData(std::move(data), name);
}

}  // namespace

ModalModel readModalModelFromMemory(const std::string& bytes, const std::string& name) {
  Hdf5ErrorCapture errors;
  const std::string prefix = name + ": cannot read modal model: ";
  if (bytes.empty()) throw IoError(prefix + "empty (0 bytes), expected an HDF5 file");
  std::unique_ptr<H5::H5File> file;
  try {
    file = std::make_unique<H5::H5File>(name, H5F_ACC_RDONLY, H5::FileCreatPropList::DEFAULT,
                                        hdf5::fileImageAccess(bytes.data(), bytes.size()));
  } catch (const H5::Exception& e) {
    throw IoError(prefix +
                  "cannot open as HDF5 (not HDF5, truncated or corrupt?): " + errors.detail(e));
  }
  return readOpenFile(*file, name, errors);
}

ModalModel readModalModel(const std::string& path) {
  Hdf5ErrorCapture errors;
  namespace fs = std::filesystem;
  const std::string prefix = path + ": cannot read modal model: ";
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (!fs::exists(st)) throw IoError(prefix + "file does not exist");
  if (!fs::is_regular_file(st)) throw IoError(prefix + "not a regular file");
  const auto size = fs::file_size(path, ec);
  if (ec) throw IoError(prefix + "cannot get the file size: " + ec.message());
  if (size == 0) throw IoError(prefix + "file is empty (0 bytes), expected an HDF5 file");

  bool is_hdf5 = false;
  try {
    is_hdf5 = H5::H5File::isHdf5(path);
  } catch (const H5::Exception&) {
    is_hdf5 = false;
  }
  if (!is_hdf5)
    throw IoError(prefix + "not an HDF5 file (no HDF5 signature in its " + std::to_string(size) +
                  " bytes)");

  std::unique_ptr<H5::H5File> file;
  errors.reset();
  try {
    file = std::make_unique<H5::H5File>(path, H5F_ACC_RDONLY);
  } catch (const H5::Exception& e) {
    throw IoError(prefix + "cannot open as HDF5 (truncated or corrupt file?): " + errors.detail(e));
  }
  return readOpenFile(*file, path, errors);
}

}  // namespace sail
