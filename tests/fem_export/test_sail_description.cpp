// Sail description parsing and validation: defaults are docs/theory.md section 4, every bad value
// names file, key, value, unit and valid range.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include "sail/common/errors.h"
#include "sail/common/yaml_checks.h"
#include "sail/fem_export/sail_description.h"
#include "sail/geometry/constants.h"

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
  EXPECT_EQ(s.srp_pressure, 4.56e-6);  // the paper's values (kPaperVaneArea, kSolarPressure1AU)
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
  EXPECT_NEAR(s.boom.area, 2 * sail::kPi * 0.04 * 0.25e-3, 1e-3 * s.boom.area);
  EXPECT_NEAR(s.boom.second_moment, sail::kPi * std::pow(0.04, 3) * 0.25e-3,
              1e-3 * s.boom.second_moment);
}

// Issue 10 item 10: an empty, comment-only or non-mapping file would silently build the
// paper sail; it is an error naming the file.
TEST(SailDescription, EmptyCommentOnlyAndNonMappingRefused) {
  for (const char* text : {"", "   \n\n", "# only a comment\n# side: 150\n", "~\n", "---\n"}) {
    const std::string m = errorOf(text);
    expectContains(m, "test.yaml: the sail description is empty");
  }
  expectContains(errorOf("- side: 150\n"), "top level must be a mapping");
  expectContains(errorOf("- side: 150\n"), "got a list");
  expectContains(errorOf("just words\n"), "got the scalar 'just words'");
}

// Missing sections keep their defaults, and the description says which ones those were.
TEST(SailDescription, DefaultsUsedAreListed) {
  const sail::SailDescription s = parseSailDescription("boom: {elements: 4}\n", "t.yaml");
  const sail::SailDescription d;
  EXPECT_EQ(s.boom.elements, 4);
  EXPECT_EQ(s.side, d.side);
  // Every key but boom.elements is a default: 23 keys in the schema minus one.
  EXPECT_EQ(s.defaults_used.size(), sail::sailDescriptionEntries(s).size() - 1);
  EXPECT_EQ(std::count(s.defaults_used.begin(), s.defaults_used.end(), "boom.elements"), 0);
  EXPECT_EQ(std::count(s.defaults_used.begin(), s.defaults_used.end(), "hub.mass"), 1);
  const std::string text = sail::describeDefaultsUsed(s);
  expectContains(text, "hub.mass = 291.05 kg");
  expectContains(text, "membrane.divisions = 30");
  EXPECT_EQ(text.find("boom.elements"), std::string::npos) << text;
  const sail::SailDescription paper =
      sail::loadSailDescription(std::string(SAIL_SOURCE_DIR) + "/fem_export/sails/paper_150m.yaml");
  // The paper file gives (nearly) every key; whatever it leaves out is listed, and is
  // indeed absent from its text.
  EXPECT_LE(paper.defaults_used.size(), 2u) << sail::describeDefaultsUsed(paper);
  for (const std::string& k : paper.defaults_used)
    EXPECT_EQ(paper.source_text.find(k.substr(k.find('.') + 1) + ":"), std::string::npos) << k;
}

// The resolved description (what the model file records) has every key and reads back to
// exactly the same description, including values that need 17 digits.
TEST(SailDescription, ResolvedYamlRoundTripsExactly) {
  sail::SailDescription s =
      parseSailDescription("name: 'odd: name'\nboom: {elements: 4, area: 0.1}\n", "t.yaml");
  s.hub_inertia[2] = 1.0 / 3.0;
  s.membrane.thickness = 2.5e-6 * (1 + 1e-15);
  const std::string yaml = sail::resolvedSailYaml(s);
  const sail::SailDescription r = parseSailDescription(yaml, "resolved.yaml");
  EXPECT_TRUE(r.defaults_used.empty()) << sail::describeDefaultsUsed(r) << "\n" << yaml;
  EXPECT_EQ(r.name, "odd: name");
  EXPECT_EQ(r.boom.area, 0.1);
  EXPECT_EQ(r.hub_inertia, s.hub_inertia);
  EXPECT_EQ(r.membrane.thickness, s.membrane.thickness);
  EXPECT_EQ(sail::resolvedSailYaml(r), yaml);
}

// Item 11: duplicate keys name both lines (yaml-cpp keeps the first silently).
TEST(SailDescription, DuplicateKeysNameBothLines) {
  std::string m =
      errorOf("name: a\nmembrane:\n  divisions: 6\n  thickness: 1e-6\n  divisions: 12\n");
  expectContains(m, "test.yaml: duplicate key 'membrane.divisions' at line 5");
  expectContains(m, "first given at line 3");
  m = errorOf("boom: {elements: 4}\nname: x\nboom: {area: 1e-5}\n");
  expectContains(m, "duplicate key 'boom' at line 3 (first given at line 1)");
  m = errorOf("hub: {mass: 1, mass: 2}\n");
  expectContains(m, "duplicate key 'hub.mass' at line 1 (first given at line 1)");
  // The same key in two different sections is not a duplicate.
  EXPECT_EQ(errorOf("boom: {density: 1000}\nmembrane: {density: 1000}\n"), "");
}

// A complex key used to escape as a yaml-cpp exception (found by fuzz/).
TEST(SailDescription, ComplexKeysRefused) {
  expectContains(errorOf("boom:\n  ? {a: 1}\n  : 2\n"), "key 'boom': keys must be plain names");
  expectContains(errorOf("? [1, 2]\n: 3\n"), "top level: keys must be plain names; got a list");
}

// A name with a control character is refused naming the key, the character and its position
// (found by fuzz/: a name ending in a carriage return did not survive the round trip through
// the resolved YAML that model files record). Printable names round-trip, spaces and all.
TEST(SailDescription, ControlCharactersInTheNameRefused) {
  std::ifstream in(
      std::string(SAIL_SOURCE_DIR) + "/fuzz/corpus/sail/found_carriage_return_name.yaml",
      std::ios::binary);
  ASSERT_TRUE(in);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string found = errorOf(ss.str());
  expectContains(found, "key 'name'");
  expectContains(found, "control character 0x0d at position 11");
  expectContains(errorOf("name: \"a\\tb\"\n"), "control character 0x09 at position 2");
  expectContains(errorOf("name: \"a\\tb\"\n"), "'a\\x09b'");
  for (const std::string name : {"paper 150 m  ", " lead", "x: y # z", "sail-\u00e9t\u00e9"}) {
    SCOPED_TRACE(name);
    const sail::SailDescription s =
        sail::parseSailDescription("name: \"" + name + "\"\n", "n.yaml");
    EXPECT_EQ(s.name, name);
    const sail::SailDescription r = sail::parseSailDescription(sail::resolvedSailYaml(s), "r.yaml");
    EXPECT_EQ(r.name, name);
    EXPECT_EQ(sail::resolvedSailYaml(r), sail::resolvedSailYaml(s));
  }
}

// Text on which yaml-cpp's event parser returns empty documents forever: the duplicate-key
// check reads the first document only, as YAML::Load does (found by fuzz/ as a timeout).
TEST(SailDescription, EndlessEmptyDocumentsTerminate) {
  std::ifstream in(std::string(SAIL_SOURCE_DIR) + "/fuzz/corpus/sail/found_endless_documents.yaml",
                   std::ios::binary);
  ASSERT_TRUE(in);
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_NO_THROW(sail::checkYamlDuplicateKeys(ss.str(), "x.yaml"));
  errorOf(ss.str());  // any answer, as long as there is one
}

// Item 12: absurd magnitudes are refused at parse time, naming the key (they used to fail in
// the eigen-solver with "TridiagEigen: eigen decomposition failed" or "found 11 near-zero
// eigenvalues").
TEST(SailDescription, PhysicallyAbsurdValuesNameTheKey) {
  expectContains(errorOf("boom: {youngs_modulus: 1e300}"), "'boom.youngs_modulus' = 1e+300");
  expectContains(errorOf("membrane: {youngs_modulus: 1e300}"), "'membrane.youngs_modulus'");
  expectContains(errorOf("membrane: {density: 1e-300}"), "'membrane.density' = 1e-300");
  expectContains(errorOf("boom: {density: 1e-300}"), "'boom.density' = 1e-300");
  expectContains(errorOf("sail: {side: 1e9}"), "'sail.side' = 1000000000 [m]");
  const std::string m = errorOf("pretension: {centroid_von_mises: 1e30}");
  expectContains(m, "'pretension.centroid_von_mises' = 1e+30");
  expectContains(m, "physical check failed");
  EXPECT_EQ(errorOf("membrane: {youngs_modulus: 1e13, density: 1}"), "");
}

// Item 8: a mesh far beyond the machine's memory is refused with the memory it would need.
TEST(SailDescription, MeshBeyondMemoryRefused) {
  const sail::SailDescription s = parseSailDescription("membrane: {divisions: 100000}", "h.yaml");
  EXPECT_GT(sail::estimateFemNodes(s), 1e10);
  try {
    sail::checkFemFitsInMemory(s, 64e9);
    FAIL() << "no exception";
  } catch (const sail::InputError& e) {
    expectContains(e.what(), "h.yaml: key 'membrane.divisions' = 100000");
    expectContains(e.what(), "GB of memory, more than the 64 GB");
  }
  // The estimate scales with the node count of the real mesh (2093 nodes at 30 divisions,
  // printed by fem_export) to 1 %.
  const sail::SailDescription paper;
  EXPECT_NEAR(sail::estimateFemNodes(paper), 2093, 21);
  EXPECT_NO_THROW(sail::checkFemFitsInMemory(paper, 1e9));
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
  expectContains(m, "(0, 10000]");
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

TEST(SailDescription, DirectoryIsInputError) {
  EXPECT_THROW(sail::loadSailDescription(SAIL_SOURCE_DIR), sail::InputError);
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
