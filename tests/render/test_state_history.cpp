// Tests of sail/render/state_history.h: round trip, crash safety, validation messages.
#include <H5Cpp.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "sail/common/errors.h"
#include "sail/render/state_history.h"
#include "scratch_dir.h"

namespace {

namespace fs = std::filesystem;

// One scratch folder per test (tests/support/scratch_dir.h): ctest runs them in parallel.
std::string tempPath(const std::string& name) { return sail::test::scratchFile(name); }

/// A record whose every entry is a distinct function of (row, index), so a swapped row or
/// column shows up in the comparison.
sail::StateRecord makeRecord(int row, int modes) {
  sail::StateRecord r;
  r.time = 0.1 * row;
  const double a = 0.01 * row;  // rotation about a fixed axis keeps |q| = 1
  r.q << std::cos(a), std::sin(a) * 0.6, 0.0, std::sin(a) * 0.8, row, -2.0 * row, 0.5;
  for (int k = 0; k < 6; ++k) r.u[k] = 100.0 * row + k;
  r.eta.resize(modes);
  r.etaDot.resize(modes);
  for (int k = 0; k < modes; ++k) {
    r.eta[k] = 1e-3 * (row + 1) * (k + 1);
    r.etaDot[k] = -1e-4 * row * (k + 2);
  }
  for (int k = 0; k < 8; ++k) r.alpha[k] = 0.01 * (k + 1) * std::sin(0.3 * row);
  return r;
}

void expectRowEqual(const sail::StateRecord& a, const sail::StateRecord& b) {
  EXPECT_EQ(a.time, b.time);
  EXPECT_EQ(a.q, b.q);
  EXPECT_EQ(a.u, b.u);
  EXPECT_EQ(a.eta, b.eta);
  EXPECT_EQ(a.etaDot, b.etaDot);
  EXPECT_EQ(a.alpha, b.alpha);
}

sail::StateHistoryInfo makeInfo(int modes) {
  return {"models/paper sail.h5", modes, "attitude", "paper_maneuver", ""};
}

template <typename F>
std::string messageOf(F&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "<no exception>";
}

TEST(StateHistory, RoundTripIsBitExact) {
  const std::string path = tempPath("round_trip.h5");
  const int modes = 5, rows = 37;  // not a multiple of the batch: the last batch is partial
  {
    sail::StateHistoryWriter w(path, makeInfo(modes), 16);
    for (int i = 0; i < rows; ++i) w.append(makeRecord(i, modes));
    EXPECT_EQ(w.numRows(), rows);
  }
  const sail::StateHistory h = sail::readStateHistory(path);
  EXPECT_EQ(h.info.modelFile, "models/paper sail.h5");
  EXPECT_EQ(h.info.modes, modes);
  EXPECT_EQ(h.info.controller, "attitude");
  EXPECT_EQ(h.info.scenario, "paper_maneuver");
  ASSERT_EQ(h.numRows(), rows);
  EXPECT_EQ(h.eta.cols(), modes);
  for (int i = 0; i < rows; ++i) expectRowEqual(h.row(i), makeRecord(i, modes));
}

TEST(StateHistory, ShapesSeenByAnIndependentHdf5Read) {
  const std::string path = tempPath("shapes.h5");
  {
    sail::StateHistoryWriter w(path, makeInfo(3), 4);
    for (int i = 0; i < 10; ++i) w.append(makeRecord(i, 3));
  }
  H5::H5File f(path, H5F_ACC_RDONLY);
  auto dims = [&](const char* name) {
    H5::DataSpace s = f.openDataSet(name).getSpace();
    hsize_t d[2] = {0, 0};
    const int rank = s.getSimpleExtentDims(d);
    return std::to_string(rank) + ":" + std::to_string(d[0]) + "x" + std::to_string(d[1]);
  };
  EXPECT_EQ(dims("time"), "1:10x0");
  EXPECT_EQ(dims("q"), "2:10x7");
  EXPECT_EQ(dims("u"), "2:10x6");
  EXPECT_EQ(dims("eta"), "2:10x3");
  EXPECT_EQ(dims("eta_dot"), "2:10x3");
  EXPECT_EQ(dims("alpha"), "2:10x8");
  // Row-major: element (row 2, column 4) of q is the x position of row 2.
  double q[10][7];
  f.openDataSet("q").read(q, H5::PredType::NATIVE_DOUBLE);
  EXPECT_EQ(q[2][4], 2.0);
}

TEST(StateHistory, ZeroModesRigidRun) {
  const std::string path = tempPath("rigid.h5");
  {
    sail::StateHistoryWriter w(path, makeInfo(0), 3);
    for (int i = 0; i < 7; ++i) w.append(makeRecord(i, 0));
  }
  const sail::StateHistory h = sail::readStateHistory(path);
  ASSERT_EQ(h.numRows(), 7);
  EXPECT_EQ(h.eta.cols(), 0);
  expectRowEqual(h.row(6), makeRecord(6, 0));
}

TEST(StateHistory, CrashedWriterKeepsFlushedBatches) {
  const std::string path = tempPath("crashed.h5");
  const int batch = 8, written = 29;  // 3 full batches flushed, 5 rows lost with the process
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    sail::StateHistoryWriter w(path, makeInfo(2), batch);
    for (int i = 0; i < written; ++i) w.append(makeRecord(i, 2));
    _exit(0);  // dies without destructors, as a crashed run would
  }
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  const sail::StateHistory h = sail::readStateHistory(path);
  ASSERT_EQ(h.numRows(), (written / batch) * batch);
  for (int i = 0; i < h.numRows(); ++i) expectRowEqual(h.row(i), makeRecord(i, 2));
}

TEST(StateHistory, TimeIsTheCommitRecord) {
  // A crash inside a batch can leave q longer than time; the extra rows are ignored.
  const std::string path = tempPath("ragged.h5");
  {
    sail::StateHistoryWriter w(path, makeInfo(1), 5);
    for (int i = 0; i < 5; ++i) w.append(makeRecord(i, 1));
  }
  {
    H5::H5File f(path, H5F_ACC_RDWR);
    H5::DataSet q = f.openDataSet("q");
    const hsize_t size[2] = {7, 7};
    q.extend(size);
  }
  EXPECT_EQ(sail::readStateHistory(path).numRows(), 5);
}

TEST(StateHistory, ByteTruncatedFileGivesRuntimeErrorNamingFile) {
  const std::string good = tempPath("good.h5"), cut = tempPath("cut.h5");
  {
    sail::StateHistoryWriter w(good, makeInfo(4), 16);
    for (int i = 0; i < 100; ++i) w.append(makeRecord(i, 4));
  }
  const auto size = fs::file_size(good);
  fs::copy_file(good, cut, fs::copy_options::overwrite_existing);
  fs::resize_file(cut, size / 3);
  const std::string msg = messageOf([&] { sail::readStateHistory(cut); });
  EXPECT_NE(msg.find(cut), std::string::npos) << msg;
  EXPECT_THROW(sail::readStateHistory(cut), std::exception);
}

TEST(StateHistory, MissingAndNonHdf5Files) {
  EXPECT_THROW(sail::readStateHistory(tempPath("does_not_exist.h5")), std::runtime_error);
  const std::string text = tempPath("not_hdf5.h5");
  std::ofstream(text) << "time,q\n0,1\n";
  EXPECT_THROW(sail::readStateHistory(text), std::runtime_error);
  EXPECT_NE(messageOf([&] { sail::readStateHistory(text); }).find("not_hdf5.h5"),
            std::string::npos);
}

TEST(StateHistory, WrongColumnCountNamesDataset) {
  const std::string path = tempPath("bad_q.h5");
  {
    sail::StateHistoryWriter w(path, makeInfo(2), 4);
    w.append(makeRecord(0, 2));
  }
  {
    H5::H5File f(path, H5F_ACC_RDWR);
    f.unlink("alpha");
    const hsize_t d[2] = {1, 6};
    f.createDataSet("alpha", H5::PredType::NATIVE_DOUBLE, H5::DataSpace(2, d));
  }
  const std::string msg = messageOf([&] { sail::readStateHistory(path); });
  EXPECT_NE(msg.find("'alpha'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("6 columns, expected 8"), std::string::npos) << msg;
}

TEST(StateHistory, WriterRejectsBadInput) {
  const std::string path = tempPath("bad_input.h5");
  EXPECT_THROW(sail::StateHistoryWriter(path, makeInfo(-1)), std::invalid_argument);
  EXPECT_THROW(sail::StateHistoryWriter(path, makeInfo(2), 0), std::invalid_argument);
  sail::StateHistoryWriter w(path, makeInfo(2));
  const std::string msg = messageOf([&] { w.append(makeRecord(0, 3)); });
  EXPECT_NE(msg.find("expected modes = 2"), std::string::npos) << msg;
  sail::StateRecord nan = makeRecord(1, 2);
  nan.eta[1] = std::nan("");
  EXPECT_THROW(w.append(nan), std::invalid_argument);
  w.close();
  EXPECT_THROW(w.append(makeRecord(2, 2)), std::logic_error);
  EXPECT_THROW(sail::StateHistoryWriter(tempPath("no_such_dir/x.h5"), makeInfo(1)),
               std::runtime_error);
}

TEST(StateHistory, RowOutOfRange) {
  const std::string path = tempPath("range.h5");
  {
    sail::StateHistoryWriter w(path, makeInfo(1));
    w.append(makeRecord(0, 1));
  }
  const sail::StateHistory h = sail::readStateHistory(path);
  EXPECT_THROW(h.row(1), std::out_of_range);
  EXPECT_THROW(h.row(-1), std::out_of_range);
}

// ---- checksums (issue 27 item 18) ---------------------------------------------------------

// Every dataset of a new file is chunked with the Fletcher-32 filter.
TEST(StateHistory, DatasetsCarryFletcher32Checksums) {
  const std::string path = tempPath("filters.h5");
  {
    sail::StateHistoryWriter w(path, makeInfo(3), 4);
    for (int i = 0; i < 10; ++i) w.append(makeRecord(i, 3));
  }
  H5::H5File f(path, H5F_ACC_RDONLY);
  for (const char* name : {"time", "q", "u", "eta", "eta_dot", "alpha"}) {
    SCOPED_TRACE(name);
    const H5::DSetCreatPropList p = f.openDataSet(name).getCreatePlist();
    EXPECT_EQ(p.getLayout(), H5D_CHUNKED);
    unsigned flags = 0;
    size_t n = 0;
    char fname[64];
    EXPECT_GE(H5Pget_filter_by_id2(p.getId(), H5Z_FILTER_FLETCHER32, &flags, &n, nullptr,
                                   sizeof fname, fname, nullptr),
              0);
  }
}

// Where the 8 bytes of \p value (a double written unfiltered into a chunk) are in the file.
std::uint64_t offsetOf(const std::string& path, double value) {
  std::ifstream in(path, std::ios::binary);
  const std::string b((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string needle(reinterpret_cast<const char*>(&value), sizeof value);
  const auto at = b.find(needle);
  return at == std::string::npos ? 0 : at;
}

void flipByte(const std::string& path, std::uint64_t at) {
  std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
  f.seekg(static_cast<std::streamoff>(at));
  char c = 0;
  f.get(c);
  f.seekp(static_cast<std::streamoff>(at));
  f.put(static_cast<char>(c ^ 0x04));
}

// One changed byte in the vane angles (the campaign's case: angles 0.31 rad off, rendered
// without complaint) is refused, naming the file, the dataset and the checksum.
TEST(StateHistory, ChangedByteInADatasetIsRefusedNamingIt) {
  const std::string path = tempPath("flipped.h5");
  {
    sail::StateHistoryWriter w(path, makeInfo(4), 16);
    for (int i = 0; i < 100; ++i) w.append(makeRecord(i, 4));
  }
  // A value found only in that dataset (makeRecord): vane angle 3 of row 7, eta_2 of row 9,
  // the time of row 37.
  const std::pair<const char*, double> cases[] = {{"alpha", makeRecord(7, 4).alpha[2]},
                                                  {"eta", makeRecord(9, 4).eta[1]},
                                                  {"time", makeRecord(37, 4).time}};
  for (const auto& [name, value] : cases) {
    SCOPED_TRACE(name);
    const std::string copy = tempPath(std::string("flipped_") + name + ".h5");
    fs::copy_file(path, copy, fs::copy_options::overwrite_existing);
    const std::uint64_t at = offsetOf(copy, value);
    ASSERT_GT(at, 0u);
    flipByte(copy, at + 3);  // inside the dataset's data
    const std::string msg = messageOf([&] { sail::readStateHistory(copy); });
    EXPECT_NE(msg.find(copy), std::string::npos) << msg;
    EXPECT_NE(msg.find(std::string("dataset '") + name + "'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("checksum"), std::string::npos) << msg;
    EXPECT_THROW(sail::readStateHistory(copy), sail::IoError);
  }
  EXPECT_EQ(sail::readStateHistory(path).numRows(), 100);  // the original is fine
}

// One byte in a thousand flipped anywhere in the file (data or metadata): the read fails
// cleanly, in a child process so that a crash inside HDF5 would be seen as one.
TEST(StateHistory, OneByteInAThousandFlippedIsRefused) {
  const std::string path = tempPath("sparse_flips.h5");
  {
    sail::StateHistoryWriter w(path, makeInfo(10), 16);
    for (int i = 0; i < 400; ++i) w.append(makeRecord(i, 10));
  }
  const auto size = fs::file_size(path);
  for (unsigned seed = 1; seed <= 5; ++seed) {
    SCOPED_TRACE(seed);
    const std::string copy = tempPath("sparse_flips_" + std::to_string(seed) + ".h5");
    fs::copy_file(path, copy, fs::copy_options::overwrite_existing);
    std::uint64_t x = seed * 0x9E3779B97F4A7C15ull;
    for (std::uintmax_t k = 0; k < size / 1000; ++k) {
      x ^= x << 13, x ^= x >> 7, x ^= x << 17;  // xorshift: the same bytes on every run
      flipByte(copy, x % size);
    }
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      int code = 0;  // read without complaint
      try {
        sail::readStateHistory(copy);
      } catch (const std::exception&) {
        code = 3;
      }
      _exit(code);
    }
    int status = 0;
    ASSERT_EQ(waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFEXITED(status)) << "the reader crashed (signal " << WTERMSIG(status) << ")";
    EXPECT_EQ(WEXITSTATUS(status), 3) << "a damaged file was read without complaint";
  }
}

// A file written before the checksums (no filter, the earliest file format) still loads.
TEST(StateHistory, FilesWithoutChecksumsStillLoad) {
  const std::string path = tempPath("old_format.h5");
  const int modes = 2, rows = 5;
  {
    H5::H5File f(path, H5F_ACC_TRUNC);
    auto intAttr = [&](const char* n, int v) {
      f.createAttribute(n, H5::PredType::NATIVE_INT, H5::DataSpace(H5S_SCALAR))
          .write(H5::PredType::NATIVE_INT, &v);
    };
    auto strAttr = [&](const char* n, const std::string& v) {
      const H5::StrType t(H5::PredType::C_S1, std::max<size_t>(1, v.size()));
      f.createAttribute(n, t, H5::DataSpace(H5S_SCALAR)).write(t, v.c_str());
    };
    intAttr("schema_version", sail::kStateHistorySchemaVersion);
    strAttr("model_file", "models/paper sail.h5");
    intAttr("modes", modes);
    strAttr("controller", "attitude");
    strAttr("scenario", "paper_maneuver");
    auto dataset = [&](const char* n, int rank, hsize_t cols, const std::vector<double>& v) {
      const hsize_t dims[2] = {static_cast<hsize_t>(rows), cols};
      const hsize_t maxDims[2] = {H5S_UNLIMITED, H5S_UNLIMITED};
      const hsize_t chunk[2] = {64, cols};
      H5::DSetCreatPropList p;
      p.setChunk(rank, chunk);
      f.createDataSet(n, H5::PredType::NATIVE_DOUBLE, H5::DataSpace(rank, dims, maxDims), p)
          .write(v.data(), H5::PredType::NATIVE_DOUBLE);
    };
    std::vector<double> t, q, u, eta, etaDot, alpha;
    for (int i = 0; i < rows; ++i) {
      const sail::StateRecord r = makeRecord(i, modes);
      t.push_back(r.time);
      q.insert(q.end(), r.q.data(), r.q.data() + 7);
      u.insert(u.end(), r.u.data(), r.u.data() + 6);
      eta.insert(eta.end(), r.eta.data(), r.eta.data() + modes);
      etaDot.insert(etaDot.end(), r.etaDot.data(), r.etaDot.data() + modes);
      alpha.insert(alpha.end(), r.alpha.data(), r.alpha.data() + 8);
    }
    dataset("q", 2, 7, q);
    dataset("u", 2, 6, u);
    dataset("eta", 2, modes, eta);
    dataset("eta_dot", 2, modes, etaDot);
    dataset("alpha", 2, 8, alpha);
    dataset("time", 1, 1, t);
  }
  const sail::StateHistory h = sail::readStateHistory(path);
  ASSERT_EQ(h.numRows(), rows);
  for (int i = 0; i < rows; ++i) expectRowEqual(h.row(i), makeRecord(i, modes));
}

}  // namespace
