#pragma once
// Internal to sail::fem: the UTC time stamp written into a model file's provenance.
#include <ctime>
#include <string>

namespace sail::detail {

/// Now, as "YYYY-MM-DDTHH:MM:SSZ" (UTC).
inline std::string utcNow() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

}  // namespace sail::detail
