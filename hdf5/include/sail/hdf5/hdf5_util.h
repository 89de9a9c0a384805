#pragma once
/// \file hdf5_util.h
/// HDF5 helpers shared by the model file (modal_model_io.cpp) and the state history
/// (render/src/state_history.cpp), library sail::hdf5_util, with the lessons of both applied
/// once:
///
/// - Strings are fixed-length, NUL-padded UTF-8 (fixedStringType). Variable-length strings
///   live in HDF5's global heap, which has no checksum (a damaged heap crashed HDF5 1.10 in
///   our corruption tests); fixed-length ones are ordinary, checksummed raw data.
/// - Errors are captured per call (ErrorCapture, a scope) instead of H5::Exception::dontPrint()
///   at random places: our exceptions carry HDF5's innermost reason and no HDF5 stack dump
///   reaches the user.
/// - Whole files (the model) are built in memory with the core driver and written to disk by
///   sail::writeFileAtomically (sail/common/files.h): HDF5 never sees a disk error. HDF5 1.10
///   crashes (SIGSEGV in H5F__close) closing a file after a failed write on a full disk; this way a
///   full disk is an ordinary write(2) error, the temporary is removed and nothing is published.
///
/// HDF5's error state is per process in Debian's serial (not thread-safe) build: like every
/// HDF5 call, these must not run concurrently in two threads.
#include <H5Cpp.h>

#include <string>
#include <vector>

namespace sail::hdf5 {

/// A fixed-length, NUL-padded UTF-8 string type of \p bytes bytes (at least 1).
H5::StrType fixedStringType(size_t bytes);

/// Writes \p value as a scalar fixed-length string attribute \p name of \p obj.
void writeStringAttribute(H5::H5Object& obj, const std::string& name, const std::string& value);

/// Reads a string attribute (fixed- or variable-length, as other tools may write either).
std::string readStringAttribute(const H5::Attribute& a);

/// While alive, the innermost message of the first failing HDF5 call is kept, so that our
/// exception can say why (e.g. "truncated file: eof = ..."). When it ends, restores a handler
/// the program installed; HDF5's default stack printer is not restored (see the .cpp: HDF5
/// 1.10 would print "infinite loop closing library" at exit after a bad checksum).
class ErrorCapture {
 public:
  ErrorCapture();
  ~ErrorCapture();
  ErrorCapture(const ErrorCapture&) = delete;
  ErrorCapture& operator=(const ErrorCapture&) = delete;

  /// Forgets earlier failures (those that were expected and handled).
  void reset() { first_.clear(); }
  /// The HDF5 library's own reason for the first failure, empty if none.
  const std::string& reason() const { return first_; }
  /// The C++ API's message plus the HDF5 library's own reason, when there is one.
  std::string detail(const H5::Exception& e) const;

 private:
  static herr_t onError(hid_t stack, void* self);
  static herr_t walk(unsigned n, const H5E_error2_t* err, void* self);
  H5E_auto2_t old_func_ = nullptr;
  void* old_data_ = nullptr;
  std::string first_;
};

/// File access for a file that lives in memory only (core driver without backing store),
/// in the 1.8 file format (checksums on all metadata).
H5::FileAccPropList inMemoryAccess();

/// File access that opens \p size bytes at \p data as a read-only file image in memory.
/// The bytes must outlive the file.
H5::FileAccPropList fileImageAccess(const void* data, size_t size);

/// The bytes of an open in-memory file (flushed first).
std::vector<char> fileImage(H5::H5File& file);

}  // namespace sail::hdf5
