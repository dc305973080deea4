// A bonded (shared-node) FDEM continuum of constant-strain triangles with the explicit central-
// difference update (velocities at half steps):
//   v_{n+1/2} = v_{n-1/2} + dt M^{-1} (f_int(x_n, v_{n-1/2}) + f_ext),   x_{n+1} = x_n + dt v_{n+1/2}
// State in contiguous arrays built once. The critical step is 2/omega_max, omega_max^2 the largest
// eigenvalue of M^{-1} K, found by power iteration on the linearised internal force (the element
// eigenvalue bound would be safe but pessimistic; docs/design.md "Time step" asks for the step to
// be computed).
#pragma once
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "physics/fdem/cst.hpp"

namespace breakout::fdem {

class ExplicitContinuum {
 public:
  // nodes: 2 per node; triangles: 3 per element, counter-clockwise. Returns an error message
  // (empty when fine) that names the first inverted element and its coordinates.
  std::string init(const std::vector<double>& nodes, const std::vector<std::int32_t>& triangles, const CstMaterial& m,
                   double rho) {
    x0_ = nodes;
    x_ = nodes;
    conn_ = triangles;
    mat_ = m;
    const std::size_t nn = nodes.size() / 2, ne = triangles.size() / 3;
    v_.assign(2 * nn, 0.0);
    f_.assign(2 * nn, 0.0);
    fext_.assign(2 * nn, 0.0);
    fixed_.assign(2 * nn, 0);
    mass_.assign(nn, 0.0);
    ref_.resize(ne);
    for (std::size_t e = 0; e < ne; ++e) {
      const double* a = &nodes[2 * conn_[3 * e]];
      const double* b = &nodes[2 * conn_[3 * e + 1]];
      const double* c = &nodes[2 * conn_[3 * e + 2]];
      if (!MakeReference(a, b, c, ref_[e]))
        return "element " + std::to_string(e) + " is inverted or degenerate at the start (nodes (" + std::to_string(a[0]) +
               ", " + std::to_string(a[1]) + "), (" + std::to_string(b[0]) + ", " + std::to_string(b[1]) + "), (" +
               std::to_string(c[0]) + ", " + std::to_string(c[1]) + "))";
    }
    CstLumpedMass(ne, conn_.data(), ref_.data(), rho, mass_.data());
    return "";
  }

  std::size_t nodes() const { return mass_.size(); }
  std::size_t elements() const { return ref_.size(); }
  std::vector<double>& positions() { return x_; }
  std::vector<double>& velocities() { return v_; }
  std::vector<double>& externalForces() { return fext_; }
  const std::vector<double>& referencePositions() const { return x0_; }
  const std::vector<double>& masses() const { return mass_; }
  void fix(std::size_t node, int component) { fixed_[2 * node + component] = 1; }

  // Internal forces at the current state; false if an element inverted (index in *bad).
  bool computeForces(std::size_t* bad = nullptr) {
    std::fill(f_.begin(), f_.end(), 0.0);
    return CstForces(0, ref_.size(), conn_.data(), ref_.data(), mat_, x_.data(), v_.data(), f_.data(), bad);
  }
  const std::vector<double>& forces() const { return f_; }

  // One central-difference step. Fixed components keep zero velocity.
  bool step(double dt, std::size_t* bad = nullptr) {
    if (!computeForces(bad)) return false;
    const std::size_t n = x_.size();
    for (std::size_t i = 0; i < n; ++i) {
      if (fixed_[i]) {
        v_[i] = 0;
        continue;
      }
      v_[i] += dt * (f_[i] + fext_[i]) / mass_[i / 2];
      x_[i] += dt * v_[i];
    }
    return true;
  }

  double kineticEnergy() const {
    double K = 0;
    for (std::size_t i = 0; i < v_.size(); ++i) K += 0.5 * mass_[i / 2] * v_[i] * v_[i];
    return K;
  }
  double strainEnergy() const { return CstStrainEnergy(ref_.size(), conn_.data(), ref_.data(), mat_, x_.data()); }

  // omega_max^2 of M^{-1} K about the reference state, by power iteration; dt_crit = 2/omega_max.
  double criticalTimeStep(int iterations = 300) {
    const std::vector<double> xs = x_, vs = v_;
    const std::size_t n = x_.size();
    std::vector<double> q(n), Kq(n);
    double scale = 0;  // a displacement of 1e-9 of the element size: linear regime
    for (std::size_t e = 0; e < ref_.size(); ++e) scale = std::max(scale, std::sqrt(ref_[e].area0));
    for (std::size_t i = 0; i < n; ++i) q[i] = fixed_[i] ? 0.0 : std::sin(1.0 + 12.9898 * i) * 1e-9 * scale;
    std::fill(v_.begin(), v_.end(), 0.0);
    x_ = x0_;
    computeForces();
    const std::vector<double> f0 = f_;
    double lambda = 0;
    for (int it = 0; it < iterations; ++it) {
      for (std::size_t i = 0; i < n; ++i) x_[i] = x0_[i] + q[i];
      computeForces();
      double num = 0, den = 0, norm = 0;
      for (std::size_t i = 0; i < n; ++i) {
        Kq[i] = fixed_[i] ? 0.0 : -(f_[i] - f0[i]);
        num += q[i] * Kq[i];
        den += q[i] * mass_[i / 2] * q[i];
      }
      lambda = num / den;  // Rayleigh quotient of (K, M)
      for (std::size_t i = 0; i < n; ++i) {
        q[i] = Kq[i] / mass_[i / 2];
        norm = std::max(norm, std::fabs(q[i]));
      }
      for (std::size_t i = 0; i < n; ++i) q[i] *= 1e-9 * scale / norm;
    }
    x_ = xs;
    v_ = vs;
    return 2.0 / std::sqrt(lambda);
  }

 private:
  std::vector<double> x0_, x_, v_, f_, fext_, mass_;
  std::vector<std::int32_t> conn_;
  std::vector<std::uint8_t> fixed_;
  std::vector<CstReference> ref_;
  CstMaterial mat_;
};

}  // namespace breakout::fdem
