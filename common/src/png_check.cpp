#include "sail/common/png_check.h"

#include <array>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <vector>

namespace sail {
namespace {

std::uint32_t crc32(const unsigned char* p, std::size_t n, std::uint32_t crc = 0) {
  static const std::array<std::uint32_t, 256> table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  crc = ~crc;
  for (std::size_t i = 0; i < n; ++i) crc = table[(crc ^ p[i]) & 0xFF] ^ (crc >> 8);
  return ~crc;
}

std::uint32_t be32(const unsigned char* p) {
  return (std::uint32_t(p[0]) << 24) | (std::uint32_t(p[1]) << 16) | (std::uint32_t(p[2]) << 8) |
         std::uint32_t(p[3]);
}

}  // namespace

std::string checkPngFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::string("cannot open: ") + std::strerror(errno);
  const std::vector<unsigned char> b((std::istreambuf_iterator<char>(in)),
                                     std::istreambuf_iterator<char>());
  if (in.bad()) return "read error";
  static const unsigned char kSig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  if (b.size() < 8 || std::memcmp(b.data(), kSig, 8) != 0)
    return b.empty() ? "empty file (0 bytes)" : "not a PNG file (no PNG signature)";
  std::size_t at = 8;
  bool first = true;
  while (at < b.size()) {
    if (b.size() - at < 12)
      return "truncated: " + std::to_string(b.size() - at) +
             " bytes after the last whole chunk at byte " + std::to_string(at) + " (" +
             std::to_string(b.size()) + " bytes in all), no IEND chunk";
    const std::uint32_t len = be32(&b[at]);
    const std::string type(reinterpret_cast<const char*>(&b[at + 4]), 4);
    if (len > 0x7FFFFFFFu || b.size() - at - 12 < len)
      return "truncated in chunk '" + type + "' at byte " + std::to_string(at) + " (" +
             std::to_string(b.size()) + " bytes in all), no IEND chunk";
    if (first && type != "IHDR") return "first chunk is '" + type + "', expected 'IHDR'";
    first = false;
    const std::uint32_t want = be32(&b[at + 8 + len]);
    if (crc32(&b[at + 4], 4 + std::size_t(len)) != want)
      return "CRC mismatch in chunk '" + type + "' at byte " + std::to_string(at);
    at += 12 + std::size_t(len);
    if (type == "IEND") {
      if (at != b.size()) return std::to_string(b.size() - at) + " bytes after the IEND chunk";
      return "";
    }
  }
  return "no IEND chunk (" + std::to_string(b.size()) + " bytes)";
}

}  // namespace sail
