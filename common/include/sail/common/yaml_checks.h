#pragma once
/// \file yaml_checks.h
/// Checks on YAML text that yaml-cpp 0.7 does not make itself. Used by every YAML loader of the
/// project (the sail description of fem_export and the scenario files).

#include <string>

namespace sail {

/// Throws InputError (sail/common/errors.h) if any mapping in \p yaml_text has the same key twice:
/// "<source>: duplicate key 'membrane.divisions' at line 7 (first given at line 3)". yaml-cpp
/// keeps both entries and lookups silently return the first one. Lines are 1-based. Walks the
/// parser's event stream, so anchors and aliases are never expanded (linear in the text size).
/// Checks the first document only (the one YAML::Load reads). Text that is not valid YAML is
/// left to the caller's parser to report: this returns quietly.
void checkYamlDuplicateKeys(const std::string& yaml_text, const std::string& source);

/// A text of \p yaml_text's first document that depends on its content only: comments, layout,
/// block or flow style and quoting do not count; the order of the keys and every scalar's exact
/// text do. Text that is not valid YAML is returned unchanged. Used wherever a YAML file is
/// hashed to recognise it (the model cache key, a study's fingerprint), so that a comment (a
/// path written by a tool, say) never makes an identical description look new.
std::string canonicalYaml(const std::string& yaml_text);

}  // namespace sail
