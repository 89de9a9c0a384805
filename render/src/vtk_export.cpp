// VTK XML (UnstructuredGrid .vtu, Collection .pvd) of the sail: see sail/render/vtk_export.h.
// Written here rather than with VTK's C++ library: libvtk9-dev pulls in 179 Debian packages
// (a JDK, MPI HDF5, GDAL, MySQL) for a format of a few XML elements (docs/render.md).
#include "sail/render/vtk_export.h"

#include <zlib.h>

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <sstream>

#include "base64.h"
#include "sail/common/errors.h"
#include "sail/common/files.h"
#include "sail/geometry/constants.h"
#include "sail/geometry/frames.h"
#include "sail/render/sail_view.h"

namespace sail {
namespace {

namespace fs = std::filesystem;

constexpr int kVtkLine = 3, kVtkTriangle = 5;

// One <DataArray> in VTK's compressed binary format (the file's compressor is
// vtkZLibDataCompressor): base64 of the header (UInt32: 1 block, its size, the size of the last
// block, the compressed size), then base64 of the zlib stream. zlib makes a piece of the paper
// sail 3.4 times smaller (the mesh, connectivity and SRP arrays repeat); level 1 is 3 times
// faster than level 6 for 3 % more bytes. Field data need NumberOfTuples (\p tuples >= 0);
// point and cell data take it from the piece.
template <typename T>
std::string dataArray(const std::string& name, const char* type, int components,
                      const std::vector<T>& values, long tuples = -1) {
  const uLong n = static_cast<uLong>(values.size() * sizeof(T));
  uLongf packedSize = compressBound(n);
  std::vector<std::uint8_t> packed(packedSize);
  if (compress2(packed.data(), &packedSize, reinterpret_cast<const Bytef*>(values.data()), n, 1) !=
      Z_OK)
    throw sail::IoError("VTK array '" + name + "': zlib could not compress " + std::to_string(n) +
                        " bytes");
  packed.resize(packedSize);
  const std::uint32_t h[4] = {n ? 1u : 0u, static_cast<std::uint32_t>(n),
                              static_cast<std::uint32_t>(n),
                              static_cast<std::uint32_t>(packedSize)};
  std::vector<std::uint8_t> header(n ? 16 : 12);
  std::memcpy(header.data(), h, header.size());
  std::ostringstream os;
  os << "        <DataArray type=\"" << type << "\""
     << (name.empty() ? "" : " Name=\"" + name + "\"") << " NumberOfComponents=\"" << components
     << "\"" << (tuples >= 0 ? " NumberOfTuples=\"" + std::to_string(tuples) + "\"" : std::string())
     << " format=\"binary\">" << encodeBase64(header) << (n ? encodeBase64(packed) : "")
     << "</DataArray>\n";
  return os.str();
}

std::string floats(const std::string& name, int components, const std::vector<double>& v) {
  return dataArray(name, "Float64", components, v);
}

// What changes from frame to frame: the nodal fields, the vanes, the SRP and the field data.
struct PieceData {
  Eigen::VectorXd disp, vel;          // 3 x nodes
  Eigen::Matrix<double, 8, 1> alpha;  // [rad]
  bool srp = false;                   // SRP cell data (runs) or none (modes)
  Eigen::Vector3d s_B{0, 0, 1};       // Sun unit vector in B
  double pressure = 0;                // [Pa]
  std::vector<std::pair<std::string, std::vector<double>>> fields;
};

// Points (nodes, then 3 per vane) and the nodal fields at them (vanes: their tip's values).
std::string pointsAndPointData(const ModalModel& model, const PieceData& p,
                               std::string& pointData) {
  std::vector<double> pts, disp, vel;
  const ModalModelData& d = model.data();
  for (int k = 0; k < model.numNodes(); ++k)
    for (int c = 0; c < 3; ++c) {
      pts.push_back(d.nodes(k, c));
      disp.push_back(p.disp[3 * k + c]);
      vel.push_back(p.vel[3 * k + c]);
    }
  for (int i = 0; i < kNumVanes; ++i) {
    const int tip = findTipNode(model, i);
    for (const Eigen::Vector3d& v :
         calcVaneTriangle_B(model, i, p.alpha[2 * i], p.alpha[2 * i + 1]))
      for (int c = 0; c < 3; ++c) {
        pts.push_back(v[c]);
        disp.push_back(tip >= 0 ? p.disp[3 * tip + c] : 0.0);
        vel.push_back(tip >= 0 ? p.vel[3 * tip + c] : 0.0);
      }
  }
  pointData = "      <PointData Vectors=\"displacement\">\n" + floats("displacement", 3, disp) +
              floats("velocity", 3, vel) + "      </PointData>\n";
  return "      <Points>\n" + floats("", 3, pts) + "      </Points>\n";
}

// Cells: membrane triangles, boom lines, vane triangles; their part and SRP data.
std::string cellsAndCellData(const ModalModel& model, const PieceData& p, std::string& cellData) {
  const ModalModelData& d = model.data();
  std::vector<std::int64_t> conn, offsets;
  std::vector<std::uint8_t> types;
  std::vector<std::int32_t> part;
  std::vector<double> pressure, traction;
  const LinearNormalPressure membrane;
  const IdealReflector vane;
  auto addCell = [&](std::initializer_list<std::int64_t> nodes, int type, int which,
                     const Eigen::Vector3d& t, const Eigen::Vector3d& n) {
    conn.insert(conn.end(), nodes);
    offsets.push_back(static_cast<std::int64_t>(conn.size()));
    types.push_back(static_cast<std::uint8_t>(type));
    part.push_back(which);
    pressure.push_back(-t.dot(n));
    traction.insert(traction.end(), {t[0], t[1], t[2]});
  };
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ(), zero = Eigen::Vector3d::Zero();
  const Eigen::Vector3d tMembrane = membrane.calcTraction(z, p.s_B, p.pressure);
  for (int e = 0; e < d.triangles.rows(); ++e)
    addCell({d.triangles(e, 0), d.triangles(e, 1), d.triangles(e, 2)}, kVtkTriangle, 0, tMembrane,
            z);
  for (int e = 0; e < d.boom_segments.rows(); ++e)
    addCell({d.boom_segments(e, 0), d.boom_segments(e, 1)}, kVtkLine, 1, zero, z);
  for (int i = 0; i < kNumVanes; ++i) {
    const std::int64_t first = model.numNodes() + 3 * i;
    const Eigen::Vector3d n =
        calcR_BK(i + 1) * calcVaneNormal_K(p.alpha[2 * i], p.alpha[2 * i + 1]);
    addCell({first, first + 1, first + 2}, kVtkTriangle, 2, vane.calcTraction(n, p.s_B, p.pressure),
            n);
  }
  cellData = "      <CellData Scalars=\"part\">\n" + dataArray("part", "Int32", 1, part);
  if (p.srp) cellData += floats("srp_pressure", 1, pressure) + floats("srp_traction", 3, traction);
  cellData += "      </CellData>\n";
  return "      <Cells>\n" + dataArray("connectivity", "Int64", 1, conn) +
         dataArray("offsets", "Int64", 1, offsets) + dataArray("types", "UInt8", 1, types) +
         "      </Cells>\n";
}

std::string vtuText(const ModalModel& model, const PieceData& p) {
  std::string pointData, cellData;
  const std::string points = pointsAndPointData(model, p, pointData);
  const std::string cells = cellsAndCellData(model, p, cellData);
  std::ostringstream os;
  os << "<?xml version=\"1.0\"?>\n"
     << "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" "
        "header_type=\"UInt32\" compressor=\"vtkZLibDataCompressor\">\n  <UnstructuredGrid>\n    "
        "<FieldData>\n";
  for (const auto& [name, values] : p.fields)
    os << "  " << dataArray(name, "Float64", 1, values, static_cast<long>(values.size()));
  os << "    </FieldData>\n    <Piece NumberOfPoints=\"" << model.numNodes() + 3 * kNumVanes
     << "\" NumberOfCells=\"" << model->triangles.rows() + model->boom_segments.rows() + kNumVanes
     << "\">\n"
     << pointData << cellData << points << cells
     << "    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n";
  return os.str();
}

void checkVtkInputs(const ModalModel& model, int modes, const VtkOptions& opt,
                    const std::string& name, const std::string& what) {
  if (model.numNodes() == 0 || model->triangles.rows() == 0)
    throw sail::InputError(what + ": model '" + model.source() +
                           "' has no mesh (nodes and triangles) to write");
  if (modes < 0 || modes > model.numModes())
    throw sail::InputError(what + ": modes = " + std::to_string(modes) + " outside [0, " +
                           std::to_string(model.numModes()) + "]");
  if (!(opt.exaggeration > 0) || !std::isfinite(opt.exaggeration))
    throw sail::InputError(what + ": exaggeration = " + sail::formatNumber(opt.exaggeration) +
                           " must be finite and > 0");
  if (name.empty() || name.find('/') != std::string::npos || name == "." || name == "..")
    throw sail::InputError(what + ": name '" + name + "' must be a plain file name");
}

bool isLittleEndian() {
  const std::uint16_t one = 1;
  std::uint8_t first;
  std::memcpy(&first, &one, 1);
  return first == 1;
}

std::string pieceName(const std::string& name, std::size_t index) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "_%06zu.vtu", index);
  return name + buf;
}

}  // namespace

std::string writeSailVtkSeries(const ModalModel& model, int modes,
                               const std::vector<StateRecord>& frames, const VtkOptions& opt,
                               const std::string& outDir, const std::string& name) {
  const std::string what = "writeSailVtkSeries(" + outDir + ", " + name + ")";
  checkVtkInputs(model, modes, opt, name, what);
  if (frames.empty()) throw sail::InputError(what + ": no frames");
  if (!isLittleEndian()) throw sail::InputError(what + ": needs a little-endian machine");
  const fs::path dir = fs::path(outDir) / name;
  fs::create_directories(outDir);
  const std::string tmp = sail::temporaryPathFor(dir.string());
  std::ostringstream pvd;
  pvd << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\" "
         "byte_order=\"LittleEndian\">\n  <Collection>\n";
  try {
    fs::create_directories(tmp);
    const auto phi = model->Phi_nodes.leftCols(modes);
    for (std::size_t f = 0; f < frames.size(); ++f) {
      const StateRecord& r = frames[f];
      if (r.eta.size() != modes || r.etaDot.size() != modes)
        throw sail::InputError(what + ": frame " + std::to_string(f) + " has " +
                               std::to_string(r.eta.size()) + " modal coordinates, expected " +
                               std::to_string(modes));
      PieceData p;
      p.disp = phi * r.eta;
      p.vel = phi * r.etaDot;
      p.alpha = r.alpha;
      p.srp = true;
      const Eigen::Quaterniond q_IB(r.q[0], r.q[1], r.q[2], r.q[3]);
      p.s_B = q_IB.normalized().conjugate() * opt.sun.calcSunDirection_I(r.time);
      p.pressure = opt.sun.calcPressure(r.time);
      p.fields = {{"time", {r.time}},
                  {"quaternion_IB", {r.q[0], r.q[1], r.q[2], r.q[3]}},
                  {"cm_position_I", {r.q[4], r.q[5], r.q[6]}},
                  {"vane_angles", std::vector<double>(r.alpha.data(), r.alpha.data() + 8)},
                  {"exaggeration", {opt.exaggeration}}};
      sail::writeFileAtomically((fs::path(tmp) / pieceName(name, f)).string(), vtuText(model, p));
      char timestep[40];
      std::snprintf(timestep, sizeof timestep, "%.17g", r.time);
      pvd << "    <DataSet timestep=\"" << timestep << "\" part=\"0\" file=\"" << name << "/"
          << pieceName(name, f) << "\"/>\n";
    }
    sail::publishFile(tmp, dir.string(), "the VTK pieces");
  } catch (...) {
    sail::removeQuietly(tmp);
    throw;
  }
  pvd << "  </Collection>\n</VTKFile>\n";
  const std::string path = (fs::path(outDir) / (name + ".pvd")).string();
  sail::writeFileAtomically(path, pvd.str());
  return path;
}

std::string writeModeVtk(const ModalModel& model, int mode, const VtkOptions& opt,
                         const std::string& outDir, const std::string& name) {
  const std::string what = "writeModeVtk(" + outDir + ", " + name + ")";
  checkVtkInputs(model, model.numModes(), opt, name, what);
  if (mode < 1 || mode > model.numModes())
    throw sail::InputError(what + ": mode = " + std::to_string(mode) + " outside [1, " +
                           std::to_string(model.numModes()) + "]");
  PieceData p;
  p.disp = model->Phi_nodes.col(mode - 1);
  p.vel = Eigen::VectorXd::Zero(p.disp.size());
  p.alpha.setZero();
  p.fields = {{"mode", {double(mode)}},
              {"frequency_hz", {model->omega[mode - 1] / (2 * kPi)}},
              {"exaggeration", {opt.exaggeration}}};
  fs::create_directories(outDir);
  const std::string path = (fs::path(outDir) / (name + ".vtu")).string();
  sail::writeFileAtomically(path, vtuText(model, p));
  return path;
}

}  // namespace sail
