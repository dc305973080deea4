// Pointwise kernels of static plane-strain elasticity with a seepage body force, for the FE
// path (PetscFE, snes ex17 style). Field 0: displacement u (2 components).
//   effective stress  s' = lambda tr(eps) I + 2 G eps,   eps = sym grad u
//   equilibrium       div s' + f = 0,  f = -alpha grad p (docs/design.md "Governing equations")
// PETSc residual convention: int f0 . v + f1 : grad v, so f1 = s', f0 = -f = alpha grad p.
// Constants: see the Constant enum. The analytic Thiem gradient is evaluated at the quadrature
// point (dp/dr = (P_o - P_w)/(r ln(R_o/R_w)), radial), so the body force is exact.
#pragma once
#include <petscsys.h>

#include <cmath>

namespace breakout::elasticity {

enum Constant {
  kG = 0, kLambda, kAlpha, kPo, kPw, kRw, kRo, kWellTraction, kOuterTraction,
  kSx, kSy, kHole,  // Kirsch: far-field stresses (tension-positive) and hole radius
  kNumConstants
};

inline void f1_u(PetscInt dim, PetscInt, PetscInt, const PetscInt[], const PetscInt uOff_x[], const PetscScalar[],
                 const PetscScalar[], const PetscScalar u_x[], const PetscInt[], const PetscInt[], const PetscScalar[],
                 const PetscScalar[], const PetscScalar[], PetscReal, const PetscReal[], PetscInt,
                 const PetscScalar c[], PetscScalar f1[]) {
  const PetscScalar* g = &u_x[uOff_x[0]];  // g[i*dim + j] = du_i/dx_j
  const double G = PetscRealPart(c[kG]), L = PetscRealPart(c[kLambda]);
  const double tr = PetscRealPart(g[0] + g[dim + 1]);
  for (PetscInt i = 0; i < dim; ++i)
    for (PetscInt j = 0; j < dim; ++j) f1[i * dim + j] = G * (g[i * dim + j] + g[j * dim + i]) + (i == j ? L * tr : 0.0);
}

inline void g3_uu(PetscInt dim, PetscInt, PetscInt, const PetscInt[], const PetscInt[], const PetscScalar[],
                  const PetscScalar[], const PetscScalar[], const PetscInt[], const PetscInt[], const PetscScalar[],
                  const PetscScalar[], const PetscScalar[], PetscReal, PetscReal, const PetscReal[], PetscInt,
                  const PetscScalar c[], PetscScalar g3[]) {
  const double G = PetscRealPart(c[kG]), L = PetscRealPart(c[kLambda]);
  // d s'_ij / d (du_k/dx_l) = lambda d_ij d_kl + G (d_ik d_jl + d_il d_jk), stored in PETSc's
  // layout g3[((test component i * Nc + trial component k) * dim + test derivative j) * dim + l].
  for (PetscInt i = 0; i < dim; ++i)
    for (PetscInt j = 0; j < dim; ++j)
      for (PetscInt k = 0; k < dim; ++k)
        for (PetscInt l = 0; l < dim; ++l)
          g3[((i * dim + k) * dim + j) * dim + l] =
              (i == j && k == l ? L : 0.0) + G * ((i == k && j == l ? 1.0 : 0.0) + (i == l && j == k ? 1.0 : 0.0));
}

// f0 = alpha grad p with the analytic Thiem gradient.
inline void f0_u_thiem(PetscInt dim, PetscInt, PetscInt, const PetscInt[], const PetscInt[], const PetscScalar[],
                       const PetscScalar[], const PetscScalar[], const PetscInt[], const PetscInt[], const PetscScalar[],
                       const PetscScalar[], const PetscScalar[], PetscReal, const PetscReal x[], PetscInt,
                       const PetscScalar c[], PetscScalar f0[]) {
  const double r2 = x[0] * x[0] + x[1] * x[1];
  const double k = PetscRealPart(c[kAlpha]) * PetscRealPart(c[kPo] - c[kPw]) /
                   std::log(PetscRealPart(c[kRo]) / PetscRealPart(c[kRw]));  // alpha r dp/dr
  for (PetscInt d = 0; d < dim; ++d) f0[d] = k * x[d] / r2;
}

// f0 = alpha grad p with p the auxiliary field 0 (a Darcy pressure, P1 per cell: its gradient is
// constant in each cell, so the body force is that of the FDEM's per-element seepage force).
inline void f0_u_aux_pressure(PetscInt dim, PetscInt, PetscInt, const PetscInt[], const PetscInt[], const PetscScalar[],
                              const PetscScalar[], const PetscScalar[], const PetscInt[], const PetscInt aOff_x[],
                              const PetscScalar[], const PetscScalar[], const PetscScalar a_x[], PetscReal,
                              const PetscReal[], PetscInt, const PetscScalar c[], PetscScalar f0[]) {
  for (PetscInt d = 0; d < dim; ++d) f0[d] = c[kAlpha] * a_x[aOff_x[0] + d];
}

// Boundary pressure P on a label: the traction on the rock is t = -P n (n the outward normal of
// the rock), the weak form's boundary term is -t . v, so f0 = P n. P is the constant given.
template <int Which>
inline void f0_bd_pressure(PetscInt dim, PetscInt, PetscInt, const PetscInt[], const PetscInt[], const PetscScalar[],
                           const PetscScalar[], const PetscScalar[], const PetscInt[], const PetscInt[],
                           const PetscScalar[], const PetscScalar[], const PetscScalar[], PetscReal, const PetscReal[],
                           const PetscReal n[], PetscInt, const PetscScalar c[], PetscScalar f0[]) {
  for (PetscInt d = 0; d < dim; ++d) f0[d] = c[Which] * n[d];
}

// Exact Kirsch traction t = s(x) n on the outer boundary (hole pressure: kWellTraction), so that a
// finite plate reproduces the infinite-plate solution: f0 = -t.
inline void f0_bd_kirsch(PetscInt, PetscInt, PetscInt, const PetscInt[], const PetscInt[], const PetscScalar[],
                         const PetscScalar[], const PetscScalar[], const PetscInt[], const PetscInt[],
                         const PetscScalar[], const PetscScalar[], const PetscScalar[], PetscReal, const PetscReal x[],
                         const PetscReal n[], PetscInt, const PetscScalar c[], PetscScalar f0[]) {
  const double Sx = PetscRealPart(c[kSx]), Sy = PetscRealPart(c[kSy]), a = PetscRealPart(c[kHole]);
  const double Pi = PetscRealPart(c[kWellTraction]);
  const double r2 = x[0] * x[0] + x[1] * x[1], q = a * a / r2, t = std::atan2(x[1], x[0]);
  const double Sm = 0.5 * (Sx + Sy), Sd = 0.5 * (Sx - Sy), c2 = std::cos(2 * t), s2 = std::sin(2 * t);
  const double rr = Sm * (1 - q) + Sd * (1 - 4 * q + 3 * q * q) * c2 - Pi * q;
  const double tt = Sm * (1 + q) - Sd * (1 + 3 * q * q) * c2 + Pi * q;
  const double rt = -Sd * (1 + 2 * q - 3 * q * q) * s2;
  const double cs = std::cos(t), sn = std::sin(t);
  const double sxx = rr * cs * cs + tt * sn * sn - 2 * rt * sn * cs, syy = rr * sn * sn + tt * cs * cs + 2 * rt * sn * cs;
  const double sxy = (rr - tt) * sn * cs + rt * (cs * cs - sn * sn);
  f0[0] = -(sxx * n[0] + sxy * n[1]);
  f0[1] = -(sxy * n[0] + syy * n[1]);
}

// Far-field stresses as tractions on the sides of a square: t = diag(S_x, S_y) n.
inline void f0_bd_farfield(PetscInt, PetscInt, PetscInt, const PetscInt[], const PetscInt[], const PetscScalar[],
                           const PetscScalar[], const PetscScalar[], const PetscInt[], const PetscInt[],
                           const PetscScalar[], const PetscScalar[], const PetscScalar[], PetscReal, const PetscReal[],
                           const PetscReal n[], PetscInt, const PetscScalar c[], PetscScalar f0[]) {
  f0[0] = -c[kSx] * n[0];
  f0[1] = -c[kSy] * n[1];
}

}  // namespace breakout::elasticity
