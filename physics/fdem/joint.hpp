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
inline void JointForcesOneByOne(std::size_t begin, std::size_t end, const Joint* joints, const JointMaterial& m,
                                const double* x, double* f) {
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

// JointForcesOneByOne in chunks of 64 joints: the gather and the square root joint by joint, both
// ends' forces in vector lanes (`#pragma omp simd`), then the scatter in the joints' order. The same
// operations in the same order on every value (and no FMA contraction): the forces are
// JointForcesOneByOne's bit for bit (test JointLaw.ChunkedElasticJointForcesEqualOneByOneBitForBit).
inline constexpr std::size_t kJointChunk = 64;  // joints per chunk, here and in laws/munjiza_mixed.hpp
inline void JointForces(std::size_t begin, std::size_t end, const Joint* joints, const JointMaterial& material,
                        const double* x, double* f) {
  constexpr std::size_t kChunk = kJointChunk;
  const JointMaterial m = material;  // a local copy: the lanes read it without reloads
  const double peak = m.pn / (2.0 * m.ft);
  alignas(64) double dx0[kChunk], dy0[kChunk], dx1[kChunk], dy1[kChunk], tx[kChunk], ty[kChunk], len[kChunk], hc[kChunk];
  alignas(64) double fx0[kChunk], fy0[kChunk], fx1[kChunk], fy1[kChunk];
  for (std::size_t j0 = begin; j0 < end; j0 += kChunk) {
    const std::size_t n = std::min(kChunk, end - j0);
    for (std::size_t i = 0; i < n; ++i) {  // (std::sqrt with errno stays out of the lanes)
      const Joint& J = joints[j0 + i];
      const double xa1 = x[2 * J.a1], ya1 = x[2 * J.a1 + 1], xb1 = x[2 * J.b1], yb1 = x[2 * J.b1 + 1];
      const double xa2 = x[2 * J.a2], ya2 = x[2 * J.a2 + 1], xb2 = x[2 * J.b2], yb2 = x[2 * J.b2 + 1];
      tx[i] = 0.5 * (xb1 - xa1 + xb2 - xa2), ty[i] = 0.5 * (yb1 - ya1 + yb2 - ya2);
      len[i] = std::sqrt(tx[i] * tx[i] + ty[i] * ty[i]);
      dx0[i] = xa2 - xa1, dy0[i] = ya2 - ya1, dx1[i] = xb2 - xb1, dy1[i] = yb2 - yb1, hc[i] = J.h;
    }
#pragma omp simd
    for (std::size_t i = 0; i < n; ++i) {
      const double L = len[i], invL = 1.0 / L, invH = 1.0 / hc[i];
      const double ux = tx[i] * invL, uy = ty[i] * invL, nx = uy, ny = -ux;
      const double w = 0.5 * L, kn = w * m.pn * invH, kt = w * m.pt * invH, rscale = peak * invH;
      const double delta0 = dx0[i] * nx + dy0[i] * ny, slip0 = dx0[i] * ux + dy0[i] * uy;
      const double delta1 = dx1[i] * nx + dy1[i] * ny, slip1 = dx1[i] * ux + dy1[i] * uy;
      const double q0 = delta0 * rscale, q1 = delta1 * rscale;
      const double r0 = 1.0 < q0 ? 1.0 : q0, r1 = 1.0 < q1 ? 1.0 : q1;  // std::min, written out for the lanes
      const double fn0 = delta0 < 0 ? kn * delta0 : w * m.ft * r0 * (2.0 - r0), ft0 = kt * slip0;
      const double fn1 = delta1 < 0 ? kn * delta1 : w * m.ft * r1 * (2.0 - r1), ft1 = kt * slip1;
      fx0[i] = fn0 * nx + ft0 * ux, fy0[i] = fn0 * ny + ft0 * uy;
      fx1[i] = fn1 * nx + ft1 * ux, fy1[i] = fn1 * ny + ft1 * uy;
    }
    for (std::size_t i = 0; i < n; ++i) {
      const Joint& J = joints[j0 + i];
      f[2 * J.a1] += fx0[i], f[2 * J.a1 + 1] += fy0[i];
      f[2 * J.a2] -= fx0[i], f[2 * J.a2 + 1] -= fy0[i];
      f[2 * J.b1] += fx1[i], f[2 * J.b1 + 1] += fy1[i];
      f[2 * J.b2] -= fx1[i], f[2 * J.b2 + 1] -= fy1[i];
    }
  }
}

}  // namespace breakout::fdem
