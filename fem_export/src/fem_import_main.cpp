// fem_import: a CalculiX deck (or an existing run's .dat/.frd) -> modal model file (HDF5).
// See docs/calculix.md.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <string>

#include "sail/common/cli.h"
#include "sail/common/errors.h"
#include "sail/fem_export/fem_calculix.h"
#include "sail/geometry/constants.h"
#include "sail/modal_model/modal_model.h"

namespace {

const char* kDescription =
    "Runs ccx (CalculiX 2.20) on DECK.inp in a private scratch folder, or reads the results\n"
    "of a run already made (--results BASE: BASE.dat and BASE.frd), and writes the modal model\n"
    "contract (docs/modal_model.md) in SI units. Deck requirements: docs/calculix.md.\n"
    "The deck needs no output requests of its own: fem_import adds what it reads to its\n"
    "private copy (cards it does not read go to ccx as written; *INCLUDE is inlined).\n"
    "A deck with *INITIAL CONDITIONS, TYPE=STRESS whose static step prints S (and U) gets\n"
    "its imposed pre-stress checked against that step (printed; a warning if it changed).";

// The options of fem_import into \p o, \p deck and \p out (docs/command_line.md).
void addOptions(CLI::App& app, sail::CalculixImportOptions& o, std::string& deck,
                std::string& out) {
  const sail::Range positive{0, INFINITY, true, true};
  app.add_option("--calculix", deck, "the deck (sets, elements and steps are read from it)")
      ->required()
      ->option_text("DECK.inp");
  app.add_option("--out", out, "output model file (written atomically)")
      ->required()
      ->option_text("MODEL.h5");
  app.add_option("--results", o.results_base, "use BASE.dat / BASE.frd instead of running ccx")
      ->option_text("BASE");
  app.add_option("--time-unit", o.time_unit,
                 "seconds per deck time unit (default 1; 100 for the decks that fem_export "
                 "--solver calculix writes)")
      ->check(sail::cli::numberIn(positive))
      ->option_text("S");
  app.add_option("--thickness-scale", o.thickness_scale,
                 "t'/t of an equivalent-thickness membrane (recorded; with E' = E t/t' and "
                 "rho' = rho t/t' no result depends on it)")
      ->check(sail::cli::numberIn(positive))
      ->option_text("F");
  app.add_option("--modes", o.modes, "elastic modes kept (default: all that ccx computed)")
      ->check(sail::cli::integerIn({0, 1e6}))
      ->option_text("N");
  app.add_option("--vane-area", o.vane_area, "vane area A_v written to the model (default 112.5)")
      ->check(sail::cli::numberIn(positive))
      ->option_text("M2");
  app.add_option("--membrane-sets", o.membrane_sets,
                 "element sets loaded by SRP (default: all membrane elements)")
      ->delimiter(',')
      ->allow_extra_args(false)
      ->option_text("A,B");
  sail::cli::addChoice(app, "--mass-source", o.mass_source, sail::massSources(),
                       "matrix | elements | auto (default auto: the ccx mass matrix when the "
                       "deck is free-free, else the element masses)")
      ->option_text("S");
  app.add_option("--rigid-tol", o.rigid_tol,
                 "the r <= 6 lowest modes are rigid when their |lambda| is below X times the "
                 "next one's (default 1e-3)")
      ->check(sail::cli::numberIn(positive))
      ->option_text("X");
  app.add_option("--ccx", o.ccx, "CalculiX executable (default ccx)")->option_text("PROGRAM");
  app.add_option("--scratch", o.scratch_parent,
                 "parent of the private run folder, created if missing, must be writable "
                 "(default: $TMPDIR or /tmp; with --ccx-keep the working directory)")
      ->option_text("DIR");
  app.add_flag("--ccx-keep", o.keep_scratch,
               "keep the run folder sail_ccx_XXXXXX (under --scratch, else the working "
               "directory; its path is printed): job.inp (the deck with the output requests "
               "fem_import adds), job.dat, job.frd, ccx.log");
}

int importModel(const std::string& deck, const std::string& out,
                const sail::CalculixImportOptions& o) {
  try {
    const sail::CalculixImport im =
        sail::importCalculix(deck, o, [](const std::string& m) { std::cerr << m << "\n"; });
    const sail::CalculixImportReport& r = im.report;
    const sail::ModalModelData& d = im.data;
    for (const std::string& w : r.warnings) std::cerr << "fem_import: warning: " << w << "\n";
    std::fprintf(stderr, "modes: %d computed, %d rigid, %d elastic kept\n", r.computed_modes,
                 r.rigid_modes, static_cast<int>(d.omega.size()));
    if (r.rigid_modes == 6)
      std::fprintf(stderr,
                   "rigid modes: largest |lambda| %.3g rad^2/s^2; elastic modes' M-coupling to "
                   "the rigid motions at most %.2e (|phi^T M r| / |r|_M)\n",
                   r.rigid_lambda.cwiseAbs().maxCoeff(), r.max_rigid_coupling);
    if (r.prestress_points > 0)
      std::fprintf(stderr,
                   "pre-stress step: %d initial-stress points, largest change %.2e (relative), "
                   "largest displacement %.2e m\n",
                   r.prestress_points, r.prestress_change, r.static_max_displacement);
    std::fprintf(stderr, "mass %.7g kg, J = diag(%.8g, %.8g, %.8g) kg m^2 from %s\n", d.mass,
                 d.inertia(0, 0), d.inertia(1, 1), d.inertia(2, 2), r.mass_source.c_str());
    std::fprintf(stderr, "element masses: %.7g kg, J = diag(%.8g, %.8g, %.8g) kg m^2\n",
                 r.mass_elements, r.inertia_elements(0, 0), r.inertia_elements(1, 1),
                 r.inertia_elements(2, 2));
    if (r.mass_ccx_other > 0)
      std::fprintf(stderr, "  of which %.7g kg from ccx's EMAS of the %s elements\n",
                   r.mass_ccx_other, r.ccx_mass_types.c_str());
    std::printf("%5s %12s\n", "mode", "f [Hz]");
    for (int k = 0; k < std::min<int>(d.omega.size(), 20); ++k)
      std::printf("%5d %12.6f\n", k + 1, d.omega[k] / (2 * sail::kPi));
    const sail::ModalModel model = sail::ModalModel::fromData(d, deck);
    sail::writeModalModel(model, out);
    std::cerr << "wrote " << out << " (" << d.omega.size() << " modes)\n";
  } catch (const std::exception& e) {
    std::cerr << "fem_import: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  sail::cli::Tool tool("fem_import", "fem_import --calculix DECK.inp --out MODEL.h5 [options]",
                       kDescription);
  std::string deck, out;
  sail::CalculixImportOptions o;
  addOptions(tool.app(), o, deck, out);
  tool.deprecate("--keep", "--ccx-keep");
  return tool.run(argc, argv, [&] {
    o.command_line = tool.commandLine();
    o.membrane_sets.erase(std::remove(o.membrane_sets.begin(), o.membrane_sets.end(), ""),
                          o.membrane_sets.end());
    if (o.results_base.empty()) {
      try {
        sail::calculixScratchParent(o.scratch_parent, o.keep_scratch);
      } catch (const sail::IoError& e) {
        throw sail::UsageError(std::string(o.scratch_parent.empty() ? "" : "--scratch: ") +
                               e.what());
      }
    }
    return importModel(deck, out, o);
  });
}
