#include "sail/common/yaml_checks.h"

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/exceptions.h>
#include <yaml-cpp/mark.h>
#include <yaml-cpp/parser.h>
#include <yaml-cpp/yaml.h>

#include <map>
#include <sstream>
#include <vector>

#include "sail/common/errors.h"

namespace sail {
namespace {

/// Follows the event stream with a stack of open containers. In a mapping, events alternate
/// key, value; a scalar key is remembered with its line and compared with the earlier ones.
class DuplicateKeyFinder : public YAML::EventHandler {
 public:
  explicit DuplicateKeyFinder(std::string source) : source_(std::move(source)) {}

  void OnDocumentStart(const YAML::Mark&) override { stack_.clear(); }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& m, YAML::anchor_t) override { leaf(m, "~", true); }
  void OnAlias(const YAML::Mark& m, YAML::anchor_t) override { leaf(m, "", false); }
  void OnScalar(const YAML::Mark& m, const std::string&, YAML::anchor_t,
                const std::string& value) override {
    leaf(m, value, true);
  }
  void OnSequenceStart(const YAML::Mark& m, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {
    open(m, false);
  }
  void OnSequenceEnd() override { close(); }
  void OnMapStart(const YAML::Mark& m, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {
    open(m, true);
  }
  void OnMapEnd() override { close(); }

 private:
  struct Frame {
    bool is_map = false;
    bool expect_key = true;                // maps: the next event is a key
    std::string name;                      // the key (or [index]) this container sits under
    std::map<std::string, int> key_lines;  // maps: key -> 1-based line of its first use
    std::string last_key;                  // maps: the key whose value comes next
    int items = 0;                         // sequences: items seen
  };

  std::string path(const std::string& leaf) const {
    std::string p;
    for (const Frame& f : stack_)
      if (!f.name.empty()) p += (p.empty() || f.name[0] == '[' ? "" : ".") + f.name;
    if (!leaf.empty()) p += (p.empty() ? "" : ".") + leaf;
    return p;
  }

  /// The name a new child of the current container gets (its key, or its sequence index).
  std::string childName() const {
    if (stack_.empty()) return "";
    const Frame& f = stack_.back();
    return f.is_map ? f.last_key : "[" + std::to_string(f.items) + "]";
  }

  /// A scalar, null or alias event. \p comparable: the key can be compared by its text.
  void leaf(const YAML::Mark& m, const std::string& text, bool comparable) {
    if (stack_.empty()) return;
    Frame& f = stack_.back();
    if (!f.is_map) {
      ++f.items;
      return;
    }
    if (!f.expect_key) {
      f.expect_key = true;
      return;
    }
    f.expect_key = false;
    f.last_key = comparable ? text : "<alias>";
    if (!comparable) return;
    const int line = m.line + 1;
    const auto [it, inserted] = f.key_lines.emplace(text, line);
    if (!inserted) {
      std::ostringstream os;
      os << source_ << ": duplicate key '" << path(text) << "' at line " << line
         << " (first given at line " << it->second << "); each key may appear once";
      throw InputError(os.str());
    }
  }

  void open(const YAML::Mark&, bool is_map) {
    Frame child;
    child.is_map = is_map;
    if (!stack_.empty()) {
      Frame& f = stack_.back();
      if (f.is_map && f.expect_key) {
        // A container used as a mapping key (rare): not compared, its contents still are.
        f.last_key = "<complex key>";
      }
      child.name = childName();
    }
    stack_.push_back(std::move(child));
  }

  void close() {
    if (stack_.empty()) return;
    stack_.pop_back();
    if (stack_.empty()) return;
    Frame& f = stack_.back();
    if (f.is_map)
      f.expect_key = !f.expect_key;
    else
      ++f.items;
  }

  std::string source_;
  std::vector<Frame> stack_;
};

}  // namespace

void checkYamlDuplicateKeys(const std::string& yaml_text, const std::string& source) {
  std::istringstream in(yaml_text);
  DuplicateKeyFinder finder(source);
  try {
    // The first document only, as YAML::Load reads. (Looping over HandleNextDocument can
    // yield empty documents forever on some malformed text with yaml-cpp 0.7: found by
    // fuzz_sail_description.)
    YAML::Parser parser(in);
    parser.HandleNextDocument(finder);
  } catch (const YAML::Exception&) {
    // Not valid YAML: the caller's YAML::Load reports it with its own message.
  }
}

namespace {

std::string canonicalNode(const YAML::Node& n) {
  std::string s;
  switch (n.Type()) {
    case YAML::NodeType::Map:
      s = "{";
      for (const auto& kv : n) s += canonicalNode(kv.first) + ":" + canonicalNode(kv.second) + ",";
      return s + "}";
    case YAML::NodeType::Sequence:
      s = "[";
      for (const auto& x : n) s += canonicalNode(x) + ",";
      return s + "]";
    case YAML::NodeType::Scalar:  // length-prefixed: no scalar can imitate the punctuation
      return std::to_string(n.Scalar().size()) + ":" + n.Scalar();
    default:
      return "~";
  }
}

}  // namespace

std::string canonicalYaml(const std::string& yaml_text) {
  try {
    return canonicalNode(YAML::Load(yaml_text));
  } catch (const YAML::Exception&) {
    return yaml_text;
  }
}

}  // namespace sail
