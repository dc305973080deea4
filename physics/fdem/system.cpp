#include "physics/fdem/system.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace breakout::fdem {

std::string FdemSystem::init(const FdemMesh& mesh, const FdemParameters& p) {
  par_ = p;
  x0_ = mesh.x0;
  conn_ = mesh.triangles;
  joints_ = mesh.joints;
  const std::size_t nn = mesh.nodes(), ne = mesh.elements();
  state_.assign(4 * nn, 0.0);
  std::copy(x0_.begin(), x0_.end(), state_.begin());
  f_.assign(2 * nn, 0.0);
  fext_.assign(2 * nn, 0.0);
  prescribed_.assign(2 * nn, 0.0);
  constrained_.assign(2 * nn, 0);
  constrainedList_.clear();
  mass_.assign(nn, 0.0);
  ref_.resize(ne);
  for (std::size_t e = 0; e < ne; ++e) {
    const double* a = &x0_[2 * conn_[3 * e]];
    const double* b = &x0_[2 * conn_[3 * e + 1]];
    const double* c = &x0_[2 * conn_[3 * e + 2]];
    if (!MakeReference(a, b, c, ref_[e])) {
      std::ostringstream s;
      s << "element " << e << " is inverted or degenerate at the start: nodes (" << a[0] << ", " << a[1] << "), (" << b[0]
        << ", " << b[1] << "), (" << c[0] << ", " << c[1] << "), signed area " << ref_[e].area0 << " m^2";
      return s.str();
    }
  }
  CstLumpedMass(ne, conn_.data(), ref_.data(), par_.rho, mass_.data());
  invMass_.resize(nn);
  for (std::size_t n = 0; n < nn; ++n) invMass_[n] = 1.0 / mass_[n];
  return "";
}

bool FdemSystem::internalForces(const double* x, const double* v, double* f, std::size_t* bad) const {
  std::fill(f, f + 2 * nodes(), 0.0);
  if (!CstForces(0, ref_.size(), conn_.data(), ref_.data(), par_.cst, x, v, f, bad)) return false;
  JointForces(0, joints_.size(), joints_.data(), par_.joint, x, f);
  return true;
}

bool FdemSystem::acceleration(const double* x, const double* v, double lambda, double* a, std::size_t* bad) {
  if (!internalForces(x, v, f_.data(), bad)) return false;
  const bool local = par_.damping == Damping::Local;
  const double al = par_.localDamping;
  for (std::size_t i = 0, n = 2 * nodes(); i < n; ++i) {
    double F = f_[i] + lambda * fext_[i];
    if (local) F -= v[i] != 0.0 ? al * std::copysign(F, v[i]) : 0.0;
    a[i] = constrained_[i] ? 0.0 : F * invMass_[i / 2];
  }
  return true;
}

namespace {

// The central-difference update of every component, with Cundall's local damping a |F| sign(v):
// restrict-qualified and branch-free so that it vectorises (the compiler cannot prove the arrays
// distinct otherwise). Returns non-zero if a velocity is not finite (an integer OR: vectorises,
// where a floating-point test with an early exit would not).
unsigned UpdateState(std::size_t n, double dt, double lambda, double a, const double* __restrict fi,
                     const double* __restrict fe, const double* __restrict im, double* __restrict X,
                     double* __restrict V) {
  unsigned nonFinite = 0;
  for (std::size_t i = 0; i < n; ++i) {
    double F = fi[i] + lambda * fe[i];
    F -= V[i] != 0.0 ? a * std::copysign(F, V[i]) : 0.0;  // a |F| sign(v); copysign takes |F|
    V[i] += dt * F * im[i >> 1];
    X[i] += dt * V[i];
    nonFinite |= static_cast<unsigned>(!(std::fabs(V[i]) <= std::numeric_limits<double>::max()));
  }
  return nonFinite;
}

}  // namespace

bool FdemSystem::step(double dt, double lambda, std::size_t* bad, bool* nonFinite) {
  double* X = x();
  double* V = v();
  *nonFinite = false;
  if (!internalForces(X, V, f_.data(), bad)) return false;
  const bool local = par_.damping == Damping::Local;
  const double al = par_.localDamping;
  const double a = local ? al : 0.0;  // branch-free: the loop vectorises
  const unsigned nonFiniteSeen = UpdateState(2 * nodes(), dt, lambda, a, f_.data(), fext_.data(), invMass_.data(), X, V);
  // Constrained components (a short list) take their prescribed velocity, out of the hot loop.
  for (std::int32_t i : constrainedList_) {
    X[i] += dt * (prescribed_[i] - V[i]);
    V[i] = prescribed_[i];
  }
  if (nonFiniteSeen) {
    *nonFinite = true;
    for (std::size_t i = 0, n = 2 * nodes(); i < n; ++i)
      if (!std::isfinite(V[i]) || !std::isfinite(X[i])) {
        *bad = elementOfNode(i / 2);
        break;
      }
    return false;
  }
  return true;
}

std::size_t FdemSystem::elementOfNode(std::size_t n) const {
  for (std::size_t k = 0; k < conn_.size(); ++k)
    if (static_cast<std::size_t>(conn_[k]) == n) return k / 3;
  return 0;
}

double FdemSystem::kineticEnergy() const {
  const double* V = v();
  double K = 0;
  for (std::size_t i = 0, n = 2 * nodes(); i < n; ++i) K += 0.5 * mass_[i / 2] * V[i] * V[i];
  return K;
}

double FdemSystem::strainEnergy() const {
  return CstStrainEnergy(ref_.size(), conn_.data(), ref_.data(), par_.cst, x()) +
         JointStrainEnergy(0, joints_.size(), joints_.data(), par_.joint, x());
}

void FdemSystem::balance(double lambda, double& residual, double& external) {
  CstMaterial elastic = par_.cst;
  elastic.damping = 0;
  std::fill(f_.begin(), f_.end(), 0.0);
  std::size_t bad;
  CstForces(0, ref_.size(), conn_.data(), ref_.data(), elastic, x(), v(), f_.data(), &bad);
  JointForces(0, joints_.size(), joints_.data(), par_.joint, x(), f_.data());
  double r2 = 0, e2 = 0;
  for (std::size_t i = 0, n = 2 * nodes(); i < n; ++i) {
    if (constrained_[i]) continue;
    const double F = f_[i] + lambda * fext_[i];
    r2 += F * F;
    e2 += lambda * lambda * fext_[i] * fext_[i];
  }
  residual = std::sqrt(r2);
  external = std::sqrt(e2);
}

double FdemSystem::maxSpeed() const {
  const double* V = v();
  double s = 0;
  for (std::size_t n = 0; n < nodes(); ++n) s = std::max(s, V[2 * n] * V[2 * n] + V[2 * n + 1] * V[2 * n + 1]);
  return std::sqrt(s);
}

double FdemSystem::criticalTimeStep(int iterations, double* omegaMax) {
  const std::size_t n = 2 * nodes();
  std::vector<double> q(n), Kq(n), xp(n), f0(n), f1(n), zero(n, 0.0);
  CstMaterial elastic = par_.cst;
  elastic.damping = 0;
  auto force = [&](const double* X, double* f) {
    std::fill(f, f + n, 0.0);
    std::size_t bad;
    CstForces(0, ref_.size(), conn_.data(), ref_.data(), elastic, X, zero.data(), f, &bad);
    JointForces(0, joints_.size(), joints_.data(), par_.joint, X, f);
  };
  double scale = 0;  // perturbations of 1e-7 of the element size: the linear regime
  for (const auto& r : ref_) scale = std::max(scale, std::sqrt(r.area0));
  const double amp = 1e-7 * scale;
  for (std::size_t i = 0; i < n; ++i) q[i] = constrained_[i] ? 0.0 : std::sin(1.0 + 12.9898 * i) * amp;
  force(x0_.data(), f0.data());
  double lambda = 0;
  for (int it = 0; it < iterations; ++it) {
    for (std::size_t i = 0; i < n; ++i) xp[i] = x0_[i] + q[i];
    force(xp.data(), f1.data());
    double num = 0, den = 0, norm = 0;
    for (std::size_t i = 0; i < n; ++i) {
      Kq[i] = constrained_[i] ? 0.0 : -(f1[i] - f0[i]);
      num += q[i] * Kq[i];
      den += q[i] * mass_[i / 2] * q[i];
    }
    lambda = num / den;  // Rayleigh quotient of (K, M): converges to omega_max^2 from below
    for (std::size_t i = 0; i < n; ++i) {
      q[i] = Kq[i] * invMass_[i / 2];
      norm = std::max(norm, std::fabs(q[i]));
    }
    for (std::size_t i = 0; i < n; ++i) q[i] *= amp / norm;
  }
  const double omega = std::sqrt(lambda);
  if (omegaMax) *omegaMax = omega;
  const double xi = par_.cst.damping * omega / (2.0 * par_.cst.G);
  double dt = 2.0 / omega * (std::sqrt(1.0 + xi * xi) - xi);
  // Local damping in the highest (2 dt period) mode: sign(v_{n-1/2}) opposes f_n, so the damping
  // term adds a |f| and the mode sees a stiffness (1 + a) times larger.
  if (par_.damping == Damping::Local) dt /= std::sqrt(1.0 + par_.localDamping);
  return dt;
}

}  // namespace breakout::fdem
