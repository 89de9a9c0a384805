#include "sail/common/errors.h"

#include <cmath>
#include <cstdio>

namespace sail {

std::string formatNumber(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

bool Range::contains(double v) const {
  if (!std::isfinite(v)) return false;
  const bool lo_ok = lo_open ? v > lo : v >= lo;
  const bool hi_ok = hi_open ? v < hi : v <= hi;
  return lo_ok && hi_ok;
}

std::string Range::str() const {
  return std::string(lo_open ? "(" : "[") + formatNumber(lo) + ", " + formatNumber(hi) +
         (hi_open ? ")" : "]");
}

void checkRange(const std::string& source, const std::string& key, double v, const Range& r,
                const std::string& unit) {
  if (r.contains(v)) return;
  throw InputError(source + ": key '" + key + "' = " + formatNumber(v) +
                   (unit.empty() ? "" : " [" + unit + "]") + ": out of the valid range " + r.str());
}

}  // namespace sail
