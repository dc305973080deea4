// Permeability that follows fracture: each cell's tensor is the rock's (matrix) tensor plus what
// its opened joints carry (issue 5, docs/design.md "Flow": k(x) "+ damage").
//
// Cubic law (the default). A crack of aperture w between parallel plates carries, per unit
// thickness, the flow rate q = -(w^3 / (12 mu)) dp/ds along it (the parallel-plate or "cubic"
// law; Witherspoon et al. 1980): a transmissivity T = w^3/12 [m^3]. Smeared over the cells on
// either side of the joint (half to each), a joint of reference length L and direction t adds
//     k_c = (L/2) <w^3> / (12 A) t (x) t                                              (C1)
// to a cell of area A, <w^3> the mean of the cube of the opening along the joint. The opening is
// linear between the joint's two ends (the FDEM's node pairs), w = max(0, delta), so
//     <w^3> = (w_0 + w_1)(w_0^2 + w_1^2) / 4                    both ends open,
//     <w^3> = w_0^4 / (4 (w_0 - delta_1))                        end 1 closed (delta_1 < 0 < w_0).
// Why (C1) is exact for a straight crack: with k_c only along t, the cells' flux along the crack
// at a uniform gradient dp/ds is (1/L) \int_cells k_c dA dp/ds / mu = T dp/ds / mu, whatever the
// shape of the triangles; a crack between two pressure reservoirs has exactly that linear p, which
// P1 represents. So a single opened crack reproduces the parallel-plate flow rate up to the flow
// through the matrix (tests/test_coupling.cpp).
//
// Damage law (option). k = k_matrix exp(beta D) isotropically, D the largest damage of the cell's
// joint ends (1 when broken): a smooth rise that needs no opening, for comparison.
//
// Both are capped: the added part is scaled so that the cell's largest eigenvalue stays <= k_max
// (a crack opened by a loose fragment would otherwise carry k ~ w^3/h without bound, and one
// cell of extreme contrast costs the iterative solvers their convergence).
//
// Only damaged or broken joints count: an intact joint's opening is the penalty's elastic
// compliance, already part of the rock's permeability.
#pragma once
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "physics/fdem/joint.hpp"

namespace breakout::coupling {

enum class FractureKLaw { None, Cubic, Damage };

// Mean of max(0, w)^3 along a joint whose opening is linear from d0 to d1 (see the header).
inline double MeanCubedOpening(double d0, double d1) {
  if (d0 < d1) std::swap(d0, d1);  // d0 >= d1
  if (d0 <= 0) return 0.0;
  if (d1 >= 0) return 0.25 * (d0 + d1) * (d0 * d0 + d1 * d1);
  return 0.25 * d0 * d0 * d0 * d0 / (d0 - d1);  // open over the fraction d0 / (d0 - d1)
}

// The end openings (x_two - x_one) . n of a joint at positions x, with the normal of the joint
// kernels (joint.hpp): n from the mean current edge direction.
inline void JointEndOpenings(const fdem::Joint& J, const double* x, double& d0, double& d1) {
  const double tx = 0.5 * (x[2 * J.b1] - x[2 * J.a1] + x[2 * J.b2] - x[2 * J.a2]);
  const double ty = 0.5 * (x[2 * J.b1 + 1] - x[2 * J.a1 + 1] + x[2 * J.b2 + 1] - x[2 * J.a2 + 1]);
  const double L = std::sqrt(tx * tx + ty * ty), nx = ty / L, ny = -tx / L;
  d0 = (x[2 * J.a2] - x[2 * J.a1]) * nx + (x[2 * J.a2 + 1] - x[2 * J.a1 + 1]) * ny;
  d1 = (x[2 * J.b2] - x[2 * J.b1]) * nx + (x[2 * J.b2 + 1] - x[2 * J.b1 + 1]) * ny;
}

struct FractureKInput {
  FractureKLaw law = FractureKLaw::Cubic;
  double kMax = 1e-9;      // cap on a cell's largest eigenvalue [m^2]
  double damageBeta = 0;   // damage law: k = k_m exp(beta D)
  std::size_t joints = 0;
  const fdem::Joint* joint = nullptr;
  const std::int32_t* jointElements = nullptr;  // 2 per joint: the cells on either side
  const double* damage = nullptr;               // 2 per joint: D_max of each end
  const std::uint8_t* broken = nullptr;         // per joint: bits of the broken ends
  const double* x = nullptr;                    // current node positions (the openings)
  const double* x0 = nullptr;                   // reference node positions (t and L: the flow mesh)
  const double* cellArea = nullptr;             // reference area per cell [m^2]
  const double* matrix = nullptr;               // kxx, kyy, kxy per cell: the rock's tensor
  const std::uint8_t* cellRemoved = nullptr;    // optional, per cell: in the cavity (its joints
                                                // are the cavity wall, not cracks)
};

// Largest eigenvalue of the symmetric tensor (kxx, kyy, kxy).
inline double LargestEigenvalue(const double* k) {
  const double m = 0.5 * (k[0] + k[1]), d = 0.5 * (k[0] - k[1]);
  return m + std::sqrt(d * d + k[2] * k[2]);
}

// Largest |eigenvalue| of the symmetric tensor (kxx, kyy, kxy): its spectral norm.
inline double SpectralNorm(const double* k) {
  const double m = 0.5 * (k[0] + k[1]), d = 0.5 * (k[0] - k[1]), r = std::sqrt(d * d + k[2] * k[2]);
  return std::fabs(m) + r;
}

// Writes the tensor (3 per cell) of `cells` cells into out: the matrix plus the fracture part of
// the law, capped. Returns the number of cells whose tensor was capped. The joints of cells
// marked in cellRemoved are skipped (the cavity wall, not cracks).
inline std::size_t FracturePermeability(const FractureKInput& in, std::size_t cells, std::vector<double>& out) {
  out.assign(in.matrix, in.matrix + 3 * cells);
  std::vector<double> added(3 * cells, 0.0);
  if (in.law == FractureKLaw::Cubic) {
    for (std::size_t j = 0; j < in.joints; ++j) {
      if (in.damage[2 * j] <= 0 && in.damage[2 * j + 1] <= 0 && !in.broken[j]) continue;
      if (in.cellRemoved && (in.cellRemoved[in.jointElements[2 * j]] || in.cellRemoved[in.jointElements[2 * j + 1]]))
        continue;
      const fdem::Joint& J = in.joint[j];
      double d0, d1;
      JointEndOpenings(J, in.x, d0, d1);
      const double w3 = MeanCubedOpening(d0, d1);
      if (!(w3 > 0) || !std::isfinite(w3)) continue;  // closed, or faces turned half a turn apart (no normal)
      const double tx = in.x0[2 * J.b1] - in.x0[2 * J.a1], ty = in.x0[2 * J.b1 + 1] - in.x0[2 * J.a1 + 1];
      const double L = std::sqrt(tx * tx + ty * ty), ux = tx / L, uy = ty / L;
      for (int side = 0; side < 2; ++side) {
        const std::int32_t c = in.jointElements[2 * j + side];
        const double k = 0.5 * L * w3 / (12.0 * in.cellArea[c]);  // (C1)
        added[3 * c] += k * ux * ux, added[3 * c + 1] += k * uy * uy, added[3 * c + 2] += k * ux * uy;
      }
    }
  } else if (in.law == FractureKLaw::Damage) {
    std::vector<double> D(cells, 0.0);
    for (std::size_t j = 0; j < in.joints; ++j) {
      const double d = in.broken[j] ? 1.0 : std::max(in.damage[2 * j], in.damage[2 * j + 1]);
      for (int side = 0; side < 2; ++side) {
        const std::int32_t c = in.jointElements[2 * j + side];
        D[c] = std::max(D[c], d);
      }
    }
    for (std::size_t c = 0; c < cells; ++c) {
      const double f = std::expm1(in.damageBeta * D[c]);  // k_m (exp(beta D) - 1) added
      for (int i = 0; i < 3; ++i) added[3 * c + i] = f * in.matrix[3 * c + i];
    }
  }
  std::size_t capped = 0;
  for (std::size_t c = 0; c < cells; ++c) {
    double* k = &out[3 * c];
    const double* a = &added[3 * c];
    if (a[0] == 0 && a[1] == 0 && a[2] == 0) continue;
    const double total[3] = {k[0] + a[0], k[1] + a[1], k[2] + a[2]};
    double s = 1.0;
    if (LargestEigenvalue(total) > in.kMax) {  // scale the added part: k_m + s a has eigenvalue k_max
      double lo = 0, hi = 1;                   // (monotone in s: bisection, 50 halvings)
      for (int it = 0; it < 50; ++it) {
        const double m = 0.5 * (lo + hi), t[3] = {k[0] + m * a[0], k[1] + m * a[1], k[2] + m * a[2]};
        (LargestEigenvalue(t) > in.kMax ? hi : lo) = m;
      }
      s = lo, ++capped;
    }
    for (int i = 0; i < 3; ++i) k[i] += s * a[i];
  }
  return capped;
}

}  // namespace breakout::coupling
