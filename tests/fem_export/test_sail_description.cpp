// Sail description parsing and validation: defaults are docs/theory.md section 4, every bad value
// names file, key, value, unit and valid range.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "sail/sail_description.h"

namespace {

using sail::parseSailDescription;

std::string errorOf(const std::string& yaml) {
  try {
    parseSailDescription(yaml, "test.yaml");
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

void expectContains(const std::string& msg, const std::string& part) {
  EXPECT_NE(msg.find(part), std::string::npos) << "message: '" << msg << "' lacks '" << part << "'";
}

TEST(SailDescription, PaperFileEqualsDesignDefaults) {
  const sail::SailDescription s =
      sail::loadSailDescription(std::string(SAIL_SOURCE_DIR) + "/fem_export/sails/paper_150m.yaml");
  const sail::SailDescription d;  // defaults: docs/theory.md section 4
  EXPECT_EQ(s.side, 150.0);
  EXPECT_NEAR(s.boomLength(), 150.0 / std::sqrt(2.0), 1e-12);
  EXPECT_EQ(s.boom.elements, 30);
  EXPECT_EQ(s.boom.area, 1.08e-5);
  EXPECT_EQ(s.boom.second_moment, 2.83e-7);
  EXPECT_EQ(s.boom.torsion_constant, 2 * 2.83e-7);
  EXPECT_EQ(s.boom.youngs_modulus, 124e9);
  EXPECT_EQ(s.boom.poisson_ratio, 0.30);
  EXPECT_EQ(s.boom.density, 1908.0);
  EXPECT_EQ(s.membrane.divisions, 30);
  EXPECT_EQ(s.membrane.thickness, 2.5e-6);
  EXPECT_EQ(s.membrane.youngs_modulus, 2.48e9);
  EXPECT_EQ(s.membrane.poisson_ratio, 0.34);
  EXPECT_EQ(s.membrane.density, 1572.0);
  EXPECT_EQ(s.centroid_von_mises, 6895.0);
  EXPECT_FALSE(s.tension_field);
  EXPECT_EQ(s.hub_mass, 291.05);
  EXPECT_EQ(s.hub_inertia, Eigen::Vector3d(1014.35, 1014.35, 36.56));
  EXPECT_EQ(s.vane_mass, 0.58);
  EXPECT_EQ(s.vaneArea(), 112.5);
  EXPECT_EQ(s.srp_pressure, 4.56e-6);
  // Same as the built-in defaults.
  EXPECT_EQ(s.boom.area, d.boom.area);
  EXPECT_EQ(s.membrane.divisions, d.membrane.divisions);
  EXPECT_EQ(s.hub_inertia, d.hub_inertia);
  EXPECT_NE(s.source_text.find("paper_150m"), std::string::npos);
}

TEST(SailDescription, GroundSailParses) {
  const sail::SailDescription s =
      sail::loadSailDescription(std::string(SAIL_SOURCE_DIR) + "/fem_export/sails/ground_20m.yaml");
  EXPECT_EQ(s.side, 20.0);
  EXPECT_EQ(s.membrane.divisions % 3, 0);
  // The tube section in the comments: A = 2 pi r t, I = pi r^3 t with r = 0.04, t = 0.25 mm.
  EXPECT_NEAR(s.boom.area, 2 * M_PI * 0.04 * 0.25e-3, 1e-3 * s.boom.area);
  EXPECT_NEAR(s.boom.second_moment, M_PI * std::pow(0.04, 3) * 0.25e-3,
              1e-3 * s.boom.second_moment);
}

TEST(SailDescription, EmptyTextGivesDefaults) {
  const sail::SailDescription s = parseSailDescription("", "empty.yaml");
  EXPECT_EQ(s.side, 150.0);
  EXPECT_EQ(s.membrane.divisions, 30);
}

TEST(SailDescription, TorsionConstantDefaultsToTwiceI) {
  const sail::SailDescription s = parseSailDescription("boom: {second_moment: 1.0e-6}", "t.yaml");
  EXPECT_EQ(s.boom.torsion_constant, 2.0e-6);
}

TEST(SailDescription, NegativeSizeNamesFileKeyValueUnitRange) {
  const std::string m = errorOf("sail:\n  side: -3\n");
  expectContains(m, "test.yaml");
  expectContains(m, "'sail.side'");
  expectContains(m, "-3");
  expectContains(m, "[m]");
  expectContains(m, "(0, inf)");
}

TEST(SailDescription, PoissonRatioRange) {
  const std::string m = errorOf("membrane: {poisson_ratio: 0.5}");
  expectContains(m, "'membrane.poisson_ratio'");
  expectContains(m, "0.5");
  expectContains(m, "(0, 0.5)");
  EXPECT_NE(errorOf("boom: {poisson_ratio: 0}"), "");
  EXPECT_EQ(errorOf("boom: {poisson_ratio: 0.49}"), "");
}

TEST(SailDescription, DivisionsMustBePositiveInteger) {
  std::string m = errorOf("membrane: {divisions: 0}");
  expectContains(m, "'membrane.divisions'");
  expectContains(m, "[1, 100000]");
  m = errorOf("membrane: {divisions: 2.5}");
  expectContains(m, "not an integer");
  m = errorOf("boom: {elements: ten}");
  expectContains(m, "'boom.elements'");
  expectContains(m, "'ten'");
  expectContains(m, "not a number");
}

TEST(SailDescription, UnknownKeysRejected) {
  std::string m = errorOf("boom: {lenght: 3}");
  expectContains(m, "unknown key 'boom.lenght'");
  expectContains(m, "test.yaml");
  m = errorOf("colour: red");
  expectContains(m, "unknown key 'colour'");
}

TEST(SailDescription, VectorKeys) {
  std::string m = errorOf("hub: {inertia: [1, 2]}");
  expectContains(m, "'hub.inertia'");
  expectContains(m, "list of 3");
  m = errorOf("hub: {inertia: [1, -2, 3]}");
  expectContains(m, "'hub.inertia[1]'");
  expectContains(m, "[kg m^2]");
  EXPECT_EQ(errorOf("vanes: {inertia: [0, 0, 0]}"), "");
}

TEST(SailDescription, OtherRangesAndTypes) {
  expectContains(errorOf("pretension: {centroid_von_mises: 0}"), "[Pa]");
  expectContains(errorOf("pretension: {tension_field: maybe}"), "not a boolean");
  expectContains(errorOf("membrane: {density: .nan}"), "'membrane.density'");
  expectContains(errorOf("vanes: {leg: 200}"), "longer than the boom");
  expectContains(errorOf("srp: {pressure: -1}"), "[N/m^2]");
  expectContains(errorOf("boom: 3"), "must be a map");
  expectContains(errorOf("sail: [1, 2"), "not valid YAML");
}

TEST(SailDescription, MissingFileIsRuntimeError) {
  try {
    sail::loadSailDescription("/nonexistent/sail.yaml");
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    expectContains(e.what(), "/nonexistent/sail.yaml");
  }
}

}  // namespace
