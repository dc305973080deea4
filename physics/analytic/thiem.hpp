// Thiem (1906): steady radial flow to a well in a homogeneous annulus R_w <= r <= R_o
// (report eqs. 1.2.1.1-1.2.1.10, with the gradient as corrected in docs/design.md
// "Governing equations"):
//   p(r)     = P_o - (P_o - P_w) ln(r / R_o) / ln(R_w / R_o)
//   dp/dr    = (P_o - P_w) / (r ln(R_o / R_w))
//   Q (into the well, per unit thickness) = 2 pi k (P_o - P_w) / (mu ln(R_o / R_w))
#pragma once
#include <petscsys.h>

#include <cmath>

namespace breakout::analytic {

struct Thiem {
  double R_w = 0.5, R_o = 3.0, P_w = 0.0, P_o = 1e6, k = 1e-13, mu = 1e-3;

  // P_w = P_o: the uniform field, also at r = 0 (a solid specimen's centre; 0 * ln 0 would be NaN).
  double pressure(double r) const {
    return P_o == P_w ? P_o : P_o - (P_o - P_w) * std::log(r / R_o) / std::log(R_w / R_o);
  }
  double dpdr(double r) const { return P_o == P_w ? 0.0 : (P_o - P_w) / (r * std::log(R_o / R_w)); }
  double flowRate() const { return 2.0 * M_PI * k * (P_o - P_w) / (mu * std::log(R_o / R_w)); }

  // PETSc pointwise form (ctx: const Thiem*), for boundary data and error norms.
  static PetscErrorCode Pressure(PetscInt, PetscReal, const PetscReal x[], PetscInt, PetscScalar* u, void* ctx) {
    const auto* t = static_cast<const Thiem*>(ctx);
    u[0] = t->pressure(std::hypot(x[0], x[1]));
    return 0;
  }
};

}  // namespace breakout::analytic
