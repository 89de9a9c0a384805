// Cost of the paper-sail export as the mesh grows (issue 3 item 6): DOF count, assembly time,
// eigen-solve time and peak memory for 100 modes at 30, 60 and 120 divisions; in the same run
// the ratio of our eigen-solve time to SciPy's shift-invert eigsh on the same Matrix Market K
// and M, and to a dense generalized eigen-solve at 10 and 20 divisions.
//
// usage: bench_fem_export [--divisions 30,60,120] [--dense 10,20] [--modes 100] [--no-scipy]
// Run by hand (not a test); needs /usr/bin/python3 with SciPy for the ratio.
#include <sys/resource.h>
#include <unistd.h>

#include <Eigen/Dense>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "sail/common/child_process.h"
#include "sail/common/cli.h"
#include "sail/common/errors.h"
#include "sail/fem_export/fem_eigen.h"
#include "sail/fem_export/fem_modal.h"
#include "sail/geometry/constants.h"

namespace {

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

double cpuNow() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return ru.ru_utime.tv_sec + ru.ru_stime.tv_sec +
         1e-6 * (ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
}

double peakMemoryMB() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return ru.ru_maxrss / 1024.0;  // Linux: kilobytes
}

struct Built {
  sail::SailFem fem;
  sail::SparseMatrixd K, M;
  double assembly = 0;
};

Built build(int divisions) {
  sail::SailDescription s;
  s.membrane.divisions = divisions;
  const double t0 = now();
  Built b{sail::buildSailFem(s), {}, {}, 0};
  b.K = b.fem.structure.assembleStiffness();
  b.M = b.fem.structure.assembleMass();
  b.assembly = now() - t0;
  return b;
}

/// Runs SciPy's eigsh; returns its wall time (or -1), its CPU time and the eigenvalues.
double runScipy(const Built& b, int nev, double sigma, Eigen::VectorXd& lam, double& cpu) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("bench_fem_export_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  sail::writeMatrixMarket(b.K, (dir / "K.mtx").string());
  sail::writeMatrixMarket(b.M, (dir / "M.mtx").string());
  const std::string script = std::string(SAIL_SOURCE_DIR) + "/benchmarks/fem_export/scipy_eigsh.py";
  char sig[64];
  std::snprintf(sig, sizeof sig, "%.17g", sigma);
  sail::ProcessOptions o;
  o.captureOutput = true;
  double t = -1;
  try {
    const sail::ProcessResult r =
        sail::runProcess({"/usr/bin/python3", script, (dir / "K.mtx").string(),
                          (dir / "M.mtx").string(), std::to_string(nev), sig},
                         o);
    if (r.succeeded()) {
      std::stringstream ss(r.output);
      ss >> t >> cpu;
      std::vector<double> v;
      double x;
      while (ss >> x) v.push_back(x);
      lam = Eigen::Map<Eigen::VectorXd>(v.data(), v.size());
    }
  } catch (const sail::IoError&) {  // no python3: no SciPy column
  }
  std::filesystem::remove_all(dir);
  return t;
}

// Sparse shift-invert against SciPy's eigsh on meshes of `divisions`, with the growth exponent
// of the eigen-solve time.
void compareWithScipy(const std::vector<int>& divisions, int modes, int nev, double sigma,
                      bool scipy) {
  std::printf("%5s %8s %10s %16s %10s %16s %14s %11s\n", "div", "DOFs", "assem [s]",
              "eigen wall/cpu", "peak [MB]", "scipy wall/cpu", "ratio wall/cpu", "max |dlam|");
  double prev_dofs = 0, prev_t = 0;
  std::vector<std::string> growth;
  for (int d : divisions) {
    const Built b = build(d);
    const double c0 = cpuNow();
    const sail::EigenPairs ep = sail::solveLowestEigenpairs(b.K, b.M, nev, sigma);
    const double ce = cpuNow() - c0;
    const double mem = peakMemoryMB();
    double ts = -1, cs = -1, dl = NAN;
    if (scipy) {
      Eigen::VectorXd ls;
      ts = runScipy(b, nev, sigma, ls, cs);
      if (ls.size() == ep.lambda.size())
        dl = ((ls - ep.lambda).cwiseAbs().tail(modes).array() / ep.lambda.tail(modes).array())
                 .maxCoeff();
    }
    std::printf("%5d %8d %10.3f %7.3f / %6.3f %10.1f %7.3f / %6.3f %6.3f / %5.3f %11.2e\n", d,
                static_cast<int>(b.K.rows()), b.assembly, ep.seconds, ce, mem, ts, cs,
                ts > 0 ? ep.seconds / ts : NAN, cs > 0 ? ce / cs : NAN, dl);
    if (prev_dofs > 0) {
      char buf[128];
      std::snprintf(buf, sizeof buf, "  %d -> %d divisions: eigen-solve CPU time grows as n^%.2f",
                    divisions[growth.size()], d,
                    std::log(ce / prev_t) / std::log(b.K.rows() / prev_dofs));
      growth.push_back(buf);
    }
    prev_dofs = static_cast<double>(b.K.rows());
    prev_t = ce;
    std::fflush(stdout);
  }
  for (const auto& g : growth) std::printf("%s\n", g.c_str());
  std::printf(
      "(ratio = our eigen-solve time / SciPy eigsh shift-invert time; max |dlam| = largest "
      "relative\n"
      " difference of the elastic eigenvalues between the two)\n\n");
}

// Sparse shift-invert against Eigen's dense generalized solver on the small meshes `dense`.
void compareWithDense(const std::vector<int>& dense, int modes, int nev, double sigma) {
  std::printf("%5s %8s %12s %12s %8s %12s\n", "div", "DOFs", "sparse cpu[s]", "dense cpu[s]",
              "ratio", "max |dlam|");
  for (int d : dense) {
    const Built b = build(d);
    const double c0 = cpuNow();
    const sail::EigenPairs ep = sail::solveLowestEigenpairs(b.K, b.M, nev, sigma);
    const double ce = cpuNow() - c0;
    const double c1 = cpuNow();
    Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(
        Eigen::MatrixXd(b.K), Eigen::MatrixXd(b.M), Eigen::EigenvaluesOnly);
    const double td = cpuNow() - c1;
    const Eigen::VectorXd ld = es.eigenvalues().segment(6, modes);
    const double dl = ((ld - ep.lambda.tail(modes)).cwiseAbs().array() / ld.array()).maxCoeff();
    std::printf("%5d %8d %12.3f %12.3f %8.4f %12.2e\n", d, static_cast<int>(b.K.rows()), ce, td,
                ce / td, dl);
    std::fflush(stdout);
  }
  std::printf(
      "(ratio = sparse shift-invert time / dense generalized eigen-solve time, Eigen, eigenvalues "
      "only)\n");
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<int> divisions{30, 60, 120}, dense{10, 20};
  int modes = 100;
  bool noScipy = false;
  sail::cli::Tool tool(
      "bench_fem_export",
      "bench_fem_export [--divisions 30,60,120] [--dense 10,20] [--modes N] [--no-scipy]",
      "Cost of the export versus mesh size, and its ratio to SciPy's eigsh and to a "
      "dense solve.");
  CLI::App& app = tool.app();
  const CLI::Validator count = sail::cli::integerIn({1, 1e6});
  app.add_option("--divisions", divisions, "membrane divisions of the sparse cases")
      ->delimiter(',')
      ->allow_extra_args(false)
      ->check(count)
      ->option_text("N,N,...");
  app.add_option("--dense", dense, "membrane divisions of the dense comparison")
      ->delimiter(',')
      ->allow_extra_args(false)
      ->check(count)
      ->option_text("N,N,...");
  app.add_option("--modes", modes, "elastic modes (default 100)")->check(count)->option_text("N");
  app.add_flag("--no-scipy", noScipy, "skip the SciPy comparison");
  if (const std::optional<int> rc = tool.parse(argc, argv)) return *rc;
  const bool scipy = !noScipy;
  const int nev = modes + 6;
  // The exporter's automatic shift for the paper sail: -0.1 (2 pi f)^2 with
  // f = sqrt(sigma/rho)/(2 L_b).
  const double L = 150 / std::sqrt(2.0);
  const double sigma = -0.1 * std::pow(2 * sail::kPi * std::sqrt(6895.0 / 1572.0) / (2 * L), 2);

  std::printf("paper sail, %d elastic modes (+6 rigid), shift %.4g rad^2/s^2\n", modes, sigma);
  std::printf(
      "(wall time on a shared machine is noisy: CPU times are shown beside it, and the ratio is\n"
      " given for both)\n");
  compareWithScipy(divisions, modes, nev, sigma, scipy);
  compareWithDense(dense, modes, nev, sigma);
  return 0;
}
