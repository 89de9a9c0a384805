#include "sail/scenarios/run_status.h"
#include "sail/common/errors.h"

#include <atomic>
#include <csignal>
#include <limits>
#include <sstream>
#include <utility>
#include <vector>

namespace sail {
namespace {

const std::vector<std::pair<RunStatus, std::string>>& statusTable() {
  static const std::vector<std::pair<RunStatus, std::string>> t{
      {RunStatus::Running, "running"},
      {RunStatus::Completed, "completed"},
      {RunStatus::Interrupted, "interrupted"},
      {RunStatus::Failed, "failed"}};
  return t;
}

volatile std::sig_atomic_t gInterrupt = 0;
std::atomic<double> gInterruptAt{std::numeric_limits<double>::infinity()};

std::string interruptMessage(double t) {
  std::ostringstream m;
  m << "interrupted at t = " << t << " s";
  return m.str();
}

}  // namespace

const std::string& toString(RunStatus status) {
  for (const auto& [s, name] : statusTable())
    if (s == status) return name;
  throw std::logic_error("RunStatus without a name");
}

RunStatus parseRunStatus(const std::string& name) {
  std::string valid;
  for (const auto& [s, n] : statusTable()) {
    if (n == name) return s;
    valid += (valid.empty() ? "" : ", ") + n;
  }
  throw sail::InputError("run status '" + name + "' is not one of " + valid);
}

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
