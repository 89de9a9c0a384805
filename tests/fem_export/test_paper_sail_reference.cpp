// The paper sail (fem_export/sails/paper_150m.yaml) pinned against references that do not come
// from this code (docs/fem_model.md, "Reference values of the paper sail"):
// - mass, centre of mass and inertia from the sail geometry and densities by hand (point
//   masses, uniform booms L_b long, a uniform square film of side a: J = m a^2/12 about any
//   in-plane centroidal axis, m a^2/6 about the normal);
// - the first six elastic frequencies against an independent CalculiX 2.20 model of the same
//   sail at 30 divisions (figures quoted in issue 13 and docs/fem_model.md).
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "sail/common/errors.h"
#include "sail/fem_export/fem_modal.h"
#include "sail/fem_export/sail_description.h"
#include "sail/fem_export/sail_fem.h"
#include "sail/geometry/constants.h"

namespace {

const std::string kPaperSail = std::string(SAIL_SOURCE_DIR) + "/fem_export/sails/paper_150m.yaml";

struct PaperFem {
  sail::SailDescription d;
  sail::SailFem fem;
  sail::FreeFreeModes modes;
};

const PaperFem& paperFem() {
  static const PaperFem p = [] {
    PaperFem r;
    r.d = sail::loadSailDescription(kPaperSail);
    r.fem = sail::buildSailFem(r.d);
    const sail::SparseMatrixd K = r.fem.structure.assembleStiffness();
    const sail::SparseMatrixd M = r.fem.structure.assembleMass();
    r.modes = sail::calcFreeFreeModes(r.fem.structure, K, M, 6, -1e-4);
    return r;
  }();
  return p;
}

TEST(PaperSailReference, MassPropertiesFromGeometryByHand) {
  const PaperFem& p = paperFem();
  const sail::SailDescription& d = p.d;
  // The YAML is the paper's sail (docs/theory.md section 4); the hand values use these numbers.
  ASSERT_EQ(d.side, 150.0);
  const double a = d.side, L = a / std::sqrt(2.0);
  const double mBoom = d.boom.density * d.boom.area * L;                   // one boom
  const double mFilm = d.membrane.density * d.membrane.thickness * a * a;  // whole square
  const double mVane = d.vane_mass, mHub = d.hub_mass;
  const double m = mHub + 4 * mVane + 4 * mBoom + mFilm;
  // In-plane axis x1: booms 2 and 4 and vanes 2 and 4 lie along x2 at distance up to L.
  const double J11 = d.hub_inertia[0] + 2 * mVane * L * L + 2 * mBoom * L * L / 3 +
                     mFilm * a * a / 12 + 4 * d.vane_inertia[0];
  const double J33 = d.hub_inertia[2] + 4 * mVane * L * L + 4 * mBoom * L * L / 3 +
                     mFilm * a * a / 6 + 4 * d.vane_inertia[2];
  // The figures of docs/theory.md section 4, recomputed: 390.5376 kg, 196 253.5, 390 514.9 kg m^2.
  EXPECT_NEAR(m, 390.5376, 1e-3);
  EXPECT_NEAR(J11, 196253.5, 1.0);
  EXPECT_NEAR(J33, 390514.9, 1.0);

  const sail::RigidBodyProperties& rb = p.modes.rigid;
  EXPECT_NEAR(rb.mass, m, 1e-9 * m);
  EXPECT_LT(rb.p_cm_B.norm(), 1e-9 * L);  // symmetric: the CM is the hub
  // The beams' rotary (torsional) inertia, rho J_t L per boom = 0.11 kg m^2, is left out by
  // hand: 6e-7 of J11. Off-diagonal terms vanish by symmetry.
  EXPECT_NEAR(rb.inertia(0, 0), J11, 2e-6 * J11);
  EXPECT_NEAR(rb.inertia(1, 1), J11, 2e-6 * J11);
  EXPECT_NEAR(rb.inertia(2, 2), J33, 2e-6 * J33);
  EXPECT_LT((rb.inertia - rb.inertia.diagonal().asDiagonal().toDenseMatrix()).cwiseAbs().maxCoeff(),
            1e-9 * J33);
}

TEST(PaperSailReference, FirstFrequenciesMatchIndependentCalculix) {
  const PaperFem& p = paperFem();
  ASSERT_EQ(p.d.membrane.divisions, 30);
  ASSERT_EQ(p.d.boom.elements, 30);
  // Independent CalculiX 2.20 model of the same sail (issue 13; docs/fem_model.md). The two
  // lowest (the umbrella mode and the first drum mode) agree to 0.05 %; the higher drum modes,
  // which converge slowly on either mesh, to about 1 %. Tolerances: 0.2 % and 1.5 %.
  const double ccx[6] = {0.009114, 0.009935, 0.010843, 0.010983, 0.010985, 0.011242};
  const double tol[6] = {0.002, 0.002, 0.015, 0.015, 0.015, 0.015};
  ASSERT_EQ(p.modes.lambda.size(), 6);
  for (int k = 0; k < 6; ++k) {
    const double f = std::sqrt(p.modes.lambda[k]) / (2 * sail::kPi);
    EXPECT_NEAR(f / ccx[k], 1.0, tol[k]) << "elastic mode " << k + 1 << ": " << f << " Hz";
    RecordProperty("f" + std::to_string(k + 1) + "_Hz", sail::formatNumber(f));
  }
  // Modes 4 and 5 are an antisymmetric pair (the square's symmetry): equal frequencies.
  EXPECT_NEAR(p.modes.lambda[3] / p.modes.lambda[4], 1.0, 1e-6);
}

}  // namespace
