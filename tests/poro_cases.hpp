// The bonded verification cases of the thick-walled cylinder (report 3.5), shared by the static FE
// and the FDEM tests: Lamé (case b: confinement only) and the poroelastic cylinder with a pore
// pressure (case a: P_o only; case c: both), each in the effective and total conventions.
#pragma once
#include "physics/analytic/elasticity.hpp"

namespace breakout::test {

struct PoroCase {
  const char* name;
  double P_o, confinement;  // [Pa]
  analytic::TractionConvention convention;
};

inline const PoroCase kPoroCases[] = {
    {"Lame (case b)", 0.0, 1e6, analytic::TractionConvention::Effective},
    {"poro case a, effective", 1e6, 0.0, analytic::TractionConvention::Effective},
    {"poro case a, total", 1e6, 0.0, analytic::TractionConvention::Total},
    {"poro case c, effective", 1e6, 1e6, analytic::TractionConvention::Effective},
    {"poro case c, total", 1e6, 1e6, analytic::TractionConvention::Total},
};

}  // namespace breakout::test
