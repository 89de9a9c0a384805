#include "sail/fem_export/fem_convergence.h"

#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "sail/fem_export/fem_compare.h"
#include "sail/fem_export/sail_fem.h"
#include "sail/geometry/constants.h"
#include "sail/common/errors.h"

namespace sail {

ConvergenceStudy runConvergenceStudy(SailDescription sail, int modes, int levels,
                                     const ExportOptions& base, double tol,
                                     const std::function<void(const std::string&)>& log) {
  if (levels < 2 || levels > 3)
    throw sail::InputError("convergence: levels = " + std::to_string(levels) +
                           " out of range [2, 3]");
  ConvergenceStudy st;
  st.tol = tol;
  const int n = sail.membrane.divisions;
  if (!(sail.corner_force_scale > 0)) sail.corner_force_scale = buildSailFem(sail).prestress.c;
  st.c = sail.corner_force_scale;
  std::vector<ModalModelData> models;
  for (int L = 1; L <= levels; ++L) {
    sail.membrane.divisions = L * n;
    st.divisions.push_back(L * n);
    if (log) log("convergence: " + std::to_string(L * n) + " divisions at c = " + sail::formatNumber(st.c) + " N/m...");
    ExportOptions o = base;
    o.selection = ModeSelection::Count;
    o.static_correction = false;
    o.modes = L == 1 ? modes : modes + 20;  // spare modes so that reordered ones still pair
    models.push_back(exportSailModalModel(buildSailFem(sail), o).data);
  }
  st.f.assign(levels, Eigen::VectorXd::Constant(modes, NAN));
  st.mac.assign(levels, Eigen::VectorXd::Ones(modes));
  st.f[0] = models[0].omega / (2 * sail::kPi);
  for (int L = 1; L < levels; ++L) {
    const ModelComparison c = compareModalModels(models[0], models[L]);
    for (int k = 0; k < modes; ++k)
      if (c.pair[k] >= 0) {
        st.f[L][k] = c.f_b[c.pair[k]];
        st.mac[L][k] = c.pair_mac[k];
      }
  }
  st.f_extrapolated.resize(modes);
  st.order.resize(modes);
  for (int k = 0; k < modes; ++k) {
    std::vector<double> h, f;
    for (int L = 0; L < levels; ++L) {
      h.push_back(1.0 / (L + 1));
      f.push_back(st.f[L][k]);
    }
    double p = 2;
    st.f_extrapolated[k] = richardsonExtrapolate(h, f, 2.0, &p);
    st.order[k] = p;
    const double change = std::abs(f[levels - 1] - f[levels - 2]) / f[levels - 1];
    if (!(change <= tol)) st.unconverged.push_back(k);
  }
  return st;
}

std::string formatConvergenceStudy(const ConvergenceStudy& s) {
  std::ostringstream os;
  char buf[256];
  const int levels = static_cast<int>(s.divisions.size());
  std::snprintf(buf, sizeof buf, "mesh convergence at fixed c = %.7g N/m (modes paired by MAC with the %d-division mesh)\n", s.c, s.divisions[0]);
  os << buf << " mode";
  for (int d : s.divisions) {
    std::snprintf(buf, sizeof buf, " %9s", ("f(" + std::to_string(d) + ")").c_str());
    os << buf;
  }
  for (int L = 1; L < levels; ++L) {
    std::snprintf(buf, sizeof buf, " %8s", ("d" + std::to_string(L)).c_str());
    os << buf;
  }
  os << "   f_extrap     p  MAC_last\n";
  for (int k = 0; k < s.f[0].size(); ++k) {
    std::snprintf(buf, sizeof buf, "%5d", k + 1);
    os << buf;
    for (int L = 0; L < levels; ++L) {
      std::snprintf(buf, sizeof buf, " %9.6f", s.f[L][k]);
      os << buf;
    }
    for (int L = 1; L < levels; ++L) {
      std::snprintf(buf, sizeof buf, " %+7.2f%%", 100 * (s.f[L][k] - s.f[L - 1][k]) / s.f[L - 1][k]);
      os << buf;
    }
    std::snprintf(buf, sizeof buf, " %10.6f %5.2f %8.3f\n", s.f_extrapolated[k], s.order[k],
                  s.mac[levels - 1][k]);
    os << buf;
  }
  if (!s.unconverged.empty()) {
    os << "warning: " << s.unconverged.size() << " of " << s.f[0].size()
       << " kept modes change by more than " << 100 * s.tol << " % between "
       << s.divisions[levels - 2] << " and " << s.divisions[levels - 1]
       << " divisions (not converged):";
    for (size_t i = 0; i < s.unconverged.size() && i < 40; ++i) os << ' ' << s.unconverged[i] + 1;
    os << "\n";
  }
  return os.str();
}

}  // namespace sail
