// libFuzzer harness: the modal model reader, from memory through HDF5's core driver (the same
// code as readModalModel after its file checks). Any input must give a validated model or a
// std::runtime_error (IoError) / std::invalid_argument (InputError); a crash or sanitizer
// report is a bug (ours, or HDF5's: docs/reliability.md says which).
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "sail/modal_model/modal_model.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  try {
    const sail::ModalModel m = sail::readModalModelFromMemory(bytes, "fuzz.h5");
    (void)m.numModes();
  } catch (const std::invalid_argument&) {
  } catch (const std::runtime_error&) {
  }
  return 0;
}
