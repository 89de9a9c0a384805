// Tests of modal_model_io.cpp: bit-exact round trip, the on-disk layout (row-major, int32,
// 0-d scalars, units, root attributes) read back with the raw HDF5 C API, atomic writing, and
// the error of every kind of bad file (edited after writing, truncated, empty, text, missing).
#include <H5Cpp.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <hdf5.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <string>
#include <vector>

#include "model_factory.h"
#include "sail/modal_model/modal_model.h"
#include "tmpfs_mount.h"

#if defined(__SANITIZE_ADDRESS__)
// HDF5 1.10.8 leaks about 400 bytes inside libhdf5 each time it rejects metadata with a bad
// checksum (DamagedBytesAreDetectedNotParsed does that ~100 times). Not our allocation, and
// not fixable from outside: tell LeakSanitizer to ignore leaks whose stack is inside libhdf5.
extern "C" const char* __lsan_default_suppressions() { return "leak:libhdf5"; }
#endif

namespace sail {
namespace {

namespace fs = std::filesystem;
using test::makeModelData;
using ::testing::AllOf;
using ::testing::HasSubstr;

/// Each test writes into its own directory under the build tree (ctest runs tests as separate
/// processes in parallel, so the process id keeps them apart).
class ModalModelIo : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::current_path() / ("modal_model_io_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string file(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

void expectSameData(const ModalModelData& a, const ModalModelData& b) {
  // operator== on Eigen objects and strings: exact equality, no tolerance.
  EXPECT_EQ(a.mass, b.mass);
  EXPECT_EQ(a.inertia, b.inertia);
  EXPECT_EQ(a.omega, b.omega);
  EXPECT_EQ(a.zeta, b.zeta);
  EXPECT_EQ(a.mode_character, b.mode_character);
  EXPECT_EQ(a.B_U, b.B_U);
  EXPECT_EQ(a.B_Theta, b.B_Theta);
  EXPECT_EQ(a.B_hat, b.B_hat);
  EXPECT_EQ(a.lateral_columns, b.lateral_columns);
  EXPECT_EQ(a.R, b.R);
  EXPECT_EQ(a.Q_hat, b.Q_hat);
  EXPECT_EQ(a.area, b.area);
  EXPECT_EQ(a.area_first_moment, b.area_first_moment);
  EXPECT_EQ(a.S_U, b.S_U);
  EXPECT_EQ(a.S_Theta, b.S_Theta);
  EXPECT_EQ(a.S_b1_tip, b.S_b1_tip);
  EXPECT_EQ(a.S_s1, b.S_s1);
  EXPECT_EQ(a.p_tip_B, b.p_tip_B);
  EXPECT_EQ(a.p_s1_B, b.p_s1_B);
  EXPECT_EQ(a.boom_length, b.boom_length);
  EXPECT_EQ(a.vane_area, b.vane_area);
  EXPECT_EQ(a.nodes, b.nodes);
  EXPECT_EQ(a.Phi_nodes, b.Phi_nodes);
  EXPECT_EQ(a.triangles, b.triangles);
  EXPECT_EQ(a.triangle_quadrant, b.triangle_quadrant);
  EXPECT_EQ(a.boom_segments, b.boom_segments);
  EXPECT_EQ(a.sail_parameters, b.sail_parameters);
  EXPECT_EQ(a.sail_resolved, b.sail_resolved);
  EXPECT_EQ(a.provenance.software, b.provenance.software);
  EXPECT_EQ(a.provenance.created_utc, b.provenance.created_utc);
  EXPECT_EQ(a.provenance.source_file, b.provenance.source_file);
  EXPECT_EQ(a.provenance.options, b.provenance.options);
}

TEST_F(ModalModelIo, RoundTripIsBitExact) {
  const ModalModel m = ModalModel::fromData(makeModelData(5));
  const std::string path = file("m.h5");
  writeModalModel(m, path);
  const ModalModel r = readModalModel(path);
  EXPECT_EQ(r.source(), path);
  expectSameData(m.data(), r.data());
}

TEST_F(ModalModelIo, RoundTripOfRigidModelWithoutMesh) {
  ModalModelData d = makeModelData(0);
  d.nodes.resize(0, 3);
  d.Phi_nodes.resize(0, 0);
  d.triangles.resize(0, 3);
  d.triangle_quadrant.resize(0);
  d.boom_segments.resize(0, 2);
  d.provenance = Provenance{};  // empty strings survive too
  const ModalModel m = ModalModel::fromData(d);
  writeModalModel(m, file("rigid.h5"));
  expectSameData(m.data(), readModalModel(file("rigid.h5")).data());
}

// ----- the on-disk layout, read with the raw C API -------------------------------------------

std::vector<hsize_t> rawDims(hid_t f, const char* name) {
  const hid_t ds = H5Dopen2(f, name, H5P_DEFAULT);
  const hid_t sp = H5Dget_space(ds);
  std::vector<hsize_t> dims(static_cast<size_t>(H5Sget_simple_extent_ndims(sp)));
  H5Sget_simple_extent_dims(sp, dims.data(), nullptr);
  H5Sclose(sp);
  H5Dclose(ds);
  return dims;
}

template <class T>
std::vector<T> rawRead(hid_t f, const char* name, hid_t mem_type) {
  const hid_t ds = H5Dopen2(f, name, H5P_DEFAULT);
  const hid_t sp = H5Dget_space(ds);
  std::vector<T> buf(static_cast<size_t>(H5Sget_simple_extent_npoints(sp)));
  EXPECT_GE(H5Dread(ds, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()), 0) << name;
  H5Sclose(sp);
  H5Dclose(ds);
  return buf;
}

bool rawTypeIs(hid_t f, const char* name, hid_t type) {
  const hid_t ds = H5Dopen2(f, name, H5P_DEFAULT);
  const hid_t t = H5Dget_type(ds);
  const bool eq = H5Tequal(t, type) > 0;
  H5Tclose(t);
  H5Dclose(ds);
  return eq;
}

/// Strings are fixed-length, NUL-padded UTF-8 (docs/modal_model.md).
std::string rawStringAttribute(hid_t obj, const char* attr) {
  const hid_t a = H5Aopen(obj, attr, H5P_DEFAULT);
  const hid_t t = H5Aget_type(a);
  EXPECT_EQ(H5Tget_class(t), H5T_STRING) << attr;
  EXPECT_EQ(H5Tis_variable_str(t), 0) << attr;
  EXPECT_EQ(H5Tget_strpad(t), H5T_STR_NULLPAD) << attr;
  EXPECT_EQ(H5Tget_cset(t), H5T_CSET_UTF8) << attr;
  std::vector<char> buf(H5Tget_size(t));
  H5Aread(a, t, buf.data());
  H5Tclose(t);
  H5Aclose(a);
  return std::string(buf.begin(), std::find(buf.begin(), buf.end(), '\0'));
}

/// Bit-exact equality, NaN included (operator== says NaN != NaN).
template <class M>
void expectSameBits(const M& a, const M& b, const char* what) {
  ASSERT_EQ(a.rows(), b.rows()) << what;
  ASSERT_EQ(a.cols(), b.cols()) << what;
  EXPECT_EQ(std::memcmp(a.data(), b.data(), sizeof(typename M::Scalar) * a.size()), 0) << what;
}

TEST_F(ModalModelIo, ConvergenceVerdictRoundTripsAndIsOptional) {
  ModalModelData d = makeModelData(5);
  const ModalModel plain = ModalModel::fromData(d);
  d.convergence = test::makeConvergence(5);
  const ModalModel m = ModalModel::fromData(d);
  writeModalModel(m, file("v.h5"));
  writeModalModel(plain, file("plain.h5"));
  const ModalModel r = readModalModel(file("v.h5"));
  expectSameData(m.data(), r.data());
  ASSERT_TRUE(r->convergence.has_value());
  const ModeConvergence &a = *m->convergence, &b = *r->convergence;
  EXPECT_EQ(a.family, b.family);
  EXPECT_EQ(a.criterion, b.criterion);
  EXPECT_EQ(a.converged, b.converged);
  expectSameBits(a.mesh_parameter, b.mesh_parameter, "mesh_parameter");
  expectSameBits(a.relative_change, b.relative_change, "relative_change");
  expectSameBits(a.extrapolated_error, b.extrapolated_error, "extrapolated_error");
  expectSameBits(a.observed_order, b.observed_order, "observed_order");
  expectSameBits(a.subspace_mac, b.subspace_mac, "subspace_mac");
  expectSameBits(a.frequency, b.frequency, "frequency");
  // A file without the group (every file written before it existed) reads without it.
  EXPECT_FALSE(readModalModel(file("plain.h5"))->convergence.has_value());
  // The layout: group /convergence, flags as uint8, frequencies (N x L) row-major, attributes.
  const hid_t f = H5Fopen(file("v.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  EXPECT_TRUE(rawTypeIs(f, "convergence/converged", H5T_STD_U8LE));
  EXPECT_EQ(rawDims(f, "convergence/frequency"), (std::vector<hsize_t>{5, 3}));
  EXPECT_EQ(rawRead<double>(f, "convergence/frequency", H5T_NATIVE_DOUBLE)[1], a.frequency(0, 1));
  const hid_t g = H5Gopen2(f, "convergence", H5P_DEFAULT);
  EXPECT_EQ(rawStringAttribute(g, "family"), "straight");
  H5Gclose(g);
  H5Fclose(f);
}

TEST_F(ModalModelIo, ConvergenceVerdictOfTheWrongShapeIsRefused) {
  ModalModelData d = makeModelData(5);
  d.convergence = test::makeConvergence(5);
  const std::string path = file("bad.h5");
  writeModalModel(ModalModel::fromData(d), path);
  {
    H5::H5File h(path, H5F_ACC_RDWR);
    h.unlink("convergence/relative_change");
    const hsize_t n = 4;
    const std::vector<double> v(n, 0.0);
    h.createDataSet("convergence/relative_change", H5::PredType::IEEE_F64LE, H5::DataSpace(1, &n))
        .write(v.data(), H5::PredType::NATIVE_DOUBLE);
  }
  EXPECT_THAT([&] { readModalModel(path); },
              testing::ThrowsMessage<std::invalid_argument>(
                  AllOf(HasSubstr(path), HasSubstr("'convergence/relative_change'"),
                        HasSubstr("= (4)"), HasSubstr("expected (5)"))));
}

TEST_F(ModalModelIo, SquareBhatIsStoredRowMajor) {
  // N = 12 makes B_hat square, so a missing transpose would still give the right shape; the
  // element positions of the raw buffer decide. B_hat is far from symmetric (random entries).
  const ModalModelData d = makeModelData(12);
  ASSERT_NE(d.B_hat(0, 1), d.B_hat(1, 0));
  const std::string path = file("square.h5");
  writeModalModel(ModalModel::fromData(d), path);

  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  EXPECT_EQ(rawDims(f, "B_hat"), (std::vector<hsize_t>{12, 12}));
  const auto B = rawRead<double>(f, "B_hat", H5T_NATIVE_DOUBLE);
  for (int r = 0; r < 12; ++r)
    for (int c = 0; c < 12; ++c) ASSERT_EQ(B[r * 12 + c], d.B_hat(r, c)) << r << "," << c;

  // Phi_nodes: C order (nodes, 3, N), element [i][k][j] = Phi_nodes(3 i + k, j).
  EXPECT_EQ(rawDims(f, "Phi_nodes"), (std::vector<hsize_t>{9, 3, 12}));
  const auto P = rawRead<double>(f, "Phi_nodes", H5T_NATIVE_DOUBLE);
  for (int i = 0; i < 9; ++i)
    for (int k = 0; k < 3; ++k)
      for (int j = 0; j < 12; ++j)
        ASSERT_EQ(P[(i * 3 + k) * 12 + j], d.Phi_nodes(3 * i + k, j)) << i << "," << k << "," << j;

  // A non-square one: B_U (3 x 12), and the symmetric-free index arrays.
  EXPECT_EQ(rawDims(f, "B_U"), (std::vector<hsize_t>{3, 12}));
  const auto BU = rawRead<double>(f, "B_U", H5T_NATIVE_DOUBLE);
  // Column 4 is vane 2's f2, along K2 y = z x (+x2) = -x1 (docs/theory.md section 3): row-major
  // element [0][4] = -1, where a column-major buffer would hold B_U(1, 1) = K1 y . x2 = +1.
  EXPECT_EQ(BU[0 * 12 + 4], -1.0);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 12; ++c) EXPECT_EQ(BU[r * 12 + c], d.B_U(r, c)) << r << "," << c;
  EXPECT_EQ(rawDims(f, "triangles"), (std::vector<hsize_t>{4, 3}));
  const auto tri = rawRead<int>(f, "triangles", H5T_NATIVE_INT);
  EXPECT_EQ(tri, (std::vector<int>{0, 1, 2, 0, 2, 3, 0, 3, 4, 0, 4, 1}));
  H5Fclose(f);
}

TEST_F(ModalModelIo, FileLayoutFollowsDesignSection5) {
  const ModalModelData d = makeModelData(5);
  const std::string path = file("layout.h5");
  writeModalModel(ModalModel::fromData(d), path);
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);

  // Scalars are 0-d; integers are int32; floats are float64 little-endian.
  for (const char* s : {"mass", "area", "boom_length", "vane_area"}) {
    EXPECT_TRUE(rawDims(f, s).empty()) << s;
    EXPECT_TRUE(rawTypeIs(f, s, H5T_IEEE_F64LE)) << s;
  }
  for (const char* s : {"lateral_columns", "triangles", "triangle_quadrant", "boom_segments"})
    EXPECT_TRUE(rawTypeIs(f, s, H5T_STD_I32LE)) << s;
  EXPECT_EQ(rawRead<int>(f, "lateral_columns", H5T_NATIVE_INT),
            (std::vector<int>{1, 2, 4, 5, 7, 8, 10, 11}));
  EXPECT_EQ(rawDims(f, "p_tip_B"), (std::vector<hsize_t>{4, 3}));
  const auto tips = rawRead<double>(f, "p_tip_B", H5T_NATIVE_DOUBLE);
  EXPECT_EQ(tips[1 * 3 + 1], test::kBoomLength);  // row = vane 2, on +x2
  EXPECT_EQ(rawDims(f, "R"), (std::vector<hsize_t>{3, 8}));
  EXPECT_EQ(rawDims(f, "Q_hat"), (std::vector<hsize_t>{5, 3}));
  EXPECT_EQ(rawDims(f, "S_Theta"), (std::vector<hsize_t>{3, 5}));
  EXPECT_EQ(rawDims(f, "mode_character"), (std::vector<hsize_t>{5}));
  const auto mass = rawRead<double>(f, "mass", H5T_NATIVE_DOUBLE);
  EXPECT_EQ(mass[0], 390.5376);

  // Units on every dataset; provenance and the schema version at the root.
  const hid_t om = H5Dopen2(f, "omega", H5P_DEFAULT);
  EXPECT_EQ(rawStringAttribute(om, "units"), "rad/s");
  H5Dclose(om);
  const hid_t in = H5Dopen2(f, "inertia", H5P_DEFAULT);
  EXPECT_EQ(rawStringAttribute(in, "units"), "kg m^2");
  H5Dclose(in);
  H5G_info_t ginfo;
  H5Gget_info(f, &ginfo);
  EXPECT_EQ(ginfo.nlinks, 27u);  // the 27 datasets of docs/modal_model.md
  for (hsize_t i = 0; i < ginfo.nlinks; ++i) {
    char name[64];
    H5Lget_name_by_idx(f, ".", H5_INDEX_NAME, H5_ITER_INC, i, name, sizeof name, H5P_DEFAULT);
    EXPECT_GT(H5Aexists_by_name(f, name, "units", H5P_DEFAULT), 0) << name;
  }
  const hid_t av = H5Aopen(f, "schema_version", H5P_DEFAULT);
  int version = 0;
  H5Aread(av, H5T_NATIVE_INT, &version);
  H5Aclose(av);
  EXPECT_EQ(version, kModalModelSchemaVersion);
  EXPECT_EQ(rawStringAttribute(f, "software"), d.provenance.software);
  EXPECT_EQ(rawStringAttribute(f, "created_utc"), d.provenance.created_utc);
  EXPECT_THAT(rawStringAttribute(f, "description"), HasSubstr("row-major"));
  H5Fclose(f);
}

// ----- writing --------------------------------------------------------------------------------

TEST_F(ModalModelIo, WriterLeavesNoTemporaryFile) {
  const std::string path = file("atomic.h5");
  writeModalModel(ModalModel::fromData(makeModelData()), path);
  writeModalModel(ModalModel::fromData(makeModelData(3)), path);  // replaces the first
  EXPECT_EQ(readModalModel(path).numModes(), 3);
  int entries = 0;
  for (const auto& e : fs::directory_iterator(dir_)) {
    ++entries;
    EXPECT_EQ(e.path().filename(), "atomic.h5");
  }
  EXPECT_EQ(entries, 1);
}

TEST_F(ModalModelIo, WriterFailureNamesFileAndCleansUp) {
  const std::string path = file("no_such_dir/m.h5");
  EXPECT_THAT([&] { writeModalModel(ModalModel::fromData(makeModelData()), path); },
              testing::ThrowsMessage<std::runtime_error>(
                  AllOf(HasSubstr(path), HasSubstr("cannot write modal model"))));
  EXPECT_TRUE(fs::is_empty(dir_));
}

// Issue 10 item 2: a full disk used to crash HDF5 (SIGSEGV in H5F__close after a failed
// H5Dclose) and leave "<path>.tmp-<pid>" behind. Now: IoError naming the path and "No space
// left on device", no temporary, and an older file under the same name untouched.
TEST_F(ModalModelIo, FullDiskIsACleanErrorAndKeepsTheOldFile) {
  const std::string probe = file("probe.h5");
  const ModalModel big = ModalModel::fromData(makeModelData(200));
  writeModalModel(big, probe);
  const auto big_size = fs::file_size(probe);
  const ModalModel small = ModalModel::fromData(makeModelData(1));
  writeModalModel(small, probe);
  const auto small_size = fs::file_size(probe);
  ASSERT_LT(2 * small_size + 8192, big_size) << "the test needs a big model 2x the small one";
  // Room for the small model but not for the big one (tmpfs rounds up to 4 KiB pages).
  test::TmpfsMount disk(dir_ / "full", static_cast<long>(small_size + big_size / 2));
  if (!disk.ok()) GTEST_SKIP() << "cannot make a small disk: " << disk.why();
  const std::string path = (disk.dir() / "m.h5").string();
  writeModalModel(small, path);
  EXPECT_THAT([&] { writeModalModel(big, path); },
              testing::ThrowsMessage<IoError>(
                  AllOf(HasSubstr(path), HasSubstr("No space left on device"))));
  int entries = 0;
  for (const auto& e : fs::directory_iterator(disk.dir())) {
    ++entries;
    EXPECT_EQ(e.path().filename(), "m.h5") << "left behind: " << e.path();
  }
  EXPECT_EQ(entries, 1);
  EXPECT_EQ(readModalModel(path).numModes(), 1) << "the older file must be untouched";
}

// The reader from memory (HDF5 core driver, used by the fuzzer) sees exactly the file.
TEST_F(ModalModelIo, ReadFromMemoryEqualsReadFromFile) {
  const std::string path = file("mem.h5");
  writeModalModel(ModalModel::fromData(makeModelData()), path);
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  expectSameData(readModalModel(path).data(), readModalModelFromMemory(bytes, "mem").data());
  EXPECT_THAT([&] { readModalModelFromMemory("not hdf5 at all", "junk"); },
              testing::ThrowsMessage<IoError>(HasSubstr("junk: cannot read modal model")));
  EXPECT_THAT([&] { readModalModelFromMemory(bytes.substr(0, bytes.size() / 2), "half"); },
              testing::ThrowsMessage<std::runtime_error>(HasSubstr("half: ")));
}

// Item 10: the complete resolved sail description travels with the model.
TEST_F(ModalModelIo, ResolvedSailDescriptionRoundTrips) {
  ModalModelData d = makeModelData();
  d.sail_resolved = "name: x\nsail:\n  side: 150\n";
  const std::string path = file("resolved.h5");
  writeModalModel(ModalModel::fromData(d), path);
  EXPECT_EQ(readModalModel(path)->sail_resolved, d.sail_resolved);
  d.sail_resolved.clear();  // files written before the dataset existed read as empty
  writeModalModel(ModalModel::fromData(d), path);
  EXPECT_EQ(readModalModel(path)->sail_resolved, "");
}

// ----- files that are not model files -----------------------------------------------------------

TEST_F(ModalModelIo, MissingFile) {
  const std::string path = file("absent.h5");
  EXPECT_THAT([&] { readModalModel(path); },
              testing::ThrowsMessage<std::runtime_error>(
                  AllOf(HasSubstr(path), HasSubstr("file does not exist"))));
}

TEST_F(ModalModelIo, EmptyFile) {
  const std::string path = file("empty.h5");
  std::ofstream(path).close();
  EXPECT_THAT([&] { readModalModel(path); },
              testing::ThrowsMessage<std::runtime_error>(
                  AllOf(HasSubstr(path), HasSubstr("file is empty (0 bytes)"))));
}

TEST_F(ModalModelIo, TextFile) {
  const std::string path = file("sail.yaml");
  std::ofstream(path) << "side: 150.0\nmodes: 20\n";
  EXPECT_THAT([&] { readModalModel(path); }, testing::ThrowsMessage<std::runtime_error>(AllOf(
                                                 HasSubstr(path), HasSubstr("not an HDF5 file"))));
}

TEST_F(ModalModelIo, Directory) {
  EXPECT_THAT([&] { readModalModel(dir_.string()); },
              testing::ThrowsMessage<std::runtime_error>(HasSubstr("not a regular file")));
}

TEST_F(ModalModelIo, TruncatedFile) {
  const std::string path = file("full.h5");
  writeModalModel(ModalModel::fromData(makeModelData()), path);
  const std::string cut = file("cut.h5");
  const auto size = fs::file_size(path);
  {
    std::ifstream in(path, std::ios::binary);
    std::vector<char> bytes(size / 2);
    in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    std::ofstream(cut, std::ios::binary)
        .write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  }
  EXPECT_THAT([&] { readModalModel(cut); },
              testing::ThrowsMessage<std::runtime_error>(
                  AllOf(HasSubstr(cut), HasSubstr("truncated or corrupt"))));
}

TEST_F(ModalModelIo, DamagedBytesAreDetectedNotParsed) {
  // Overwrite 8 bytes with 0xFF at every 32nd offset of a valid file. Each read must either
  // throw (runtime_error for damage HDF5 detects through its checksums, invalid_argument for
  // damage that still parses) or return exactly the original model (the bytes were unused
  // space). A crash, a hang or a silently different model fails the test.
  const ModalModel original = ModalModel::fromData(makeModelData(5));
  const std::string path = file("good.h5");
  writeModalModel(original, path);
  std::vector<char> bytes(fs::file_size(path));
  std::ifstream(path, std::ios::binary)
      .read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  const std::string damaged = file("damaged.h5");
  int detected = 0, unchanged = 0;
  for (size_t offset = 0; offset < bytes.size(); offset += 32) {
    std::vector<char> b = bytes;
    for (size_t i = offset; i < std::min(offset + 8, b.size()); ++i) b[i] = '\xff';
    std::ofstream(damaged, std::ios::binary)
        .write(b.data(), static_cast<std::streamsize>(b.size()));
    try {
      const ModalModel m = readModalModel(damaged);
      SCOPED_TRACE("offset " + std::to_string(offset));
      expectSameData(original.data(), m.data());
      ++unchanged;
    } catch (const std::runtime_error& e) {
      EXPECT_THAT(e.what(), HasSubstr(damaged)) << offset;
      ++detected;
    } catch (const std::invalid_argument& e) {
      EXPECT_THAT(e.what(), HasSubstr(damaged)) << offset;
      ++detected;
    }
  }
  // Most of the file is metadata and data: nearly every hit must be detected.
  EXPECT_GT(detected, 3 * unchanged) << detected << " detected, " << unchanged << " unchanged";
}

TEST_F(ModalModelIo, HdfFileThatIsNotAModel) {
  const std::string path = file("other.h5");
  H5::H5File(path, H5F_ACC_TRUNC).close();
  EXPECT_THAT([&] { readModalModel(path); },
              testing::ThrowsMessage<std::invalid_argument>(
                  AllOf(HasSubstr(path), HasSubstr("'schema_version'"), HasSubstr("missing"))));
}

TEST_F(ModalModelIo, AbsentOptionalDatasets) {
  // zeta absent means undamped; mode_character absent means "unknown" (docs/modal_model.md).
  const std::string path = file("opt.h5");
  writeModalModel(ModalModel::fromData(makeModelData()), path);
  {
    H5::H5File f(path, H5F_ACC_RDWR);
    f.unlink("zeta");
    f.unlink("mode_character");
  }
  const ModalModel m = readModalModel(path);
  EXPECT_EQ(m->zeta, Eigen::VectorXd::Zero(5));
  EXPECT_EQ(m->mode_character, std::vector<std::string>(5, "unknown"));
}

TEST_F(ModalModelIo, VariableLengthStringsAreRead) {
  // We write fixed-length strings; h5py writes Python str as variable-length: read both.
  const std::string path = file("vlen.h5");
  writeModalModel(ModalModel::fromData(makeModelData()), path);
  {
    H5::H5File f(path, H5F_ACC_RDWR);
    const H5::StrType t(H5::PredType::C_S1, H5T_VARIABLE);
    f.unlink("sail_parameters");
    f.createDataSet("sail_parameters", t, H5::DataSpace(H5S_SCALAR))
        .write(std::string("side: 150"), t);
    f.unlink("mode_character");
    const hsize_t n = 5;
    const char* modes[5] = {"a", "", "ccc", "boom", "membrane"};
    f.createDataSet("mode_character", t, H5::DataSpace(1, &n)).write(modes, t);
  }
  const ModalModel m = readModalModel(path);
  EXPECT_EQ(m->sail_parameters, "side: 150");
  EXPECT_EQ(m->mode_character, (std::vector<std::string>{"a", "", "ccc", "boom", "membrane"}));
}

TEST_F(ModalModelIo, StringsAreFixedLengthUtf8) {
  const ModalModelData d = makeModelData();
  const std::string path = file("strings.h5");
  writeModalModel(ModalModel::fromData(d), path);
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const hid_t ds = H5Dopen2(f, "mode_character", H5P_DEFAULT);
  const hid_t t = H5Dget_type(ds);
  EXPECT_EQ(H5Tis_variable_str(t), 0);
  EXPECT_EQ(H5Tget_cset(t), H5T_CSET_UTF8);
  EXPECT_EQ(H5Tget_size(t), std::string("membrane quadrant 2").size());  // the longest
  H5Tclose(t);
  H5Dclose(ds);
  H5Fclose(f);
}

// ----- files edited after writing: one per kind of corruption ---------------------------------

struct Corruption {
  std::string name;
  std::function<void(H5::H5File&)> apply;
  bool io_error;  // std::runtime_error (true) or std::invalid_argument (false)
  std::vector<std::string> message;
};

void PrintTo(const Corruption& c, std::ostream* os) { *os << c.name; }

void replaceReal(H5::H5File& f, const std::string& name, const std::vector<hsize_t>& dims,
                 double fill) {
  f.unlink(name);
  H5::DataSpace sp = dims.empty() ? H5::DataSpace(H5S_SCALAR)
                                  : H5::DataSpace(static_cast<int>(dims.size()), dims.data());
  std::vector<double> v(static_cast<size_t>(sp.getSimpleExtentNpoints()), fill);
  f.createDataSet(name, H5::PredType::IEEE_F64LE, sp).write(v.data(), H5::PredType::NATIVE_DOUBLE);
}

/// Overwrites element \p index (row-major) of an existing float dataset, shape unchanged.
void setElement(H5::H5File& f, const std::string& name, size_t index, double value) {
  H5::DataSet ds = f.openDataSet(name);
  std::vector<double> v(static_cast<size_t>(ds.getSpace().getSimpleExtentNpoints()));
  ds.read(v.data(), H5::PredType::NATIVE_DOUBLE);
  v.at(index) = value;
  ds.write(v.data(), H5::PredType::NATIVE_DOUBLE);
}

void setSchemaVersion(H5::H5File& f, int v) {
  H5::Group root = f.openGroup("/");
  root.removeAttr("schema_version");
  root.createAttribute("schema_version", H5::PredType::STD_I32LE, H5::DataSpace(H5S_SCALAR))
      .write(H5::PredType::NATIVE_INT, &v);
}

class CorruptedFile : public ModalModelIo, public ::testing::WithParamInterface<Corruption> {};

TEST_P(CorruptedFile, ThrowsNamingFileAndDataset) {
  const std::string path = file("corrupt.h5");
  writeModalModel(ModalModel::fromData(makeModelData(5)), path);
  {
    H5::H5File f(path, H5F_ACC_RDWR);
    GetParam().apply(f);
  }
  try {
    readModalModel(path);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_FALSE(GetParam().io_error) << e.what();
    EXPECT_THAT(e.what(), HasSubstr(path + ": "));
    for (const std::string& s : GetParam().message) EXPECT_THAT(e.what(), HasSubstr(s));
  } catch (const std::runtime_error& e) {
    EXPECT_TRUE(GetParam().io_error) << e.what();
    EXPECT_THAT(e.what(), HasSubstr(path + ": "));
    for (const std::string& s : GetParam().message) EXPECT_THAT(e.what(), HasSubstr(s));
  }
}

const double kNaN = std::numeric_limits<double>::quiet_NaN();

const std::vector<Corruption> kCorruptions = {
    {"BhatWrongShape",
     [](auto& f) {
       replaceReal(f, "B_hat", {5, 11}, 0.0);
     },
     false,
     {"dataset 'B_hat'", "wrong shape", "= (5 x 11)", "expected (5 x 12)"}},
    {"BhatTransposed",
     [](auto& f) {
       replaceReal(f, "B_hat", {12, 5}, 0.0);
     },
     false,
     {"dataset 'B_hat'", "= (12 x 5)", "expected (5 x 12)"}},
    {"MassNotScalar",
     [](auto& f) { replaceReal(f, "mass", {1}, 390.0); },
     false,
     {"dataset 'mass'", "wrong rank", "= 1-d (1)", "expected 0-d () (scalar)"}},
    {"PhiNodesWrongShape",
     [](auto& f) {
       replaceReal(f, "Phi_nodes", {9, 3, 4}, 0.0);
     },
     false,
     {"dataset 'Phi_nodes'", "= (9 x 3 x 4)", "expected (9 x 3 x 5)"}},
    {"PhiNodesFlat",
     [](auto& f) {
       replaceReal(f, "Phi_nodes", {27, 5}, 0.0);
     },
     false,
     {"dataset 'Phi_nodes'", "wrong rank", "= 2-d (27 x 5)", "expected 3-d (9 x 3 x 5)"}},
    {"NodesWrongColumns",
     [](auto& f) {
       replaceReal(f, "nodes", {9, 2}, 0.0);
     },
     false,
     {"dataset 'nodes'", "= (9 x 2)", "expected (any x 3)"}},
    {"OmegaNaN",
     [](auto& f) { setElement(f, "omega", 2, kNaN); },
     false,
     {"dataset 'omega'", "= nan"}},
    {"OmegaNegative",
     [](auto& f) { setElement(f, "omega", 0, -0.25); },
     false,
     {"dataset 'omega'", "not positive", "= -0.25"}},
    {"OmegaDescending",
     [](auto& f) { setElement(f, "omega", 4, 0.01); },
     false,
     {"dataset 'omega'", "not ascending at element 4", "= 0.01"}},
    {"InertiaAsymmetric",
     [](auto& f) { setElement(f, "inertia", 1, 100.0); },
     false,
     {"dataset 'inertia'", "not symmetric"}},
    {"MassNegative",
     [](auto& f) { replaceReal(f, "mass", {}, -1.0); },
     false,
     {"dataset 'mass'", "= -1", "> 0"}},
    {"RInconsistent",
     [](auto& f) { setElement(f, "R", 3, 1.0); },
     false,
     {"dataset 'R'", "inconsistent"}},
    {"QhatInfinite",
     [](auto& f) { setElement(f, "Q_hat", 7, std::numeric_limits<double>::infinity()); },
     false,
     {"dataset 'Q_hat'", "[2,1]", "= inf"}},
    {"MissingDataset", [](auto& f) { f.unlink("Q_hat"); }, false, {"dataset 'Q_hat'", "missing"}},
    {"DatasetIsAGroup",
     [](auto& f) {
       f.unlink("S_U");
       f.createGroup("S_U");
     },
     false,
     {"dataset 'S_U'", "missing"}},
    {"TrianglesAsFloat",
     [](auto& f) {
       replaceReal(f, "triangles", {4, 3}, 1.0);
     },
     false,
     {"dataset 'triangles'", "wrong type", "= floating point", "expected integer"}},
    {"OmegaAsInteger",
     [](auto& f) {
       f.unlink("omega");
       const hsize_t n = 5;
       const int v[5] = {1, 2, 3, 4, 5};
       f.createDataSet("omega", H5::PredType::STD_I32LE, H5::DataSpace(1, &n))
           .write(v, H5::PredType::NATIVE_INT);
     },
     false,
     {"dataset 'omega'", "wrong type", "= integer", "expected floating point"}},
    {"SailParametersNotString",
     [](auto& f) { replaceReal(f, "sail_parameters", {}, 1.0); },
     false,
     {"dataset 'sail_parameters'", "wrong type", "expected string"}},
    {"TriangleIndexOutOfRange",
     [](auto& f) {
       H5::DataSet ds = f.openDataSet("triangles");
       std::vector<int> v(12);
       ds.read(v.data(), H5::PredType::NATIVE_INT);
       v[5] = 42;
       ds.write(v.data(), H5::PredType::NATIVE_INT);
     },
     false,
     {"dataset 'triangles'", "[1,2]", "= 42", "expected 0..8"}},
    {"LateralColumnsOutOfRange",
     [](auto& f) {
       H5::DataSet ds = f.openDataSet("lateral_columns");
       const int v[8] = {1, 2, 4, 5, 7, 8, 10, 12};
       ds.write(v, H5::PredType::NATIVE_INT);
     },
     false,
     {"dataset 'lateral_columns'", "= 12", "expected 0..11"}},
    {"NullDataspace",
     [](auto& f) {
       f.unlink("area");
       f.createDataSet("area", H5::PredType::IEEE_F64LE, H5::DataSpace(H5S_NULL));
     },
     false,
     {"dataset 'area'", "null"}},
    {"SchemaVersionWrong",
     [](auto& f) { setSchemaVersion(f, 2); },
     false,
     {"'schema_version'", "unsupported schema version", "got 2", "expected 1"}},
    {"SchemaVersionMissing",
     [](auto& f) { f.openGroup("/").removeAttr("schema_version"); },
     false,
     {"'schema_version'", "missing"}},
    {"SchemaVersionNotInteger",
     [](auto& f) {
       H5::Group root = f.openGroup("/");
       root.removeAttr("schema_version");
       const H5::StrType t(H5::PredType::C_S1, H5T_VARIABLE);
       root.createAttribute("schema_version", t, H5::DataSpace(H5S_SCALAR))
           .write(t, std::string("1"));
     },
     false,
     {"'schema_version'", "wrong type"}},
};

INSTANTIATE_TEST_SUITE_P(AllKinds, CorruptedFile, ::testing::ValuesIn(kCorruptions),
                         [](const auto& info) { return info.param.name; });

}  // namespace
}  // namespace sail
