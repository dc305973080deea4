// Joint (cohesive) elements between the coincident edges of two neighbouring triangles, intact
// pre-peak law of docs/design.md "Joint element" (Munjiza 2004; Mahabadi et al. 2012):
//   opening delta >= 0:  sigma = f_t [2 delta/delta_t - (delta/delta_t)^2],  delta_t = 2 h f_t / p_n
//                        (initial stiffness p_n / h); held at f_t past delta_t (softening and
//                        breakage belong to the fracture law, issue 4)
//   closing delta < 0:   sigma = p_n delta / h (the normal penalty resists interpenetration)
//   slip s:              tau = p_t s / h (intact: no shear strength limit yet)
// h is the joint's characteristic length (here the mean size of its two triangles). The opening
// and slip are evaluated at the two ends of the joint and integrated with the trapezoidal rule
// (each end carries half of the current edge length), which for the linear penalty regime gives
// node-to-node springs of stiffness p L / (2h).
#pragma once
#include <cmath>
#include <cstddef>
#include <algorithm>
#include <cstdint>

namespace breakout::fdem {

struct JointMaterial {
  double pn = 0, pt = 0, ft = 0;  // normal and tangential penalties [Pa], tensile strength [Pa]
};

// Per joint: nodes a1, b1 (the edge a->b of triangle 1, counter-clockwise in triangle 1), then the
// coincident nodes a2, b2 of triangle 2 (a2 at a1, b2 at b1); and its characteristic length h.
struct Joint {
  std::int32_t a1, b1, a2, b2;
  double h;
};

inline double JointNormalStress(const JointMaterial& m, double h, double delta) {
  if (delta < 0) return m.pn * delta / h;
  const double dt = 2.0 * h * m.ft / m.pn;
  if (delta >= dt) return m.ft;
  const double r = delta / dt;
  return m.ft * (2.0 * r - r * r);
}

// Energy stored per unit length at one end of a joint: the integral of the normal law over the
// opening plus the tangential penalty energy.
inline double JointEndEnergy(const JointMaterial& m, double h, double delta, double slip) {
  double W = 0.5 * m.pt * slip * slip / h;
  if (delta < 0) return W + 0.5 * m.pn * delta * delta / h;
  const double dt = 2.0 * h * m.ft / m.pn, d = std::min(delta, dt);
  W += m.ft * (d * d / dt - d * d * d / (3 * dt * dt));
  return W + (delta > dt ? m.ft * (delta - dt) : 0.0);
}

// Sum over the two ends of a joint of (L/2) endEnergy(delta, slip): the trapezoidal rule of the
// forces, with the mean edge direction u, the normal n = (u_y, -u_x) and the end openings and
// slips (x_two - x_one).n, .u. The energies of every joint law go through it (not hot).
template <class EndEnergy>
inline double JointEnergy(const Joint& J, const double* x, EndEnergy endEnergy) {
  const double tx = 0.5 * (x[2 * J.b1] - x[2 * J.a1] + x[2 * J.b2] - x[2 * J.a2]);
  const double ty = 0.5 * (x[2 * J.b1 + 1] - x[2 * J.a1 + 1] + x[2 * J.b2 + 1] - x[2 * J.a2 + 1]);
  const double L = std::sqrt(tx * tx + ty * ty), ux = tx / L, uy = ty / L, nx = uy, ny = -ux;
  const std::int32_t one[2] = {J.a1, J.b1}, two[2] = {J.a2, J.b2};
  double W = 0;
  for (int k = 0; k < 2; ++k) {
    const double dx = x[2 * two[k]] - x[2 * one[k]], dy = x[2 * two[k] + 1] - x[2 * one[k] + 1];
    W += 0.5 * L * endEnergy(k, dx * nx + dy * ny, dx * ux + dy * uy);
  }
  return W;
}

// Strain energy of joints [begin, end) (same trapezoidal rule as the forces).
inline double JointStrainEnergy(std::size_t begin, std::size_t end, const Joint* joints, const JointMaterial& m,
                                const double* x) {
  double W = 0;
  for (std::size_t j = begin; j < end; ++j)
    W += JointEnergy(joints[j], x, [&](int, double delta, double slip) { return JointEndEnergy(m, joints[j].h, delta, slip); });
  return W;
}

// Adds the joint forces of joints [begin, end) to f (2 per node). The hot loop: JointNormalStress
// written branch-free (opening and closing are selected, not branched on: the sign of the
// opening of an intact joint flips with every vibration, and mispredicted branches measured 1.5x
// slower, bench/fdem_bench), one division per joint.
inline void JointForces(std::size_t begin, std::size_t end, const Joint* joints, const JointMaterial& m, const double* x,
                        double* f) {
  const double peak = m.pn / (2.0 * m.ft);  // 1/delta_t = p_n / (2 h f_t), times h
  for (std::size_t j = begin; j < end; ++j) {
    const Joint& J = joints[j];
    // Current edge direction: the mean of the two coincident edges.
    const double tx = 0.5 * (x[2 * J.b1] - x[2 * J.a1] + x[2 * J.b2] - x[2 * J.a2]);
    const double ty = 0.5 * (x[2 * J.b1 + 1] - x[2 * J.a1 + 1] + x[2 * J.b2 + 1] - x[2 * J.a2 + 1]);
    const double L = std::sqrt(tx * tx + ty * ty);  // (std::hypot is 3x slower here)
    const double invL = 1.0 / L, invH = 1.0 / J.h;  // two divisions per joint, multiplications after
    const double ux = tx * invL, uy = ty * invL;
    const double nx = uy, ny = -ux;  // outward normal of triangle 1's edge: towards triangle 2
    // Per unit opening, times the trapezoidal weight L/2 of an end: the penalties over h.
    const double w = 0.5 * L, kn = w * m.pn * invH, kt = w * m.pt * invH, rscale = peak * invH;
    const std::int32_t one[2] = {J.a1, J.b1}, two[2] = {J.a2, J.b2};
    for (int k = 0; k < 2; ++k) {
      const double dx = x[2 * two[k]] - x[2 * one[k]], dy = x[2 * two[k] + 1] - x[2 * one[k] + 1];
      const double delta = dx * nx + dy * ny, slip = dx * ux + dy * uy;
      const double r = std::min(delta * rscale, 1.0);           // delta / delta_t, held at the peak
      const double open = w * m.ft * r * (2.0 - r), closed = kn * delta;
      const double fn = delta < 0 ? closed : open, ft = kt * slip;  // a select, not a branch
      const double fx = fn * nx + ft * ux, fy = fn * ny + ft * uy;
      f[2 * one[k]] += fx, f[2 * one[k] + 1] += fy;  // pulled towards triangle 2 when open
      f[2 * two[k]] -= fx, f[2 * two[k] + 1] -= fy;
    }
  }
}

}  // namespace breakout::fdem
