// The one check helper (InputChecker) and the choice tables (ChoiceTable, "did you mean") of
// sail::common: every reader and tool reports through them, so their format is tested here
// once, and one message per layer in the layers' own tests.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "sail/common/choices.h"
#include "sail/common/errors.h"

namespace {

using testing::HasSubstr;
using testing::Not;

std::string messageOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const sail::InputError& e) {
    return e.what();
  }
  return "(nothing thrown)";
}

TEST(EditDistance, KnownValues) {
  EXPECT_EQ(sail::editDistance("kitten", "sitting"), 3);
  EXPECT_EQ(sail::editDistance("", "abc"), 3);
  EXPECT_EQ(sail::editDistance("abc", ""), 3);
  EXPECT_EQ(sail::editDistance("same", "same"), 0);
  EXPECT_EQ(sail::editDistance("chace", "chase"), 1);
  EXPECT_EQ(sail::editDistance("rk4", "rk3"), 1);
}

TEST(EditDistance, IsSymmetricAndObeysTheTriangleInequality) {
  const std::vector<std::string> w{"", "a", "track", "trakc", "fixed", "chase", "completed"};
  for (const auto& a : w)
    for (const auto& b : w) {
      EXPECT_EQ(sail::editDistance(a, b), sail::editDistance(b, a)) << a << " " << b;
      for (const auto& c : w)
        EXPECT_LE(sail::editDistance(a, c), sail::editDistance(a, b) + sail::editDistance(b, c));
    }
}

TEST(DidYouMean, SuggestsOnlyNearMisses) {
  const std::vector<std::string> modes{"chase", "track", "fixed", "body"};
  EXPECT_EQ(sail::didYouMean("chace", modes), "; did you mean 'chase'?");
  EXPECT_EQ(sail::didYouMean("Track", modes), "; did you mean 'track'?");
  EXPECT_EQ(sail::didYouMean("bdy", modes), "; did you mean 'body'?");
  // Nothing within max(2, size / 3) edits: no suggestion.
  EXPECT_EQ(sail::didYouMean("orbit", modes), "");
  EXPECT_EQ(sail::didYouMean("", {}), "");
  // A long near miss: 3 edits are allowed for a 9-letter name.
  EXPECT_EQ(sail::nearMiss("compleetd", {"completed", "failed"}), "completed");
}

enum class Colour { Red, Green, Blue };
const sail::ChoiceTable<Colour> kColours{
    {Colour::Red, "red"}, {Colour::Green, "green"}, {Colour::Blue, "blue"}};

TEST(ChoiceTable, NamesAndParsesEveryValue) {
  for (const Colour c : {Colour::Red, Colour::Green, Colour::Blue})
    EXPECT_EQ(kColours.parse(kColours.name(c), "x"), c);
  EXPECT_EQ(kColours.names(), (std::vector<std::string>{"red", "green", "blue"}));
  EXPECT_FALSE(kColours.find("Red").has_value());  // names are case-sensitive
}

TEST(ChoiceTable, AWrongNameNamesTheEntryTheValidNamesAndTheNearMiss) {
  const std::string m = messageOf([] { kColours.parse("gren", "f.yaml: key 'colour'"); });
  EXPECT_EQ(m,
            "f.yaml: key 'colour': 'gren' is not one of red, green, blue; did you mean "
            "'green'?");
  const std::string far = messageOf([] { kColours.parse("purple", "--colour"); });
  EXPECT_EQ(far, "--colour: 'purple' is not one of red, green, blue");
  // A control character in the given name stays on one line of the message.
  EXPECT_THAT(messageOf([] { kColours.parse("re\nd", "x"); }), Not(HasSubstr("\n")));
}

TEST(InputChecker, OneFormatForFileKeyValueUnitAndRange) {
  const sail::InputChecker yaml("sail.yaml");
  EXPECT_EQ(messageOf([&] { yaml.fail("membrane.side", "missing"); }),
            "sail.yaml: key 'membrane.side': missing");
  EXPECT_EQ(messageOf([&] { yaml.fail("membrane.side", "-3", "m", "not positive"); }),
            "sail.yaml: key 'membrane.side' = -3 [m]: not positive");
  EXPECT_EQ(messageOf([&] {
              yaml.checkRange("gains.k", -5, {0, 1e9, true, false}, "N m");
            }),
            "sail.yaml: key 'gains.k' = -5 [N m]: out of the valid range (0, 1000000000]");
  EXPECT_NO_THROW(yaml.checkRange("gains.k", 5, {0, 1e9, true, false}));
  const sail::InputChecker h5("model.h5", "dataset");
  EXPECT_EQ(messageOf([&] { h5.fail("zeta", "(4)", "", "wrong size, expected (5)"); }),
            "model.h5: dataset 'zeta' = (4): wrong size, expected (5)");
  // The free function gives the same text.
  EXPECT_EQ(messageOf([] {
              sail::checkRange("a.yaml", "k", 2, {0, 1});
            }),
            "a.yaml: key 'k' = 2: out of the valid range [0, 1]");
}

TEST(InputChecker, NonFiniteValuesAreOutOfEveryRange) {
  const sail::InputChecker c("c.json");
  EXPECT_THAT(messageOf([&] {
                c.checkRange("x", std::nan(""), {-1e300, 1e300});
              }),
              HasSubstr("'x' = nan: out of the valid range"));
  EXPECT_THAT(messageOf([&] {
                c.checkRange("x", INFINITY, {0, INFINITY, false, true});
              }),
              HasSubstr("'x' = inf: out of the valid range [0, inf)"));
}

TEST(Errors, UsageErrorIsAnInputError) {
  // The tools map InputError to exit 2; a usage error must land there too.
  try {
    throw sail::UsageError("--x needs a value");
  } catch (const sail::InputError& e) {
    EXPECT_STREQ(e.what(), "--x needs a value");
  }
}

}  // namespace
