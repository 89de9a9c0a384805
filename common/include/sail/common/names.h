#pragma once
/// \file names.h
/// Names that become folder names (a scenario's or a study's `name`), and text made safe for
/// one line of a message or a YAML comment.

#include <string>

namespace sail {

/// The rules a name must follow to be one folder name, as a phrase for error messages.
inline constexpr const char* kFolderNameRules =
    "a non-empty folder name without '/', not '.' or '..', without control characters (tab, "
    "carriage return, newline, ...) and at most 255 bytes";

/// Why \p name cannot be used as one folder name ("" when it can): empty, a '/', "." or "..",
/// a control character (byte < 0x20 or 0x7f; named with its 1-based position), more than 255
/// bytes (NAME_MAX).
std::string folderNameProblem(const std::string& name);

/// \p text with every control character written as an escape (\n, \r, \t, \xNN), so that it
/// stays on one line: for messages and for comments in generated YAML files (a newline in a
/// path or name must never start a new YAML line).
std::string oneLine(const std::string& text);

}  // namespace sail
