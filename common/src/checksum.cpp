#include "sail/common/checksum.h"

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>
#include <vector>

#include "sail/common/errors.h"

namespace sail {
namespace {

constexpr std::uint64_t kOffset = 14695981039346656037ull;
constexpr std::uint64_t kPrime = 1099511628211ull;

std::uint64_t update(std::uint64_t h, const unsigned char* p, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    h ^= p[i];
    h *= kPrime;
  }
  return h;
}

std::string format(std::uint64_t h) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "fnv1a64:%016llx", static_cast<unsigned long long>(h));
  return buf;
}

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};

}  // namespace

std::string fileChecksum(const std::string& path) {
  std::unique_ptr<std::FILE, FileCloser> f(std::fopen(path.c_str(), "rb"));
  if (!f) throw IoError(path + ": cannot open to compute its checksum: " + std::strerror(errno));
  std::vector<unsigned char> buf(1 << 16);
  std::uint64_t h = kOffset;
  std::size_t n = 0;
  while ((n = std::fread(buf.data(), 1, buf.size(), f.get())) > 0) h = update(h, buf.data(), n);
  if (std::ferror(f.get())) throw IoError(path + ": read error while computing its checksum");
  return format(h);
}

std::string bytesChecksum(const std::string& bytes) {
  return format(
      update(kOffset, reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size()));
}

}  // namespace sail
