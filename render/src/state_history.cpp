#include "sail/render/state_history.h"

#include <H5Cpp.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <utility>
#include <vector>

#include "sail/common/checksum.h"
#include "sail/common/errors.h"
#include "sail/hdf5/hdf5_util.h"

namespace sail {
namespace {

struct Column {
  const char* name;
  int rank;      ///< 1 for time, 2 for the others
  hsize_t cols;  ///< columns of a rank-2 dataset (may be 0 when N = 0)
};

std::string describe(const std::string& file, const std::string& what) {
  return file + ": " + what;
}

void writeStringAttribute(H5::H5File& file, const char* name, const std::string& value) {
  hdf5::writeStringAttribute(file, name, value);  // fixed-length: see hdf5_util.h
}

void writeIntAttribute(H5::H5File& file, const char* name, int value) {
  H5::Attribute a = file.createAttribute(name, H5::PredType::NATIVE_INT, H5::DataSpace(H5S_SCALAR));
  a.write(H5::PredType::NATIVE_INT, &value);
}

}  // namespace

// ------------------------------------------------------------------------------------------
// Writer
// ------------------------------------------------------------------------------------------

class StateHistoryWriter::Impl {
 public:
  Impl(const std::string& path, const StateHistoryInfo& info, int rowsPerFlush)
      : path_(path), info_(info), rowsPerFlush_(rowsPerFlush) {
    if (info.modes < 0)
      throw sail::InputError("StateHistoryWriter: modes = " + std::to_string(info.modes) +
                             " must be >= 0");
    if (rowsPerFlush < 1)
      throw sail::InputError("StateHistoryWriter: rowsPerFlush = " + std::to_string(rowsPerFlush) +
                             " must be >= 1");
    if (info_.modelChecksum.empty() && !info_.modelFile.empty()) {
      std::error_code ec;
      if (std::filesystem::is_regular_file(info_.modelFile, ec))
        info_.modelChecksum = fileChecksum(info_.modelFile);
    }
    const hdf5::ErrorCapture errors;
    try {
      // The 1.8 file format: checksums on the superblock and the object headers (the default,
      // earliest format has none), readable by HDF5 >= 1.8 and h5py; the datasets' chunks
      // carry Fletcher-32 checksums (createDataset). A damaged file fails to read instead of
      // being rendered.
      H5::FileAccPropList fapl;
      fapl.setLibverBounds(H5F_LIBVER_V18, H5F_LIBVER_V18);
      file_ = H5::H5File(path, H5F_ACC_TRUNC, H5::FileCreatPropList::DEFAULT, fapl);
    } catch (const H5::Exception& e) {
      throw IoError(describe(path, "cannot create state history file (" + errors.detail(e) + ")"));
    }
    try {
      writeIntAttribute(file_, "schema_version", kStateHistorySchemaVersion);
      writeStringAttribute(file_, "model_file", info.modelFile);
      writeStringAttribute(file_, "model_checksum", info_.modelChecksum);
      writeIntAttribute(file_, "modes", info.modes);
      writeStringAttribute(file_, "controller", info.controller);
      writeStringAttribute(file_, "scenario", info.scenario);
      const hsize_t n = static_cast<hsize_t>(info.modes);
      // time last: it is the commit record of each batch (see the header).
      columns_ = {{{"q", 2, 7},
                   {"u", 2, 6},
                   {"eta", 2, n},
                   {"eta_dot", 2, n},
                   {"alpha", 2, 8},
                   {"time", 1, 1}}};
      for (const Column& c : columns_) createDataset(c);
      file_.flush(H5F_SCOPE_GLOBAL);
    } catch (const H5::Exception& e) {
      throw IoError(describe(path, "cannot write state history header (" + errors.detail(e) + ")"));
    }
    buffers_.resize(columns_.size());
  }

  void append(const StateRecord& r) {
    if (closed_) throw std::logic_error(describe(path_, "append() after close()"));
    const auto n = static_cast<Eigen::Index>(info_.modes);
    if (r.eta.size() != n || r.etaDot.size() != n)
      throw sail::InputError(describe(
          path_, "row " + std::to_string(rows_) + ": eta has " + std::to_string(r.eta.size()) +
                     " and eta_dot " + std::to_string(r.etaDot.size()) +
                     " entries, expected modes = " + std::to_string(n)));
    const bool finite = std::isfinite(r.time) && r.q.allFinite() && r.u.allFinite() &&
                        r.eta.allFinite() && r.etaDot.allFinite() && r.alpha.allFinite();
    if (!finite)
      throw sail::InputError(describe(path_, "row " + std::to_string(rows_) +
                                                 " at t = " + formatNumber(r.time) +
                                                 " s has a non-finite value"));
    auto put = [](std::vector<double>& b, const double* p, Eigen::Index k) {
      b.insert(b.end(), p, p + k);
    };
    put(buffers_[0], r.q.data(), 7);
    put(buffers_[1], r.u.data(), 6);
    put(buffers_[2], r.eta.data(), n);
    put(buffers_[3], r.etaDot.data(), n);
    put(buffers_[4], r.alpha.data(), 8);
    put(buffers_[5], &r.time, 1);
    lastTime_ = r.time;
    ++rows_;
    if (rows_ - rowsOnDisk_ >= rowsPerFlush_) flush();
  }

  void flush() {
    if (closed_) return;
    const hsize_t newRows = static_cast<hsize_t>(rows_ - rowsOnDisk_);
    const hdf5::ErrorCapture errors;
    try {
      if (newRows > 0) {
        for (std::size_t k = 0; k < columns_.size(); ++k) {
          writeRows(columns_[k], buffers_[k], newRows);
          buffers_[k].clear();
        }
        rowsOnDisk_ = rows_;
      }
      file_.flush(H5F_SCOPE_GLOBAL);
    } catch (const H5::Exception& e) {
      throw IoError(describe(path_, "write failed (" + errors.detail(e) + ")"));
    }
  }

  void close() {
    if (closed_) return;
    flush();
    const hdf5::ErrorCapture errors;
    try {
      file_.close();
    } catch (const H5::Exception& e) {
      closed_ = true;
      throw IoError(describe(path_, "close failed (" + errors.detail(e) + ")"));
    }
    closed_ = true;
    verifyOnDisk();
  }

  int rows_ = 0;
  double lastTime_ = 0;  // [s] time of the last appended row
  std::string path_;

 private:
  // Reads the 'time' column back: HDF5 does not report every failed write (a full disk
  // left zero-filled rows behind with every call returning success), so a file is trusted only
  // if it holds every row appended, ending at the last time appended, never decreasing.
  void verifyOnDisk() const {
    const hdf5::ErrorCapture errors;
    std::vector<double> t;
    try {
      H5::H5File f(path_, H5F_ACC_RDONLY);
      H5::DataSet ds = f.openDataSet("time");
      hsize_t dims[2] = {0, 0};
      ds.getSpace().getSimpleExtentDims(dims);
      t.resize(static_cast<std::size_t>(dims[0]));
      if (!t.empty()) ds.read(t.data(), H5::PredType::NATIVE_DOUBLE);
    } catch (const H5::Exception& e) {
      throw IoError(describe(path_, "cannot read back what was written (" + errors.detail(e) +
                                        "); the disk may be full"));
    }
    bool ok = static_cast<int>(t.size()) == rows_ && (t.empty() || t.back() == lastTime_);
    for (std::size_t i = 1; ok && i < t.size(); ++i) ok = t[i] >= t[i - 1];
    if (!ok)
      throw IoError(describe(path_, "read back incomplete: " + std::to_string(t.size()) +
                                        " rows on disk for " + std::to_string(rows_) +
                                        " written, times not the ones written (the disk may be "
                                        "full); the file cannot be trusted"));
  }

  void createDataset(const Column& c) {
    const std::array<hsize_t, 2> dims{0, c.cols};
    const std::array<hsize_t, 2> maxDims{H5S_UNLIMITED, H5S_UNLIMITED};
    const std::array<hsize_t, 2> chunk{64, c.cols == 0 ? 1 : c.cols};
    H5::DataSpace space(c.rank, dims.data(), maxDims.data());
    H5::DSetCreatPropList props;
    props.setChunk(c.rank, chunk.data());
    props.setFletcher32();  // every chunk checksummed: readers detect a changed byte
    file_.createDataSet(c.name, H5::PredType::NATIVE_DOUBLE, space, props);
  }

  void writeRows(const Column& c, const std::vector<double>& buf, hsize_t newRows) {
    H5::DataSet ds = file_.openDataSet(c.name);
    const hsize_t start = static_cast<hsize_t>(rowsOnDisk_);
    const std::array<hsize_t, 2> size{start + newRows, c.cols};
    ds.extend(size.data());
    if (buf.empty()) return;  // N = 0 columns: shape extended, nothing to write
    H5::DataSpace fileSpace = ds.getSpace();
    const std::array<hsize_t, 2> offset{start, 0};
    const std::array<hsize_t, 2> count{newRows, c.cols};
    fileSpace.selectHyperslab(H5S_SELECT_SET, count.data(), offset.data());
    H5::DataSpace memSpace(c.rank, count.data());
    ds.write(buf.data(), H5::PredType::NATIVE_DOUBLE, memSpace, fileSpace);
  }

  StateHistoryInfo info_;
  int rowsPerFlush_;
  H5::H5File file_;
  std::array<Column, 6> columns_{};
  std::vector<std::vector<double>> buffers_;
  int rowsOnDisk_ = 0;
  bool closed_ = false;
};

StateHistoryWriter::StateHistoryWriter(const std::string& path, const StateHistoryInfo& info,
                                       int rowsPerFlush)
    : impl_(std::make_unique<Impl>(path, info, rowsPerFlush)) {}

StateHistoryWriter::~StateHistoryWriter() {
  if (!impl_) return;
  try {
    impl_->close();
  } catch (...) {
    // A destructor must not throw; close() reports the same error to callers who ask.
  }
}

StateHistoryWriter::StateHistoryWriter(StateHistoryWriter&&) noexcept = default;
StateHistoryWriter& StateHistoryWriter::operator=(StateHistoryWriter&&) noexcept = default;

void StateHistoryWriter::append(const StateRecord& record) { impl_->append(record); }
void StateHistoryWriter::flush() { impl_->flush(); }
void StateHistoryWriter::close() { impl_->close(); }
int StateHistoryWriter::numRows() const { return impl_->rows_; }
const std::string& StateHistoryWriter::path() const { return impl_->path_; }

// ------------------------------------------------------------------------------------------
// Reader
// ------------------------------------------------------------------------------------------

namespace {

class Reader {
 public:
  explicit Reader(const std::string& path) : path_(path) {
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) throw IoError(describe(path, "cannot open state history file"));
    std::fclose(f);
    try {
      file_ = H5::H5File(path, H5F_ACC_RDONLY);
    } catch (const H5::Exception& e) {
      throw IoError(
          describe(path, "not a readable HDF5 file (truncated or corrupt?): " + errors_.detail(e)));
    }
  }

  bool hasAttribute(const char* name) { return file_.attrExists(name); }

  int intAttribute(const char* name) {
    int v = 0;
    try {
      if (!file_.attrExists(name)) attribute.fail(name, "missing");
      H5::Attribute a = file_.openAttribute(name);
      if (a.getTypeClass() != H5T_INTEGER) attribute.fail(name, "not an integer");
      a.read(H5::PredType::NATIVE_INT, &v);
    } catch (const H5::Exception& e) {
      attribute.fail(name, errors_.detail(e));
    }
    return v;
  }

  std::string stringAttribute(const char* name) {
    try {
      if (!file_.attrExists(name)) attribute.fail(name, "missing");
      H5::Attribute a = file_.openAttribute(name);
      if (a.getTypeClass() != H5T_STRING) attribute.fail(name, "not a string");
      return hdf5::readStringAttribute(a);
    } catch (const H5::Exception& e) {
      attribute.fail(name, errors_.detail(e));
    }
    return {};
  }

  /// Reads dataset \p name as rows x cols (cols 0: rank 1). With keepRows >= 0 the dataset
  /// must have at least that many rows and exactly keepRows are returned.
  std::vector<double> dataset(const char* name, hsize_t cols, hsize_t* rowsOut, long keepRows) {
    try {
      if (!file_.nameExists(name)) data.fail(name, "missing");
      H5::DataSet ds = file_.openDataSet(name);
      H5::DataSpace space = ds.getSpace();
      const int rank = space.getSimpleExtentNdims();
      const int wantRank = cols == 0 ? 1 : 2;
      if (rank != wantRank)
        data.fail(name,
                  "has rank " + std::to_string(rank) + ", expected " + std::to_string(wantRank));
      std::array<hsize_t, 2> dims{0, 0};
      space.getSimpleExtentDims(dims.data());
      if (wantRank == 2 && dims[1] != cols)
        data.fail(name,
                  "has " + std::to_string(dims[1]) + " columns, expected " + std::to_string(cols));
      hsize_t rows = dims[0];
      if (keepRows >= 0) {
        if (rows < static_cast<hsize_t>(keepRows))
          data.fail(name, "has " + std::to_string(rows) + " rows, fewer than 'time' (" +
                              std::to_string(keepRows) + ")");
        rows = static_cast<hsize_t>(keepRows);
      }
      *rowsOut = rows;
      const hsize_t width = cols == 0 ? 1 : cols;
      std::vector<double> out(rows * width);
      if (out.empty()) return out;
      const std::array<hsize_t, 2> offset{0, 0};
      const std::array<hsize_t, 2> count{rows, cols};
      space.selectHyperslab(H5S_SELECT_SET, count.data(), offset.data());
      H5::DataSpace mem(wantRank, count.data());
      try {
        ds.read(out.data(), H5::PredType::NATIVE_DOUBLE, mem, space);
      } catch (const H5::Exception& e) {
        const std::string why = errors_.detail(e);
        if (why.find("checksum") != std::string::npos)
          throw IoError(describe(path_, std::string("dataset '") + name +
                                            "': checksum mismatch, the data on disk is damaged (" +
                                            why + "); run the scenario again to rewrite it"));
        throw;
      }
      for (std::size_t i = 0; i < out.size(); ++i)
        if (!std::isfinite(out[i]))
          data.fail(name, "has a non-finite value at flat index " + std::to_string(i));
      return out;
    } catch (const H5::Exception& e) {
      data.fail(name, "cannot read (" + errors_.detail(e) + ")");
    }
    return {};
  }

 private:
  hdf5::ErrorCapture errors_;  // first member: captures from the open in the constructor on
  std::string path_;
  H5::H5File file_;

 public:
  /// The reports on attributes and datasets (InputChecker's format); after path_, which they
  /// are made from.
  const InputChecker attribute{path_, "attribute"};
  const InputChecker data{path_, "dataset"};
};

template <typename M>
void fill(M& m, const std::vector<double>& v, Eigen::Index rows, Eigen::Index cols) {
  m.resize(rows, cols);
  for (Eigen::Index i = 0; i < rows * cols; ++i) m.data()[i] = v[static_cast<std::size_t>(i)];
}

}  // namespace

StateHistory readStateHistory(const std::string& path) {
  Reader r(path);
  const int version = r.intAttribute("schema_version");
  if (version != kStateHistorySchemaVersion)
    r.attribute.fail("schema_version", std::to_string(version), "",
                     "unsupported version, expected " + std::to_string(kStateHistorySchemaVersion));
  StateHistory h;
  h.path = path;
  h.info.modes = r.intAttribute("modes");
  if (h.info.modes < 0) r.attribute.fail("modes", std::to_string(h.info.modes), "", "must be >= 0");
  h.info.modelFile = r.stringAttribute("model_file");
  h.info.controller = r.stringAttribute("controller");
  h.info.scenario = r.stringAttribute("scenario");
  if (r.hasAttribute("model_checksum")) h.info.modelChecksum = r.stringAttribute("model_checksum");

  hsize_t rows = 0;
  std::vector<double> t = r.dataset("time", 0, &rows, -1);
  const long T = static_cast<long>(rows);
  h.time = Eigen::Map<const Eigen::VectorXd>(t.data(), T);
  for (long i = 1; i < T; ++i)
    if (h.time[i] < h.time[i - 1])
      r.data.fail("time", "decreases at row " + std::to_string(i) + " (" +
                              formatNumber(h.time[i - 1]) + " -> " + formatNumber(h.time[i]) +
                              " s)");
  const hsize_t n = static_cast<hsize_t>(h.info.modes);
  fill(h.q, r.dataset("q", 7, &rows, T), T, 7);
  fill(h.u, r.dataset("u", 6, &rows, T), T, 6);
  fill(h.alpha, r.dataset("alpha", 8, &rows, T), T, 8);
  if (n > 0) {
    fill(h.eta, r.dataset("eta", n, &rows, T), T, h.info.modes);
    fill(h.etaDot, r.dataset("eta_dot", n, &rows, T), T, h.info.modes);
  } else {
    h.eta.resize(T, 0);
    h.etaDot.resize(T, 0);
  }
  for (long i = 0; i < T; ++i) {
    const double qn = h.q.row(i).head<4>().norm();
    if (std::abs(qn - 1.0) > 1e-6)
      r.data.fail("q", "row " + std::to_string(i) + ": quaternion norm " + formatNumber(qn) +
                           ", expected 1 within 1e-6");
  }
  return h;
}

StateRecord StateHistory::row(int i) const {
  if (i < 0 || i >= numRows())
    throw std::out_of_range(path + ": row " + std::to_string(i) + " outside [0, " +
                            std::to_string(numRows()) + ")");
  StateRecord r;
  r.time = time[i];
  r.q = q.row(i).transpose();
  r.u = u.row(i).transpose();
  r.eta = eta.row(i).transpose();
  r.etaDot = etaDot.row(i).transpose();
  r.alpha = alpha.row(i).transpose();
  return r;
}

}  // namespace sail
