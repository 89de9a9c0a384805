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

std::string inputMessage(const std::string& source, const std::string& entry,
                         const std::string& name, const std::string& value, const std::string& unit,
                         const std::string& why) {
  return source + ": " + entry + " '" + name + "'" + (value.empty() ? "" : " = " + value) +
         (unit.empty() ? "" : " [" + unit + "]") + ": " + why;
}

void checkRange(const std::string& source, const std::string& key, double v, const Range& r,
                const std::string& unit) {
  InputChecker(source).checkRange(key, v, r, unit);
}

void InputChecker::fail(const std::string& name, const std::string& why) const {
  throw InputError(inputMessage(source_, entry_, name, "", "", why));
}

void InputChecker::fail(const std::string& name, const std::string& value, const std::string& unit,
                        const std::string& why) const {
  throw InputError(inputMessage(source_, entry_, name, value, unit, why));
}

void InputChecker::checkRange(const std::string& name, double v, const Range& r,
                              const std::string& unit) const {
  if (!r.contains(v)) fail(name, formatNumber(v), unit, "out of the valid range " + r.str());
}

}  // namespace sail
