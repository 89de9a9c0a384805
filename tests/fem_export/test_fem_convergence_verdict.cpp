// The verdict of fem_export --convergence (docs/fem_validation.md, "A verdict per mode") on
// small sails, against what it must be independently of the code that makes it:
// - scalloped edges, element sizes 16, 8, 4 m: linear triangles on a smooth, uniformly tensioned
//   membrane converge at second order, so every observed order lies near 2 (1.5 ... 2.3), the
//   Richardson limit lies below the finest frequency (convergence from above), the rigid modes
//   are at most 1e-3 of the first elastic frequency and the two shifts agree;
// - each flag follows the stated rule from the table's own numbers, and the file's
//   /convergence group carries the same values;
// - the participation ranking: rank 1 is the mode with the largest normalised participation,
//   and the members of a degenerate pair share their participation.
#include <gtest/gtest.h>

#include <cmath>

#include "sail/fem_export/fem_convergence.h"

namespace {

sail::ConvergenceStudy scallopedStudy() {
  static const sail::ConvergenceStudy st = sail::runConvergenceStudy(
      sail::loadSailDescription(std::string(SAIL_SOURCE_DIR) +
                                "/tests/fem_export/data/scalloped_coarse.yaml"),
      8, 3, sail::ExportOptions{});
  return st;
}

TEST(ConvergenceVerdict, ScallopedSailConvergesAtSecondOrder) {
  const sail::ConvergenceStudy st = scallopedStudy();
  ASSERT_TRUE(st.scalloped);
  EXPECT_EQ(st.mesh_parameter, (std::vector<double>{16, 8, 4}));
  EXPECT_EQ(st.h, (std::vector<double>{1, 0.5, 0.25}));
  for (double r : st.rigid_ratio) EXPECT_LT(r, sail::kMaxRigidFrequencyRatio);
  EXPECT_LT(st.shift_max_frequency_diff, 1e-8);
  EXPECT_GT(st.shift_min_subspace_mac, 1 - 1e-8);
  for (int k = 0; k < 8; ++k) {
    EXPECT_GT(st.order[k], 1.5) << "mode " << k + 1;
    EXPECT_LT(st.order[k], 2.3) << "mode " << k + 1;
    EXPECT_LT(st.f_extrapolated[k], st.f[2][k]) << "mode " << k + 1;
    EXPECT_GT(st.mac[2][k], 0.99) << "mode " << k + 1;
  }
}

// The rule of the header, applied to the study's own numbers.
bool ruleSaysConverged(const sail::ConvergenceStudy& st, int k) {
  for (size_t L = 1; L < st.f.size(); ++L)
    if (!(st.mac[L][k] >= sail::kMinPairSubspaceMac)) return false;
  const double change = std::abs(st.relative_change[k]);
  if (!(change < st.tol)) return false;
  const bool plausible = !std::isnan(st.order[k]) && st.order[k] >= sail::kMinPlausibleOrder &&
                         st.order[k] <= sail::kMaxPlausibleOrder;
  return plausible || (change < 0.1 * st.tol && st.extrapolated_error[k] < st.tol);
}

void expectVerdictFollowsTheRule(const sail::ConvergenceStudy& st) {
  const sail::ModeConvergence file = sail::toModeConvergence(st);
  for (int k = 0; k < st.converged.size(); ++k) {
    EXPECT_EQ(st.converged[k] == 1, ruleSaysConverged(st, k)) << "mode " << k + 1;
    EXPECT_EQ(st.converged[k] == 1, st.why_not[k].empty()) << "mode " << k + 1;
    EXPECT_NEAR(st.relative_change[k],
                (st.f.back()[k] - st.f[st.f.size() - 2][k]) / st.f[st.f.size() - 2][k], 1e-15);
    EXPECT_EQ(file.converged[k], st.converged[k]);
    EXPECT_EQ(file.subspace_mac[k], st.mac.back()[k]);
    EXPECT_EQ(file.frequency(k, 0), st.f[0][k]);
  }
  // Rank: a permutation of 1..N, ordered by the larger normalised participation.
  const int n = static_cast<int>(st.rank.size());
  std::vector<int> at(n, -1);
  for (int k = 0; k < n; ++k) at[st.rank[k] - 1] = k;
  for (int r = 1; r < n; ++r) {
    ASSERT_GE(at[r], 0);
    const auto score = [&](int k) {
      return std::max(st.input_participation[k], st.output_participation[k]);
    };
    EXPECT_GE(score(at[r - 1]), score(at[r]));
  }
  EXPECT_EQ(std::max(st.input_participation.maxCoeff(), st.output_participation.maxCoeff()), 1.0);
  for (const sail::ModeCluster& c : st.clusters)
    for (int m = 1; m < c.size; ++m)
      EXPECT_EQ(st.input_participation[c.first + m], st.input_participation[c.first]);
}

TEST(ConvergenceVerdict, FlagsFollowTheRuleScalloped) {
  expectVerdictFollowsTheRule(scallopedStudy());
}

TEST(ConvergenceVerdict, FlagsFollowTheRuleStraightTwoAndThreeLevels) {
  sail::SailDescription s;
  s.membrane.divisions = 4;
  s.boom.elements = 8;
  for (int levels : {2, 3}) {
    const sail::ConvergenceStudy st =
        sail::runConvergenceStudy(s, 10, levels, sail::ExportOptions{});
    EXPECT_FALSE(st.scalloped);
    EXPECT_EQ(st.mesh_parameter.size(), static_cast<size_t>(levels));
    EXPECT_EQ(st.mesh_parameter.back(), 4.0 * levels);
    if (levels == 2) {
      EXPECT_TRUE(st.order.array().isNaN().all());  // no order with two meshes
    }
    expectVerdictFollowsTheRule(st);
  }
}

}  // namespace
