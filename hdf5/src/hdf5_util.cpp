#include "sail/hdf5/hdf5_util.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>

#include "sail/common/errors.h"

// HDF5's metadata checksum (lookup3), exported by libhdf5 though not in its public headers.
extern "C" std::uint32_t H5_checksum_metadata(const void* data, size_t len, std::uint32_t initval);

namespace sail::hdf5 {

H5::StrType fixedStringType(size_t bytes) {
  H5::StrType t(H5::PredType::C_S1, std::max<size_t>(bytes, 1));  // HDF5 needs size >= 1
  t.setStrpad(H5T_STR_NULLPAD);
  t.setCset(H5T_CSET_UTF8);
  return t;
}

void writeStringAttribute(H5::H5Object& obj, const std::string& name, const std::string& value) {
  const H5::StrType t = fixedStringType(value.size());
  H5::Attribute a = obj.createAttribute(name, t, H5::DataSpace(H5S_SCALAR));
  std::vector<char> buf(t.getSize(), '\0');
  std::copy(value.begin(), value.end(), buf.begin());
  a.write(t, buf.data());
}

std::string readStringAttribute(const H5::Attribute& a) {
  const H5::StrType t = a.getStrType();
  std::string s;
  a.read(t, s);
  // Fixed-length strings come back with their NUL padding.
  const auto nul = s.find('\0');
  if (nul != std::string::npos) s.resize(nul);
  return s;
}

namespace {
/// HDF5's own automatic handler (its stack printer), as found before our first capture.
H5E_auto2_t hdf5DefaultHandler() {
  static const H5E_auto2_t f = [] {
    H5E_auto2_t func = nullptr;
    void* data = nullptr;
    H5Eget_auto2(H5E_DEFAULT, &func, &data);
    return func;
  }();
  return f;
}
}  // namespace

ErrorCapture::ErrorCapture() {
  (void)hdf5DefaultHandler();
  H5Eget_auto2(H5E_DEFAULT, &old_func_, &old_data_);
  H5Eset_auto2(H5E_DEFAULT, &ErrorCapture::onError, this);
}

ErrorCapture::~ErrorCapture() {
  // Restores the handler found, except HDF5's own stack printer: that one stays off, because
  // HDF5 1.10 prints "infinite loop closing library" at exit after it rejected a file with a
  // bad checksum when printing is on, and our errors reach the user as exceptions anyway.
  const bool was_printer = old_func_ != nullptr && old_func_ == hdf5DefaultHandler();
  H5Eset_auto2(H5E_DEFAULT, was_printer ? nullptr : old_func_, was_printer ? nullptr : old_data_);
}

std::string ErrorCapture::detail(const H5::Exception& e) const {
  std::string s = e.getDetailMsg();
  if (!first_.empty()) s += " (HDF5: " + first_ + ")";
  return s;
}

herr_t ErrorCapture::onError(hid_t stack, void* self) {
  auto* c = static_cast<ErrorCapture*>(self);
  if (c->first_.empty()) H5Ewalk2(stack, H5E_WALK_UPWARD, &ErrorCapture::walk, c);
  return 0;
}

herr_t ErrorCapture::walk(unsigned n, const H5E_error2_t* err, void* self) {
  // Entry 0 of an upward walk is the innermost function, where the error was detected.
  if (n == 0 && err && err->desc) static_cast<ErrorCapture*>(self)->first_ = err->desc;
  return 0;
}

H5::FileAccPropList inMemoryAccess() {
  H5::FileAccPropList fapl;
  fapl.setLibverBounds(H5F_LIBVER_V18, H5F_LIBVER_LATEST);
  fapl.setCore(1 << 20, false);  // grow by 1 MiB, never write to disk by itself
  return fapl;
}

H5::FileAccPropList fileImageAccess(const void* data, size_t size) {
  H5::FileAccPropList fapl;
  fapl.setCore(1 << 20, false);
  if (H5Pset_file_image(fapl.getId(), const_cast<void*>(data), size) < 0)
    throw H5::PropListIException("H5Pset_file_image", "cannot set the file image");
  return fapl;
}

std::vector<char> fileImage(H5::H5File& file) {
  file.flush(H5F_SCOPE_GLOBAL);
  const ssize_t n = H5Fget_file_image(file.getId(), nullptr, 0);
  if (n < 0) throw H5::FileIException("H5Fget_file_image", "cannot get the file image size");
  std::vector<char> buf(static_cast<size_t>(n));
  if (H5Fget_file_image(file.getId(), buf.data(), buf.size()) != n)
    throw H5::FileIException("H5Fget_file_image", "cannot copy the file image");
  // HDF5 1.10 clears the superblock's "open for writing" status flags in the image but keeps
  // the checksum computed with them set, so the image of a version-2/3 superblock (the 1.8
  // format) fails to open ("incorrect metadata checksum"). Recompute it. Layout: signature
  // (8 bytes), version, size of offsets O, size of lengths, status flags, four addresses of O
  // bytes, then the Jenkins lookup3 checksum HDF5 uses for all metadata.
  const auto* u = reinterpret_cast<const unsigned char*>(buf.data());
  if (buf.size() >= 12 && (u[8] == 2 || u[8] == 3)) {
    const size_t covered = 12 + 4 * static_cast<size_t>(u[9]);
    if (buf.size() < covered + 4)
      throw H5::FileIException("fileImage", "file image shorter than its superblock");
    const std::uint32_t sum = H5_checksum_metadata(buf.data(), covered, 0);
    for (int i = 0; i < 4; ++i)  // stored little-endian
      buf[covered + static_cast<size_t>(i)] = static_cast<char>((sum >> (8 * i)) & 0xff);
  }
  return buf;
}

}  // namespace sail::hdf5
