// Mesh convergence of the paper sail's first 10 elastic frequencies (docs/theory.md section 9):
// divisions 10, 20, 30, 40 per quadrant leg. Slow (integration label).
//
// Two studies: (a) at a fixed corner-force scale c (the 30-division value), which isolates the
// discretisation: frequencies fall monotonically and the changes shrink; (b) with c from the
// centroid criterion of docs/theory.md section 5 on each mesh, whose definition changes with the
// mesh (node average when divisions are a multiple of 3, the containing element otherwise) and
// moves the membrane frequencies by several per cent on its own.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "sail/fem_export/fem_modal.h"

namespace {

Eigen::VectorXd firstFrequencies(int divisions, double c, int n, double* c_used = nullptr) {
  sail::SailDescription s;
  s.membrane.divisions = divisions;
  s.corner_force_scale = c;
  const sail::SailFem f = sail::buildSailFem(s);
  if (c_used) *c_used = f.prestress.c;
  const sail::SparseMatrixd K = f.structure.assembleStiffness(), M = f.structure.assembleMass();
  const sail::FreeFreeModes ff = sail::calcFreeFreeModes(f.structure, K, M, n, -1e-4);
  return ff.lambda.cwiseSqrt() / (2 * M_PI);
}

void print(const char* title, const std::vector<Eigen::VectorXd>& f) {
  std::printf("%s\nmode   n=10       n=20       n=30       n=40      [Hz]\n", title);
  for (int k = 0; k < 10; ++k)
    std::printf("%4d %10.6f %10.6f %10.6f %10.6f\n", k + 1, f[0][k], f[1][k], f[2][k], f[3][k]);
}

const std::vector<int> kDivisions{10, 20, 30, 40};

TEST(FemConvergence, FixedPrestressMonotoneAndConverging) {
  double c30 = 0;
  firstFrequencies(30, 0.0, 1, &c30);
  std::vector<Eigen::VectorXd> f;
  for (int d : kDivisions) f.push_back(firstFrequencies(d, c30, 10));
  print("fixed c (30-division value)", f);
  for (int k = 0; k < 10; ++k) {
    for (int m = 1; m < 4; ++m)
      EXPECT_LT(f[m][k], f[m - 1][k]) << "mode " << k + 1 << ", mesh " << m;
    const double d1 = f[0][k] - f[1][k], d2 = f[1][k] - f[2][k], d3 = f[2][k] - f[3][k];
    EXPECT_LT(d2, d1) << "mode " << k + 1;
    EXPECT_LT(d3, d2) << "mode " << k + 1;
    EXPECT_LT(d3 / f[3][k], 0.02) << "mode " << k + 1;
  }
}

TEST(FemConvergence, CentroidCriterionPerMesh) {
  std::vector<Eigen::VectorXd> f;
  std::vector<double> c(4);
  for (int m = 0; m < 4; ++m) f.push_back(firstFrequencies(kDivisions[m], 0.0, 10, &c[m]));
  print("c from the centroid criterion on each mesh", f);
  std::printf("c [N/m]: %.6g %.6g %.6g %.6g\n", c[0], c[1], c[2], c[3]);
  // docs/theory.md section 5: the definition moves c by up to about 13 % and the membrane
  // frequencies by up to about 7 %; the finest two meshes stay within that.
  for (int k = 0; k < 10; ++k) EXPECT_LT(std::abs(f[3][k] / f[2][k] - 1), 0.07) << "mode " << k + 1;
  // The 10-division mesh's containing element is far from the centroid (c 15 % low); from 20
  // divisions on the spread is the +-13 % of docs/theory.md section 5.
  for (int m = 1; m < 4; ++m) EXPECT_LT(std::abs(c[m] / c[2] - 1), 0.13) << "mesh " << m;
}

}  // namespace
