#include "sail/common/names.h"

#include <cstdio>

namespace sail {
namespace {

bool isControl(char c) {
  const auto u = static_cast<unsigned char>(c);
  return u < 0x20 || u == 0x7f;
}

std::string escape(char c) {
  switch (c) {
    case '\n':
      return "\\n";
    case '\r':
      return "\\r";
    case '\t':
      return "\\t";
    default: {
      char b[8];
      std::snprintf(b, sizeof b, "\\x%02x", static_cast<unsigned>(static_cast<unsigned char>(c)));
      return b;
    }
  }
}

}  // namespace

std::string folderNameProblem(const std::string& name) {
  if (name.empty()) return "it is empty";
  if (name == "." || name == "..") return "'" + name + "' is not a folder of its own";
  for (std::size_t i = 0; i < name.size(); ++i) {
    if (name[i] == '/') return "it contains '/' (character " + std::to_string(i + 1) + ")";
    if (isControl(name[i]))
      return "character " + std::to_string(i + 1) + " is a control character (" + escape(name[i]) +
             ")";
  }
  if (name.size() > 255)
    return "it is " + std::to_string(name.size()) + " bytes long (at most 255)";
  return "";
}

std::string oneLine(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    if (isControl(c))
      out += escape(c);
    else
      out += c;
  }
  return out;
}

}  // namespace sail
