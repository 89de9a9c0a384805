#include "sail/common/choices.h"

#include <algorithm>

#include "sail/common/names.h"

namespace sail {

int editDistance(const std::string& a, const std::string& b) {
  std::vector<int> prev(b.size() + 1), cur(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) prev[j] = static_cast<int>(j);
  for (size_t i = 1; i <= a.size(); ++i) {
    cur[0] = static_cast<int>(i);
    for (size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] != b[j - 1])});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::optional<std::string> nearMiss(const std::string& given,
                                    const std::vector<std::string>& valid) {
  const int limit = std::max(2, static_cast<int>(given.size() / 3));
  std::optional<std::string> best;
  int bestD = limit + 1;
  for (const auto& v : valid) {
    const int d = editDistance(given, v);
    if (d < bestD) bestD = d, best = v;
  }
  return best;
}

std::string didYouMean(const std::string& given, const std::vector<std::string>& valid) {
  const auto near = nearMiss(given, valid);
  return near ? "; did you mean '" + *near + "'?" : "";
}

std::string joinNames(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

std::string notOneOf(const std::string& given, const std::vector<std::string>& valid) {
  return "'" + oneLine(given) + "' is not one of " + joinNames(valid) + didYouMean(given, valid);
}

}  // namespace sail
