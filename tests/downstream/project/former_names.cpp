// Links two components by their former target names (sail::control, sail::fem), which the
// installed package keeps as aliases of sail::controllers_core and sail::fem_export, and
// includes one header by its former path (sail/vane_allocation.h, now
// sail/controllers/vane_allocation.h; the installed forwarding header prints a message).
// Deprecated (README): kept for one release, then removed together with this program.
// Exit code 0 when both libraries answer: the side read back, and a zero-force allocation
// with the Sun along the vane normal's K axis achieving (close to) zero lateral force.
#include <sail/fem_export/sail_description.h>
#include <sail/vane_allocation.h>

#include <cmath>
#include <iostream>

int main() try {
  const sail::SailDescription d = sail::parseSailDescription("sail: {side: 120.0}\n", "inline");
  sail::VaneAllocator allocator;
  const sail::VaneSolution s = allocator.solveCold({1, 0, 0}, {0, 0});
  const bool ok = d.side == 120.0 && s.lateral.norm() < 1e-9;
  std::cout << "side " << d.side << " m, zero-force allocation residual " << s.lateral.norm()
            << " N\n";
  return ok ? 0 : 1;
} catch (const std::exception& e) {
  std::cerr << "downstream_former_names: " << e.what() << '\n';
  return 1;
}
