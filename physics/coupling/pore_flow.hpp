// Where the FDEM's pore pressure comes from (-couple_flow): a small header so that the options of
// the application and the coupling share one enum.
#pragma once

namespace breakout::coupling {

enum class PoreFlow {
  Thiem,       // the analytic radial field (no solve)
  DarcyOnce,   // one Darcy solve before the mechanics (one-way)
  Darcy,       // two-way: re-solved as the cavity and the cracks change
  DarcyTight,  // two-way, re-solved whenever anything changed (the tightly coupled reference)
};

// The option's value for a mode ("thiem", "darcy_once", "darcy", "darcy_tight").
inline const char* PoreFlowName(PoreFlow f) {
  switch (f) {
    case PoreFlow::Thiem: return "thiem";
    case PoreFlow::DarcyOnce: return "darcy_once";
    case PoreFlow::Darcy: return "darcy";
    case PoreFlow::DarcyTight: return "darcy_tight";
  }
  return "?";
}

}  // namespace breakout::coupling
