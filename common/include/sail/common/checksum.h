#pragma once
/// \file checksum.h
/// A content checksum of a file, to tell whether a file changed (not a cryptographic hash).

#include <string>

namespace sail {

/// "fnv1a64:<16 hex digits>": the 64-bit FNV-1a hash of the bytes of \p path. Throws IoError
/// (sail/common/errors.h) naming the file if it cannot be read.
std::string fileChecksum(const std::string& path);

/// The same hash of \p bytes.
std::string bytesChecksum(const std::string& bytes);

}  // namespace sail
