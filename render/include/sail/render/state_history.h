#pragma once
/// \file state_history.h
/// The state history file of a scenario run, `states.h5`: enough of the Simbody State at each
/// saved instant to rebuild and render the run later (sail_render --run). Writer and reader.
///
/// \par Schema (all datasets at the root, row-major as h5py shows them, T = rows written)
/// | dataset   | shape  | content                                                            |
/// |-----------|--------|--------------------------------------------------------------------|
/// | `time`    | T      | [s] simulation time                                                |
/// | `q`       | T x 7  | free-body Q in Simbody's Free order: quaternion (w, x, y, z) taking |
/// |           |        | B to I, then the CM position in I [m]                              |
/// | `u`       | T x 6  | free-body U in Simbody's Free order: angular velocity of B in I,    |
/// |           |        | expressed in I [rad/s], then the CM velocity in I [m/s]             |
/// | `eta`     | T x N  | [m kg^1/2] modal coordinates                                       |
/// | `eta_dot` | T x N  | [m kg^1/2 / s] modal rates                                         |
/// | `alpha`   | T x 8  | [rad] vane angles (a1_v1, a2_v1, ..., a1_v4, a2_v4)                |
///
/// Root attributes: `model_file` (string, path of the modal model .h5 as given to the run),
/// `model_checksum` (string, "fnv1a64:<hex>" of that file's bytes, empty if unknown; absent in
/// older files), `modes` (int, N), `controller` (string), `scenario` (string),
/// `schema_version` (int). Strings are fixed-length UTF-8 (older files: variable-length, read
/// as well).
///
/// \par Crash safety
/// Datasets are chunked and extendible along rows. The writer buffers rows and writes them
/// in batches followed by an HDF5 flush, `time` last in each batch: `time` is the commit
/// record, and the reader takes its length as the number of complete rows (other datasets may
/// hold a few more rows from a batch interrupted by a crash; they are ignored). A run that
/// dies therefore keeps every batch flushed before it died.

#include <Eigen/Core>
#include <memory>
#include <string>

namespace sail {

/// Schema version written to and required from state history files.
inline constexpr int kStateHistorySchemaVersion = 1;

/// Run description stored in the root attributes.
struct StateHistoryInfo {
  std::string modelFile;   ///< modal model file (.h5) the run used, as given
  int modes = 0;           ///< [-] number of modal coordinates N (>= 0)
  std::string controller;  ///< controller name, e.g. "attitude"
  std::string scenario;    ///< scenario name
  /// fileChecksum() (sail/common/checksum.h) of the model file when the run started; empty:
  /// unknown. The writer computes it from modelFile when left empty and the file is readable;
  /// readers of the run (sail_render) refuse a model file whose checksum differs.
  std::string modelChecksum;
};

/// One saved instant.
struct StateRecord {
  double time = 0;                    ///< [s]
  Eigen::Matrix<double, 7, 1> q;      ///< free-body Q (w, x, y, z, px, py, pz)
  Eigen::Matrix<double, 6, 1> u;      ///< free-body U (w_I [rad/s], v_I [m/s])
  Eigen::VectorXd eta;                ///< (N) modal coordinates
  Eigen::VectorXd etaDot;             ///< (N) modal rates
  Eigen::Matrix<double, 8, 1> alpha;  ///< [rad] vane angles
  StateRecord() {
    q << 1, 0, 0, 0, 0, 0, 0;
    u.setZero();
    alpha.setZero();
  }
};

/// Appends StateRecords row by row to a new `states.h5` (an existing file is replaced).
/// Not copyable; movable. The destructor flushes and closes (errors there are swallowed:
/// call close() to see them).
class StateHistoryWriter {
 public:
  /// Creates \p path. \p rowsPerFlush (>= 1) rows are buffered between writes+flushes.
  /// Throws sail::InputError for bad \p info or \p rowsPerFlush, sail::IoError
  /// naming the file if it cannot be created.
  StateHistoryWriter(const std::string& path, const StateHistoryInfo& info, int rowsPerFlush = 16);
  ~StateHistoryWriter();
  StateHistoryWriter(StateHistoryWriter&&) noexcept;
  StateHistoryWriter& operator=(StateHistoryWriter&&) noexcept;
  StateHistoryWriter(const StateHistoryWriter&) = delete;
  StateHistoryWriter& operator=(const StateHistoryWriter&) = delete;

  /// Buffers one row; writes and flushes the batch when it is full. Throws
  /// sail::InputError if eta/etaDot do not have N entries or a value is not finite,
  /// std::logic_error after close().
  void append(const StateRecord& record);
  /// Writes the buffered rows and flushes the file.
  void flush();
  /// flush() then closes the file. Further append() calls throw.
  void close();

  /// Rows appended so far (buffered or written).
  int numRows() const;
  const std::string& path() const;

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

/// A whole state history in memory.
struct StateHistory {
  std::string path;  ///< file it was read from
  StateHistoryInfo info;
  Eigen::VectorXd time;                                                           ///< [s] (T)
  Eigen::Matrix<double, Eigen::Dynamic, 7, Eigen::RowMajor> q;                    ///< (T x 7)
  Eigen::Matrix<double, Eigen::Dynamic, 6, Eigen::RowMajor> u;                    ///< (T x 6)
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> eta;     ///< (T x N)
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> etaDot;  ///< (T x N)
  Eigen::Matrix<double, Eigen::Dynamic, 8, Eigen::RowMajor> alpha;                ///< [rad] (T x 8)

  int numRows() const { return static_cast<int>(time.size()); }
  /// Row \p i as a record (0 <= i < numRows(), else std::out_of_range).
  StateRecord row(int i) const;
};

/// Reads and validates a state history file: schema version, attribute presence, dataset
/// ranks and column counts (q 7, u 6, alpha 8, eta and eta_dot N = `modes`), at least as many
/// rows in every dataset as in `time`, finite values, non-decreasing time. Throws
/// sail::IoError (file missing or not HDF5) or sail::InputError (content), both
/// naming the file and, for content, the dataset or attribute.
StateHistory readStateHistory(const std::string& path);

}  // namespace sail
