#pragma once
// Internal to sail::fem: the UTC time stamp written into a model file's provenance.
#include <cstdlib>
#include <ctime>
#include <string>

namespace sail::detail {

/// Now, as "YYYY-MM-DDTHH:MM:SSZ" (UTC); the time SOURCE_DATE_EPOCH gives (seconds since
/// 1970, the reproducible-builds convention) when it is set, so that the same input exports to
/// the same bytes.
inline std::string utcNow() {
  std::time_t t = std::time(nullptr);
  if (const char* epoch = std::getenv("SOURCE_DATE_EPOCH")) {
    char* end = nullptr;
    const long long v = std::strtoll(epoch, &end, 10);
    if (end != epoch && *end == '\0' && v >= 0) t = static_cast<std::time_t>(v);
  }
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

}  // namespace sail::detail
