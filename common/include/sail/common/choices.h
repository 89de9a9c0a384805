#pragma once
/// \file choices.h
/// Every choice of the project (an integrator, a camera mode, a run status, ...) is an enum,
/// parsed once at the edge (a YAML key, a command-line option, a JSON field) through a
/// ChoiceTable: one table of names per enum, one message for a name that is not in it, with a
/// "did you mean 'X'?" for a near miss (edit distance).

#include <initializer_list>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "sail/common/errors.h"

namespace sail {

/// Levenshtein distance (insertions, deletions and substitutions of single bytes).
int editDistance(const std::string& a, const std::string& b);

/// The name in \p valid nearest to \p given by edit distance, if it is a near miss: at most
/// max(2, given.size() / 3) edits away (the first of equally near ones); otherwise nullopt.
std::optional<std::string> nearMiss(const std::string& given,
                                    const std::vector<std::string>& valid);

/// "; did you mean 'X'?" for a near miss (nearMiss), "" otherwise.
std::string didYouMean(const std::string& given, const std::vector<std::string>& valid);

/// "a, b, c".
std::string joinNames(const std::vector<std::string>& names);

/// The message for a name that is not a valid choice:
/// "'x' is not one of a, b, c; did you mean 'b'?" (without the hint when nothing is near).
std::string notOneOf(const std::string& given, const std::vector<std::string>& valid);

/// The names of an enum's values, in the order the documentation lists them.
template <class E>
class ChoiceTable {
 public:
  ChoiceTable(std::initializer_list<std::pair<E, std::string>> entries) : entries_(entries) {
    for (const auto& e : entries_) names_.push_back(e.second);
  }

  /// The name of \p value; throws std::logic_error for a value without a name (a bug).
  const std::string& name(E value) const {
    for (const auto& e : entries_)
      if (e.first == value) return e.second;
    throw std::logic_error("ChoiceTable: a value without a name");
  }

  /// The value named \p given, or nullopt.
  std::optional<E> find(const std::string& given) const {
    for (const auto& e : entries_)
      if (e.second == given) return e.first;
    return std::nullopt;
  }

  /// The value named \p given; otherwise throws InputError "<what>: " + notOneOf(...), e.g.
  /// "scenario.yaml: key 'frames.camera': 'chace' is not one of chase, track, fixed, body; did
  /// you mean 'chase'?" for \p what = "scenario.yaml: key 'frames.camera'".
  E parse(const std::string& given, const std::string& what) const {
    if (const auto v = find(given)) return *v;
    throw InputError(what + ": " + notOneOf(given, names_));
  }

  /// All names, in table order.
  const std::vector<std::string>& names() const { return names_; }

 private:
  std::vector<std::pair<E, std::string>> entries_;
  std::vector<std::string> names_;
};

}  // namespace sail
