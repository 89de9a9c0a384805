// Tests of sail/render/state_history.h: round trip, crash safety, validation messages.
#include <H5Cpp.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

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

}  // namespace
