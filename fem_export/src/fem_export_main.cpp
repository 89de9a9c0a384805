// fem_export: sail description (YAML) -> pre-stressed FEM -> free-free modes -> modal model
// file (HDF5). See docs/fem_model.md and docs/theory.md section 5.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "sail/common/cli.h"
#include "sail/common/errors.h"
#include "sail/fem_export/fem_calculix.h"
#include "sail/fem_export/fem_convergence.h"
#include "sail/fem_export/fem_modal.h"
#include "sail/fem_export/sail_description.h"
#include "sail/fem_export/sail_fem.h"
#include "sail/geometry/constants.h"
#include "sail/modal_model/modal_model.h"

namespace {

const char* kDescription =
    "Builds the pre-stressed finite-element model of the square sail described by FILE (YAML,\n"
    "see fem_export/sails/paper_150m.yaml), computes its free-free modes and writes the reduced\n"
    "modal model (HDF5, docs/modal_model.md).";

/// exportSailModalModel, with a physical diagnosis added to a numerical failure: the usual
/// cause of an indefinite stiffness (the eigen-solver's "not positive definite" or a wrong
/// count of rigid-body modes) is booms that buckle under the membrane pre-tension.
sail::SailModalExport exportWithDiagnosis(const sail::SailFem& fem,
                                          const sail::ExportOptions& opt) {
  try {
    return sail::exportSailModalModel(fem, opt,
                                      [](const std::string& m) { std::cerr << m << "\n"; });
  } catch (const std::invalid_argument&) {
    throw;
  } catch (const std::runtime_error& e) {
    const sail::PrestressReport& pr = fem.prestress;
    const double compression = -pr.boom_axial_force[0];
    std::string why;
    if (compression > pr.euler_load_free_tip)
      why = "physical check failed: the boom compression " + sail::formatNumber(compression) +
            " N exceeds the free-tip Euler load " + sail::formatNumber(pr.euler_load_free_tip) +
            " N, so the booms buckle under the membrane pre-tension; raise boom.youngs_modulus "
            "or boom.second_moment, or lower sail.side or pretension.centroid_von_mises" +
            std::string(fem.sail.edge_cord.enabled ? " or edge_cord.tension" : "");
    else
      why =
          "the stiffness and mass keys (boom.*, membrane.*, sail.side, pretension.*) give a "
          "problem the eigen-solver cannot solve in double precision; check them for "
          "implausible combinations";
    throw sail::NumericalError(fem.sail.source_file + ": " + e.what() + "; " + why);
  }
}

int runCalculix(const sail::SailFem& fem, const sail::ExportOptions& opt,
                const sail::CalculixDeckOptions& deck_opt, const std::string& sail_file,
                const std::string& out_file, int table, bool keep) {
  sail::CalculixImportOptions io;
  io.keep_scratch = keep;
  io.software = "sailsim fem_export";
  io.command_line = opt.command_line;
  sail::CalculixImport im = sail::exportSailWithCalculix(
      fem, opt.modes, deck_opt, io, [](const std::string& m) { std::cerr << m << "\n"; });
  const sail::ModalModelData& d = im.data;
  for (const std::string& w : im.report.warnings) std::cerr << "warning: " << w << "\n";
  std::fprintf(stderr, "calculix: %d rigid modes, elastic M-coupling to rigid motions %.2e\n",
               im.report.rigid_modes, im.report.max_rigid_coupling);
  if (im.report.prestress_points > 0)
    std::fprintf(stderr,
                 "calculix pre-stress step: %d initial-stress points, largest change %.2e "
                 "(relative), largest displacement %.2e m\n",
                 im.report.prestress_points, im.report.prestress_change,
                 im.report.static_max_displacement);
  std::fprintf(stderr, "mass %.7g kg, J = diag(%.8g, %.8g, %.8g) kg m^2 (%s)\n", d.mass,
               d.inertia(0, 0), d.inertia(1, 1), d.inertia(2, 2), im.report.mass_source.c_str());
  std::printf("%5s %12s\n", "mode", "f [Hz]");
  for (int k = 0; k < std::min<int>(d.omega.size(), table); ++k)
    std::printf("%5d %12.6f\n", k + 1, d.omega[k] / (2 * sail::kPi));
  im.data.provenance.source_file = sail_file;
  sail::writeModalModel(sail::ModalModel::fromData(im.data, sail_file), out_file);
  std::cerr << "wrote " << out_file << " (" << d.omega.size() << " modes, CalculiX)\n";
  return 0;
}

// The command line of fem_export.
struct CliOptions {
  std::string sail_file, out_file, matrices_dir, select;
  sail::ExportOptions opt;
  int table = 20;
  sail::FemSolver solver = sail::FemSolver::Builtin;
  bool ccx_keep = false;
  bool convergence = false;
  int levels = 3;
  double cluster_tol = sail::kDefaultClusterTol;
  sail::CalculixDeckOptions deck_opt;
  std::string membrane_mass = "consistent";
  std::string cmd;  // the command line, recorded in the model file
};

void addConvergenceOptions(CLI::App& app, CliOptions& o) {
  app.add_flag("--convergence", o.convergence,
               "mesh-convergence study instead of an export: straight edges n, 2n, 3n membrane "
               "divisions at the fixed corner-force scale of the n mesh; scalloped edges element "
               "sizes h, h/2, h/4; modes compared on common points (degenerate clusters as "
               "subspaces), Richardson limits and orders, and a verdict per mode ranked by its "
               "participation in the vane inputs and measured outputs (docs/fem_validation.md); "
               "with --out, writes the base mesh's model with the verdict");
  app.add_option("--levels", o.levels, "meshes of the study: 2 or 3 (default)")
      ->check(sail::cli::integerIn({2, 1e6}))
      ->option_text("L");
  app.add_option("--cluster-tol", o.cluster_tol,
                 "relative frequency gap inside a cluster of degenerate modes (1e-6)")
      ->check(sail::cli::numberIn({0, INFINITY, true, true}, "a positive number"))
      ->option_text("R");
}

// The options of fem_export into \p o (docs/command_line.md).
void addOptions(CLI::App& app, CliOptions& o) {
  sail::ExportOptions& opt = o.opt;
  const CLI::Validator positive =
      sail::cli::numberIn({0, INFINITY, true, true}, "a positive number");
  app.add_option("--sail", o.sail_file, "sail description (YAML)")->option_text("FILE");
  app.add_option("--out", o.out_file,
                 "output model file (required unless only --matrices is wanted)")
      ->option_text("FILE.h5");
  app.add_option("--modes", opt.modes, "number of elastic modes kept (default 100)")
      ->check(sail::cli::integerIn({1, 1e6}))
      ->option_text("N");
  app.add_option("--fmax", opt.fmax, "keep every elastic mode up to HZ (implies --select fmax)")
      ->check(positive)
      ->option_text("HZ");
  app.add_option("--select", o.select,
                 "count | fmax | participation (default count; participation ranks modes by "
                 "||B_hat_k||/omega_k^2 of the vane forces and SRP loads)")
      ->option_text("MODE");
  app.add_option("--pool", opt.pool,
                 "candidate modes for --select participation (default max(3N, N+60))")
      ->check(sail::cli::integerIn({1, 1e6}))
      ->option_text("N");
  app.add_flag("--static-correction", opt.static_correction,
               "append inertia-relief static correction vectors (lateral vane forces and "
               "membrane normal traction)");
  app.add_flag("--tension-field", opt.tension_field,
               "drop compressive principal pre-stresses in the membrane K_sigma");
  app.add_option("--matrices", o.matrices_dir,
                 "also write the full K and M (Matrix Market) to "
                 "DIR/K.mtx, DIR/M.mtx")
      ->option_text("DIR");
  app.add_option("--table", o.table, "print the first N modes (default 20)")
      ->check(sail::cli::integerIn({0, 1e6}))
      ->option_text("N");
  sail::cli::addChoice(app, "--solver", o.solver, sail::femSolvers(),
                       "builtin (default) | calculix: write the sail as a CalculiX deck, run ccx "
                       "and import it (docs/calculix.md; --modes only)")
      ->option_text("S");
  addConvergenceOptions(app, o);
  app.add_option("--membrane-mass", o.membrane_mass,
                 "consistent (default) | one-point: the M3D3 mass matrix of CalculiX (for "
                 "comparisons with --solver calculix; docs/fem_validation.md)")
      ->check(sail::cli::oneOf({"consistent", "one-point"}))
      ->option_text("M");
  app.add_flag("--ccx-keep", o.ccx_keep,
               "keep the CalculiX deck and run folders sail_deck_XXXXXX (in the working "
               "directory; their paths are printed)");
  app.add_option("--ccx-thickness", o.deck_opt.membrane_thickness,
                 "equivalent membrane thickness t' of the deck (default 0.1 m; a scalloped sail's "
                 "run without 6 rigid modes is redone at 0.9 t')")
      ->check(positive)
      ->option_text("M");
  app.add_option("--ccx-corner-spring", o.deck_opt.corner_spring,
                 "axial corner-spring stiffness / (E t) of the membrane (1e-4)")
      ->check(positive)
      ->option_text("F");
}

// The mode selection, --sail and the solver's constraints.
void checkOptions(CliOptions& o) {
  sail::ExportOptions& opt = o.opt;
  if (o.select.empty()) o.select = opt.fmax > 0 ? "fmax" : "count";
  if (const auto sel = sail::modeSelections().find(o.select))
    opt.selection = *sel;
  else
    throw sail::cli::UsageError("--select: " +
                                sail::notOneOf(o.select, sail::modeSelections().names()));
  if (opt.selection == sail::ModeSelection::Fmax && !(opt.fmax > 0))
    throw sail::cli::UsageError("--select fmax needs --fmax HZ");
  if (o.sail_file.empty()) throw sail::cli::UsageError("--sail FILE is required");
  if (o.solver == sail::FemSolver::Calculix &&
      (o.out_file.empty() || opt.selection != sail::ModeSelection::Count || opt.static_correction ||
       opt.tension_field || !o.matrices_dir.empty()))
    throw sail::cli::UsageError(
        "--solver calculix needs --out and supports only --modes (count selection)");
}

int runConvergence(const CliOptions& o) {
  if (o.levels > 3)
    throw sail::cli::UsageError("--levels " + std::to_string(o.levels) + ": expected 2 or 3");
  try {
    const sail::SailDescription sail = sail::loadSailDescription(o.sail_file);
    sail::ExportOptions opt = o.opt;
    opt.source_file = o.sail_file;
    opt.command_line = o.cmd;
    const sail::ConvergenceStudy st = sail::runConvergenceStudy(
        sail, opt.modes, o.levels, opt, sail::kConvergenceTol,
        [](const std::string& m) { std::cerr << m << "\n"; }, o.cluster_tol);
    std::cout << sail::formatConvergenceStudy(st);
    for (double r : st.rigid_ratio)
      if (!(r < sail::kMaxRigidFrequencyRatio))
        throw sail::NumericalError("a rigid-mode frequency is " + sail::formatNumber(r) +
                                   " of the first elastic one (must be < 1e-3): the pre-stress "
                                   "is not self-equilibrated; no model written");
    if (!o.out_file.empty()) {
      sail::ModalModelData d = st.base;
      d.convergence = sail::toModeConvergence(st);
      sail::writeModalModel(sail::ModalModel::fromData(std::move(d), o.sail_file), o.out_file);
      std::cerr << "wrote " << o.out_file << " (" << st.base.omega.size()
                << " modes of the base mesh, with the convergence verdict)\n";
    }
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "fem_export: error: " << e.what() << "\n";
    return 1;
  }
}

// The output must never replace the input (or be a folder), and --sail must be a file.
void checkOutputPaths(const CliOptions& o) {
  if (o.out_file.empty() && o.matrices_dir.empty())
    throw sail::cli::UsageError("--out FILE.h5 (or --matrices DIR) is required");
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_directory(o.sail_file, ec))
    throw sail::cli::UsageError("--sail '" + o.sail_file +
                                "' is a directory, expected a sail description file");
  if (!o.out_file.empty()) {
    if (fs::is_directory(o.out_file, ec))
      throw sail::cli::UsageError("--out '" + o.out_file +
                                  "' is a directory, expected a file name (e.g. m.h5)");
    if (fs::exists(o.out_file, ec) && fs::equivalent(o.sail_file, o.out_file, ec))
      throw sail::cli::UsageError("--out '" + o.out_file +
                                  "' is the sail description given as --sail; "
                                  "refusing to overwrite the input");
  }
}

/// The scalloped family's imposed state against the exact one (docs/fem_model.md).
void printScallopedPrestress(const sail::SailFem& fem) {
  const sail::PrestressReport& pr = fem.prestress;
  std::fprintf(stderr,
               "pre-stress (scalloped, imposed): membrane stress %.6g Pa in every element; cord "
               "tensions %.6g .. %.6g N (exact sigma t R: %.6g N outer, %.6g N beside the "
               "booms); equilibrium residual %.2g\n",
               pr.membrane_stress, pr.cord_tension_min, pr.cord_tension_max,
               pr.outer_cord_tension_exact, pr.boom_cord_tension_exact, pr.equilibrium_residual);
  std::fprintf(stderr,
               "pre-stress: corner forces %.4g N (hub) / %.4g N (tips) per quadrant; boom axial "
               "force %.4g N (exact cords: %.4g N; free-tip Euler load %.4g N)\n",
               pr.corner_force[0], pr.corner_force[1], pr.boom_axial_force[0],
               -pr.boom_compression_exact, pr.euler_load_free_tip);
}

void printPrestress(const sail::SailDescription& sail, const sail::SailFem& fem) {
  if (sail.scalloped()) return printScallopedPrestress(fem);
  const sail::PrestressReport& pr = fem.prestress;
  std::fprintf(
      stderr,
      "pre-stress: c = %.6g N/m, corner forces %.4g N (hub) / %.4g N (tips), centroid von Mises "
      "%.6g Pa (%d elements)\n",
      pr.c, pr.corner_force[0], pr.corner_force[1], pr.centroid_von_mises, pr.centroid_elements);
  std::fprintf(
      stderr,
      "pre-stress: boom axial force %.4g N (free-tip Euler load %.4g N); %.1f %% of membrane "
      "elements with a compressive minor principal stress (%.2f %% below -10 %%)\n",
      pr.boom_axial_force[0], pr.euler_load_free_tip, 100 * pr.compressive_fraction,
      100 * pr.compressive_over_10pct);
  if (sail.edge_cord.enabled)
    std::fprintf(stderr,
                 "pre-stress: edge cords (%s edges, %s, %zu elements), tension %.6g N, element "
                 "tensions %.6g .. %.6g N\n",
                 sail::cordEdgesNames().name(sail.edge_cord.edges).c_str(),
                 sail::cordAttachmentNames().name(sail.edge_cord.attachment).c_str(),
                 fem.structure.cables().size(), sail.edge_cord.tension, pr.cord_tension_min,
                 pr.cord_tension_max);
}

// The first `table` modes with their energy fractions, and the modes each vane drives most.
void printModeTable(const sail::ModalModelData& d, const sail::ExportReport& rep, int table) {
  const int N = static_cast<int>(d.omega.size());
  std::printf("%5s %12s  %-18s %8s %8s %8s %8s\n", "mode", "f [Hz]", "character", "memb", "inpl",
              "outpl", "tors");
  for (int k = 0; k < std::min(N, table); ++k) {
    const auto& f = rep.energy_fractions[k];
    std::printf("%5d %12.6f  %-18s %8.3f %8.3f %8.3f %8.3f\n", k + 1, d.omega[k] / (2 * sail::kPi),
                d.mode_character[k].c_str(), f[0], f[1], f[2], f[3]);
  }
  for (int i = 0; i < sail::kNumVanes; ++i) {
    std::printf("vane %d drives most: ", i + 1);
    for (size_t k = 0; k < rep.vane_top_modes[i].size(); ++k)
      std::printf("%smode %d (%.4f Hz, %s)", k ? ", " : "", rep.vane_top_modes[i][k] + 1,
                  d.omega[rep.vane_top_modes[i][k]] / (2 * sail::kPi),
                  d.mode_character[rep.vane_top_modes[i][k]].c_str());
    std::printf("\n");
  }
}

int exportModel(const CliOptions& o) {
  const std::string& sail_file = o.sail_file;
  const std::string& out_file = o.out_file;
  const std::string& matrices_dir = o.matrices_dir;
  const auto t0 = std::chrono::steady_clock::now();
  const sail::SailDescription sail = sail::loadSailDescription(sail_file);
  std::cerr << "sail: " << sail.name << " (" << sail_file << "), L_b = " << sail.boomLength()
            << " m, " << sail.boom.elements << " elements per boom, "
            << (sail.scalloped()
                    ? "scalloped edges, gmsh mesh at element size " +
                          sail::formatNumber(sail.membrane.element_size) + " m"
                    : std::to_string(sail.membrane.divisions) + " divisions per quadrant leg")
            << "\n";
  if (!sail.defaults_used.empty())
    std::cerr << "sail: defaults used (not given in " << sail_file
              << "): " << sail::describeDefaultsUsed(sail) << "\n";
  std::cerr << "building mesh and pre-stress...\n";
  const sail::SailFem fem = sail::buildSailFem(sail);
  printPrestress(sail, fem);
  if (o.solver == sail::FemSolver::Calculix)
    return runCalculix(fem, o.opt, o.deck_opt, sail_file, out_file, o.table, o.ccx_keep);
  const sail::SailModalExport ex = exportWithDiagnosis(fem, o.opt);
  const sail::ModalModelData& d = ex.data;
  const sail::ExportReport& rep = ex.report;
  std::fprintf(stderr,
               "mass %.7g kg, J = diag(%.8g, %.8g, %.8g) kg m^2, rigid-mode residual %.2e\n",
               d.mass, d.inertia(0, 0), d.inertia(1, 1), d.inertia(2, 2), rep.max_rigid_residual);

  if (!matrices_dir.empty()) {
    std::filesystem::create_directories(matrices_dir);
    sail::writeMatrixMarket(ex.K, matrices_dir + "/K.mtx");
    sail::writeMatrixMarket(ex.M, matrices_dir + "/M.mtx");
    std::cerr << "matrices: " << matrices_dir << "/K.mtx, " << matrices_dir << "/M.mtx\n";
  }
  printModeTable(d, rep, o.table);
  if (!out_file.empty()) {
    const sail::ModalModel model = sail::ModalModel::fromData(d, sail_file);
    sail::writeModalModel(model, out_file);
    std::cerr << "wrote " << out_file << " (" << d.omega.size() << " modes)\n";
  }
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::fprintf(stderr, "timing: assembly %.3f s, eigen-solve %.3f s, total %.3f s\n",
               rep.assembly_seconds, rep.eigen_seconds, total);
  return 0;
}

int run(CliOptions& o) {
  o.opt.membrane_one_point_mass = o.membrane_mass == "one-point";
  checkOptions(o);
  if (o.convergence && o.out_file.empty()) return runConvergence(o);
  checkOutputPaths(o);
  if (o.convergence) return runConvergence(o);
  o.opt.source_file = o.sail_file;
  o.opt.command_line = o.cmd;
  try {
    return exportModel(o);
  } catch (const std::exception& e) {
    std::cerr << "fem_export: error: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace

int main(int argc, char** argv) {
  sail::cli::Tool tool("fem_export", "fem_export --sail FILE --out FILE.h5 [options]",
                       kDescription);
  CliOptions o;
  addOptions(tool.app(), o);
  return tool.run(argc, argv, [&] {
    o.cmd = tool.commandLine();
    return run(o);
  });
}
