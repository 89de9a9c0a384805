// libFuzzer harness: the sail description loader (YAML text -> validated SailDescription).
// Any input must give a description or a std::invalid_argument (InputError). A description
// that parses must survive the round trip through its resolved YAML (what model files record)
// exactly: same resolved text, no key left to a default.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <iostream>
#include <stdexcept>
#include <string>

#include "sail/fem_export/sail_description.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  sail::SailDescription s;
  try {
    s = sail::parseSailDescription(text, "fuzz.yaml");
  } catch (const std::invalid_argument&) {
    return 0;
  }
  const std::string yaml = sail::resolvedSailYaml(s);
  try {
    const sail::SailDescription r = sail::parseSailDescription(yaml, "resolved.yaml");
    if (sail::resolvedSailYaml(r) != yaml || !r.defaults_used.empty()) {
      std::cerr << "resolved description does not round-trip:\n" << yaml << "\n";
      std::abort();
    }
  } catch (const std::invalid_argument& e) {
    std::cerr << "resolved description does not parse: " << e.what() << "\n" << yaml << "\n";
    std::abort();
  }
  return 0;
}
