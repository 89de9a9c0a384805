// libFuzzer harness: the scenario file loader (YAML text -> validated ScenarioConfig).
// Any input must give a ScenarioConfig or a std::invalid_argument (InputError); anything else
// (a crash, a sanitizer report, another exception type such as a yaml-cpp exception) is a bug.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "sail/scenarios/scenario_config.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const sail::ScenarioConfig c = sail::parseScenario(text, "fuzz.yaml", "/base", {});
    (void)c;
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
