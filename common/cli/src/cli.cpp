#include "sail/common/cli.h"

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <iostream>
#include <memory>

#include "sail/common/version.h"

namespace sail::cli {

namespace {

constexpr std::size_t kNameColumn = 28;  // option names; descriptions from here to column 100

// \p text with line breaks between words so that no line is longer than \p width.
std::string wrapWords(const std::string& text, std::size_t width) {
  std::string out, line, word;
  auto flush = [&]() {
    if (!line.empty() && line.size() + 1 + word.size() > width) out += line + "\n", line.clear();
    line += (line.empty() ? "" : " ") + word;
    word.clear();
  };
  for (const char c : text + " ")
    if (c == ' ' || c == '\n') {
      if (!word.empty()) flush();
      if (c == '\n') out += line + "\n", line.clear();
    } else {
      word += c;
    }
  return out + line;
}

// --help of the tool: "usage: ..." and the description first, then CLI11's option list with
// the descriptions wrapped at 100 columns.
class Formatter : public CLI::Formatter {
 public:
  Formatter(std::string usage, std::string description)
      : usage_(std::move(usage)), description_(std::move(description)) {
    column_width(kNameColumn);
  }
  std::string make_usage(const CLI::App* app, std::string name) const override {
    if (app->get_parent() != nullptr) return CLI::Formatter::make_usage(app, std::move(name));
    return "usage: " + usage_ + "\n" + (description_.empty() ? "" : "\n" + description_ + "\n");
  }
  std::string make_option_desc(const CLI::Option* opt) const override {
    return wrapWords(CLI::Formatter::make_option_desc(opt), 100 - kNameColumn);
  }

 private:
  std::string usage_, description_;
};

// CLI11's message of a parse error, in the project's wording where they differ.
std::string messageOf(const CLI::ParseError& e) {
  std::string m = e.what();
  // ValidationError: "--kv: '<value>': expected ..." -> "--kv '<value>': expected ..." (the
  // checks below put the value in quotes).
  const std::size_t at = m.find(": '");
  if (dynamic_cast<const CLI::ValidationError*>(&e) && at != std::string::npos &&
      m.compare(0, 2, "--") == 0 && m.find(' ') > at)
    m.erase(at, 1);
  return m;
}

bool parseDouble(const std::string& v, double& x) {
  char* end = nullptr;
  errno = 0;
  x = std::strtod(v.c_str(), &end);
  return !v.empty() && end == v.c_str() + v.size();
}

}  // namespace

Tool::Tool(std::string name, std::string usage, std::string description)
    : name_(std::move(name)), usage_(std::move(usage)), app_("", name_) {
  app_.formatter(std::make_shared<Formatter>(usage_, std::move(description)));
  app_.set_help_flag("-h,--help", "print this help and exit");
  app_.set_version_flag("--version", name_ + " " + versionString(),
                        "print the version and the git revision of this build");
  app_.allow_extras();  // reported by parse() in the project's words
}

void Tool::deprecate(const std::string& oldSpelling, const std::string& newSpelling) {
  deprecated_[oldSpelling] = newSpelling;
}

const CLI::Option* Tool::findOption(const std::string& name) const {
  if (const CLI::Option* o = app_.get_option_no_throw(name)) return o;
  for (const CLI::App* sub : app_.get_subcommands([](const CLI::App*) { return true; }))
    if (const CLI::Option* o = sub->get_option_no_throw(name)) return o;
  return nullptr;
}

// Deprecated spellings replaced (with a note); "--opt value" joined to "--opt=value" for every
// option that takes a value, so that a value such as "-1" or "-inf" is never taken for an
// option. Throws UsageError for a value option at the end.
std::vector<std::string> Tool::prepare(const std::vector<std::string>& args) const {
  std::vector<std::string> out;
  for (std::size_t i = 0; i < args.size(); ++i) {
    std::string a = args[i];
    if (a == "--") {
      out.insert(out.end(), args.begin() + static_cast<long>(i), args.end());
      break;
    }
    if (a.size() > 2 && a.compare(0, 2, "--") == 0) {
      const std::size_t eq = a.find('=');
      std::string key = a.substr(0, eq);
      const std::string tail = eq == std::string::npos ? "" : a.substr(eq);
      const auto d = deprecated_.find(key);
      if (d != deprecated_.end()) {
        std::cerr << name_ << ": note: " << key << " is deprecated, use " << d->second << '\n';
        key = d->second;
        a = key + tail;
      }
      const CLI::Option* o = tail.empty() ? findOption(key) : nullptr;
      if (o != nullptr && o->get_expected_min() > 0) {
        if (i + 1 >= args.size()) throw UsageError(key + " needs a value");
        a = key + "=" + args[++i];
      }
    }
    out.push_back(a);
  }
  return out;
}

namespace {

// The first word no option or positional took: "unknown option '--x'" or "unexpected
// argument 'x'"; "" when every word was taken.
std::string extraWordMessage(const CLI::App& app) {
  const std::vector<std::string> rest = app.remaining(true);
  if (rest.empty()) return "";
  const std::string& r = rest.front();
  if (r.size() > 1 && r[0] == '-') return "unknown option '" + r.substr(0, r.find('=')) + "'";
  return "unexpected argument '" + r + "'";
}

}  // namespace

std::optional<int> Tool::parse(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  for (int i = 0; i < argc; ++i) commandLine_ += (i ? " " : "") + std::string(argv[i]);
  try {
    std::vector<std::string> reversed = prepare(args);
    std::reverse(reversed.begin(), reversed.end());  // CLI11 takes the words last first
    app_.parse(std::move(reversed));
  } catch (const UsageError& e) {
    return usageError(e.what());
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app_.exit(e);  // --help, --version: on stdout
    // An unknown option first: it may be the misspelling of the option found missing.
    const std::string extra = extraWordMessage(app_);
    return usageError(extra.empty() ? messageOf(e) : extra);
  }
  const std::string extra = extraWordMessage(app_);
  if (!extra.empty()) return usageError(extra);
  return std::nullopt;
}

int Tool::usageError(const std::string& message) const {
  std::cerr << name_ << ": error: " << message << "\nusage: " << usage_ << "\nrun '" << name_
            << " --help' for all options\n";
  return kUsageExit;
}

int Tool::run(int argc, char** argv, const std::function<int()>& body) {
  if (const std::optional<int> rc = parse(argc, argv)) return *rc;
  try {
    return body();
  } catch (const UsageError& e) {
    return usageError(e.what());
  }
}

CLI::Validator numberIn(const Range& r, const std::string& expected) {
  const std::string want = expected.empty() ? "a number in " + r.str() : expected;
  return CLI::Validator(
      [r, want](std::string& v) -> std::string {
        double x = 0;
        return parseDouble(v, x) && r.contains(x) ? "" : "'" + v + "': expected " + want;
      },
      r.str());
}

CLI::Validator integerIn(const Range& r) {
  return CLI::Validator(
      [r](std::string& v) -> std::string {
        char* end = nullptr;
        errno = 0;
        const long long n = std::strtoll(v.c_str(), &end, 10);
        const bool ok = !v.empty() && end == v.c_str() + v.size() && errno == 0 &&
                        r.contains(static_cast<double>(n));
        return ok ? "" : "'" + v + "': expected an integer in " + r.str();
      },
      r.str());
}

CLI::Validator oneOf(const std::vector<std::string>& choices) {
  std::string list;
  for (std::size_t i = 0; i < choices.size(); ++i)
    list += (i == 0 ? "" : i + 1 == choices.size() ? " or " : ", ") + choices[i];
  std::string desc;
  for (const std::string& c : choices) desc += (desc.empty() ? "" : "|") + c;
  return CLI::Validator(
      [choices, list](std::string& v) -> std::string {
        return std::find(choices.begin(), choices.end(), v) != choices.end()
                   ? ""
                   : "'" + v + "': expected " + list;
      },
      desc);
}

}  // namespace sail::cli
