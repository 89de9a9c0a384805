// The documented usage example compiles, runs, and does what the documentation says; and the
// documentation shows exactly the compiled code.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "sail/geometry/constants.h"
#include "sail/simbody_sail/synthetic_model.h"
#include "usage_example.h"

namespace sail {
namespace {

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << path;
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string between(const std::string& text, const std::string& begin, const std::string& end) {
  const size_t a = text.find(begin), b = text.find(end);
  if (a == std::string::npos || b == std::string::npos || b < a) return {};
  const size_t from = text.find('\n', a) + 1;
  return text.substr(from, text.rfind('\n', b) + 1 - from);
}

TEST(UsageExample, DocumentationShowsTheCompiledCode) {
  const std::string src =
      readFile(std::string(SAIL_SOURCE_DIR) + "/tests/simbody_sail/usage_example.cpp");
  const std::string doc = readFile(std::string(SAIL_SOURCE_DIR) + "/docs/simbody_plugin.md");
  const std::string code = between(src, "[usage-example-begin]", "[usage-example-end]");
  ASSERT_GT(code.size(), 500u);
  EXPECT_NE(doc.find(code), std::string::npos)
      << "docs/simbody_plugin.md must contain the example exactly as in usage_example.cpp";
}

// Vane 1 tilted by alpha2 = 0.3: its force 2 P A cos^2(0.3) along -n(0.3) leaves an unbalanced
// torque about B y, M_y = L (F3z - F1z), F3z = -2 P A. The attitude barely moves in 100 s, so
// the angular momentum grows linearly: H_I = M t (to the rotation's first order, ~1e-4).
TEST(UsageExample, RunsAndSpinsUpAsTheVaneTorqueSays) {
  SyntheticSailParams p;
  p.numModes = 30;
  const ModalModel model = makeSyntheticSailModel(p);
  const SailOutputs out = runSailExample(model);
  EXPECT_DOUBLE_EQ(out.time, 100.0);
  const double P = sail::kSolarPressure1AU, A = model->vane_area, L = model->boom_length;
  const double F1z = -2 * P * A * std::pow(std::cos(0.3), 2) * std::cos(0.3);
  const double F3z = -2 * P * A;
  const double My = L * (F3z - F1z);
  EXPECT_NEAR(out.H_I.y(), My * 100.0, 1e-3 * std::abs(My * 100.0));
  EXPECT_NEAR(out.H_I.x(), 0.0, 1e-3 * std::abs(My * 100.0));
  EXPECT_NEAR(out.vaneForces_K[2], F1z, 1e-3 * std::abs(F1z));  // attitude moved ~1e-4 rad
  EXPECT_GT(out.u_b1_B.norm(), 0.0) << "the vane forces bend the sail";
}

}  // namespace
}  // namespace sail
