// fem_import: a CalculiX deck (or an existing run's .dat/.frd) -> modal model file (HDF5).
// See docs/calculix.md.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <string>

#include "sail/fem_export/fem_calculix.h"
#include "sail/modal_model/modal_model.h"
#include "sail/geometry/constants.h"
#include "sail/common/errors.h"

namespace {

const char* kUsage =
    "usage: fem_import --calculix DECK.inp --out MODEL.h5 [options]\n"
    "\n"
    "Runs ccx (CalculiX 2.20) on DECK.inp in a private scratch folder, or reads the results\n"
    "of a run already made (--results BASE: BASE.dat and BASE.frd), and writes the modal model\n"
    "contract (docs/modal_model.md) in SI units. Deck requirements: docs/calculix.md.\n"
    "A deck with *INITIAL CONDITIONS, TYPE=STRESS whose static step prints S (and U) gets\n"
    "its imposed pre-stress checked against that step (printed; a warning if it changed).\n"
    "\n"
    "options:\n"
    "  --calculix DECK.inp   the deck (required: sets, elements and steps are read from it)\n"
    "  --out MODEL.h5        output model file (required; written atomically)\n"
    "  --results BASE        use BASE.dat / BASE.frd instead of running ccx\n"
    "  --time-unit S         seconds per deck time unit (default 1; 100 for the decks that\n"
    "                        fem_export --solver calculix writes)\n"
    "  --thickness-scale F   t'/t of an equivalent-thickness membrane (recorded; with\n"
    "                        E' = E t/t' and rho' = rho t/t' no result depends on it)\n"
    "  --modes N             elastic modes kept (default: all that ccx computed)\n"
    "  --vane-area M2        vane area A_v written to the model (default 112.5)\n"
    "  --membrane-sets A,B   element sets loaded by SRP (default: all membrane elements)\n"
    "  --mass-source S       matrix | elements | auto (default auto: the ccx mass matrix when\n"
    "                        the deck is free-free, else the element masses)\n"
    "  --rigid-tol X         the r <= 6 lowest modes are rigid when their |lambda| is below\n"
    "                        X times the next one's (default 1e-3)\n"
    "  --ccx PROGRAM         CalculiX executable (default ccx)\n"
    "  --scratch DIR         parent of the private run folder (default $TMPDIR or /tmp)\n"
    "  --keep                keep the run folder\n"
    "  --help                this text\n";

[[noreturn]] void usageError(const std::string& msg) {
  std::cerr << "fem_import: " << msg << "\n(run fem_import --help for usage)\n";
  std::exit(2);
}

double parseNumber(const std::string& opt, const std::string& v, bool allow_zero) {
  try {
    size_t pos = 0;
    const double x = std::stod(v, &pos);
    if (pos != v.size() || !std::isfinite(x) || x < 0 || (!allow_zero && x == 0))
      throw sail::InputError("range");
    return x;
  } catch (const std::exception&) {
    usageError(opt + " '" + v + "': expected a " + (allow_zero ? "non-negative" : "positive") +
               " number");
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::string deck, out;
  sail::CalculixImportOptions o;
  for (int i = 0; i < argc; ++i) o.command_line += (i ? " " : "") + std::string(argv[i]);
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) usageError(a + " needs a value");
      return argv[++i];
    };
    if (a == "--help" || a == "-h") {
      std::cout << kUsage;
      return 0;
    } else if (a == "--calculix") deck = value();
    else if (a == "--out") out = value();
    else if (a == "--results") o.results_base = value();
    else if (a == "--time-unit") o.time_unit = parseNumber(a, value(), false);
    else if (a == "--thickness-scale") o.thickness_scale = parseNumber(a, value(), false);
    else if (a == "--modes") {
      const double m = parseNumber(a, value(), true);
      if (m != std::floor(m) || m > 1e6) usageError("--modes: expected an integer in [0, 1000000]");
      o.modes = static_cast<int>(m);
    } else if (a == "--vane-area") o.vane_area = parseNumber(a, value(), false);
    else if (a == "--membrane-sets") {
      std::stringstream ss(value());
      std::string s;
      while (std::getline(ss, s, ',')) if (!s.empty()) o.membrane_sets.push_back(s);
    } else if (a == "--mass-source") {
      const std::string v = value();
      if (const auto m = sail::massSources().find(v)) o.mass_source = *m;
      else usageError("--mass-source: " + sail::notOneOf(v, sail::massSources().names()));
    } else if (a == "--rigid-tol") o.rigid_tol = parseNumber(a, value(), false);
    else if (a == "--ccx") o.ccx = value();
    else if (a == "--scratch") o.scratch_parent = value();
    else if (a == "--keep") o.keep_scratch = true;
    else usageError("unknown option '" + a + "'");
  }
  if (deck.empty()) usageError("--calculix DECK.inp is required");
  if (out.empty()) usageError("--out MODEL.h5 is required");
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
