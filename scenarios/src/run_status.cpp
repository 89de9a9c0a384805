#include "sail/scenarios/run_status.h"

#include <atomic>
#include <csignal>
#include <limits>
#include <sstream>
#include <utility>
#include <vector>

#include "sail/common/errors.h"

namespace sail {
namespace {

volatile std::sig_atomic_t gInterrupt = 0;
std::atomic<double> gInterruptAt{std::numeric_limits<double>::infinity()};

std::string interruptMessage(double t) {
  std::ostringstream m;
  m << "interrupted at t = " << t << " s";
  return m.str();
}

}  // namespace

RunInterrupted::RunInterrupted(double t) : std::runtime_error(interruptMessage(t)), t_(t) {}

bool interruptRequested() { return gInterrupt != 0; }
void requestInterrupt() { gInterrupt = 1; }
void clearInterrupt() {
  gInterrupt = 0;
  gInterruptAt = std::numeric_limits<double>::infinity();
}
void requestInterruptAt(double t) { gInterruptAt = t; }
bool checkInterrupt(double t) {
  if (t >= gInterruptAt.load(std::memory_order_relaxed)) gInterrupt = 1;
  return gInterrupt != 0;
}

}  // namespace sail
