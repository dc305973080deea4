// The FDEM's damping for quasi-static loading (docs/design.md, Damping): none, the report's
// viscous 2 mu_d D, or Cundall's local non-viscous damping. A small header so that the
// application's options hold the physics' enum.
#pragma once

namespace breakout::fdem {

enum class Damping { None, Viscous, Local };

// The option's value (-fdem_damping none | viscous | local).
inline const char* DampingName(Damping d) { return d == Damping::None ? "none" : d == Damping::Viscous ? "viscous" : "local"; }

}  // namespace breakout::fdem
