// Unit tests of the FDEM constant-strain triangle (report 3.4) and its explicit update, on small
// structured meshes built here (no gmsh): patch test, rigid rotation, energy conservation,
// P-wave speed, and the computed stability limit.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "physics/analytic/elasticity.hpp"
#include "physics/fdem/explicit.hpp"

using namespace breakout;
using namespace breakout::fdem;

namespace {

struct Grid {
  std::vector<double> nodes;
  std::vector<std::int32_t> tris;
  int nx, ny;
  int id(int i, int j) const { return j * (nx + 1) + i; }
};

// nx x ny rectangles of size Lx x Ly, each cut into two counter-clockwise triangles, diagonals
// alternating so that the mesh has no preferred direction.
Grid MakeGrid(int nx, int ny, double Lx, double Ly) {
  Grid g{{}, {}, nx, ny};
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) g.nodes.insert(g.nodes.end(), {Lx * i / nx, Ly * j / ny});
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const int a = g.id(i, j), b = g.id(i + 1, j), c = g.id(i + 1, j + 1), d = g.id(i, j + 1);
      if ((i + j) % 2) g.tris.insert(g.tris.end(), {a, b, c, a, c, d});
      else g.tris.insert(g.tris.end(), {a, b, d, b, c, d});
    }
  return g;
}

CstMaterial Rock(double damping = 0) {
  analytic::Elastic e;  // E 4.7 GPa, nu 0.26 (report Table 3.2.3.1)
  return {e.G(), e.lambda(), damping};
}

}  // namespace

// A uniform deformation gradient is reproduced exactly: every element has the stress of F, and
// the internal forces cancel at every interior node.
TEST(FdemCst, PatchTestUniformStrainIsReproduced) {
  Grid g = MakeGrid(6, 5, 1.0, 0.8);
  ExplicitContinuum model;
  ASSERT_EQ(model.init(g.nodes, g.tris, Rock(), 2580), "");
  Mat2 F;
  F << 1.012, 0.004, -0.003, 0.991;  // strains ~1e-2: position rounding (1e-16 m) stays < 1e-13 of them
  auto& x = model.positions();
  for (size_t n = 0; n < model.nodes(); ++n) {
    const Vec2 p = F * Vec2(g.nodes[2 * n], g.nodes[2 * n + 1]);
    x[2 * n] = p[0], x[2 * n + 1] = p[1];
  }
  ASSERT_TRUE(model.computeForces());
  const auto m = Rock();
  const Mat2 E = 0.5 * (F * F.transpose() - Mat2::Identity());
  const Mat2 T = 2 * m.G * E + m.lambda * E.trace() * Mat2::Identity();
  // Every element carries the stress of F, to 1e-12 (positions are absolute: their rounding,
  // 1e-16 m, is 1e-14 of the displacement differences here).
  const CstMaterial mat = Rock();
  std::vector<CstReference> refs(g.tris.size() / 3);
  for (size_t e = 0; e < refs.size(); ++e) {
    const int a = g.tris[3 * e], b = g.tris[3 * e + 1], c = g.tris[3 * e + 2];
    ASSERT_TRUE(MakeReference(&g.nodes[2 * a], &g.nodes[2 * b], &g.nodes[2 * c], refs[e]));
    const double zero[2] = {0, 0};
    const Mat2 Te = CstStress(mat, refs[e], &x[2 * a], &x[2 * b], &x[2 * c], zero, zero, zero, nullptr);
    EXPECT_LT((Te - T).norm() / T.norm(), 1e-12) << "element " << e;
  }
  // Interior nodes: the six element forces cancel.
  const double h = 1.0 / 6, scale = T.norm() * h;  // a typical nodal force
  double worst = 0;
  for (int j = 1; j < g.ny; ++j)
    for (int i = 1; i < g.nx; ++i) {
      const int n = g.id(i, j);
      worst = std::max(worst, std::hypot(model.forces()[2 * n], model.forces()[2 * n + 1]) / scale);
    }
  EXPECT_LT(worst, 1e-12) << "interior nodes of a uniformly strained patch carry no net force";
  // Boundary forces equal the traction of T on the deformed boundary: the right edge x = 1 has
  // outward normal F^{-T} e_x scaled by the deformed length; the total force on it is T n_c l_c.
  Vec2 total(0, 0);
  for (int j = 0; j <= g.ny; ++j) total += Vec2(model.forces()[2 * g.id(g.nx, j)], model.forces()[2 * g.id(g.nx, j) + 1]);
  const Vec2 edge = F * Vec2(0, 0.8);  // the deformed right edge, bottom to top
  const Vec2 normalTimesLength(edge[1], -edge[0]);
  const Vec2 expected = -(T * normalTimesLength);  // internal force = minus the applied traction
  EXPECT_LT((total - expected).norm() / expected.norm(), 1e-12);
}

TEST(FdemCst, RigidRotationBy90DegreesGivesNoStress) {
  Grid g = MakeGrid(4, 4, 1.0, 1.0);
  ExplicitContinuum model;
  ASSERT_EQ(model.init(g.nodes, g.tris, Rock(), 2580), "");
  auto& x = model.positions();
  for (size_t n = 0; n < model.nodes(); ++n) x[2 * n] = -g.nodes[2 * n + 1] + 2.0, x[2 * n + 1] = g.nodes[2 * n] - 1.0;
  ASSERT_TRUE(model.computeForces());
  const double scale = Rock().G * 1e-3 * 0.25;  // force of a 1e-3 strain on a 0.25 m edge
  double worst = 0;
  for (double f : model.forces()) worst = std::max(worst, std::fabs(f));
  EXPECT_LT(worst / scale, 1e-12);
  EXPECT_LT(model.strainEnergy(), 1e-20);
}

// Undamped, free, small vibration at 0.5 dt_crit: the discrete energy of the leapfrog scheme,
// 1/2 v_{n-1/2} M v_{n+1/2} + W(x_n), is conserved; its drift over 1e4 steps stays below 1e-6.
TEST(FdemCst, UndampedMeshConservesEnergy) {
  Grid g = MakeGrid(6, 6, 1.0, 1.0);
  ExplicitContinuum model;
  ASSERT_EQ(model.init(g.nodes, g.tris, Rock(), 2580), "");
  const double dt = 0.5 * model.criticalTimeStep();
  auto& v = model.velocities();
  // Strains about 1e-6: large enough that rounding the absolute positions (1e-16 m on 1 m) is
  // negligible, small enough that the geometric nonlinearity is.
  for (size_t i = 0; i < v.size(); ++i) v[i] = 1e-2 * std::sin(0.7 + 3.1 * i);
  // Remove rigid translation so that the energy is all vibration.
  double px = 0, py = 0, m = 0;
  for (size_t n = 0; n < model.nodes(); ++n) px += model.masses()[n] * v[2 * n], py += model.masses()[n] * v[2 * n + 1], m += model.masses()[n];
  for (size_t n = 0; n < model.nodes(); ++n) v[2 * n] -= px / m, v[2 * n + 1] -= py / m;
  auto discreteEnergy = [&](const std::vector<double>& vOld) {
    double K = 0;
    for (size_t i = 0; i < v.size(); ++i) K += 0.5 * model.masses()[i / 2] * vOld[i] * v[i];
    return K;
  };
  double first = 0, last = 0;
  std::vector<double> vOld = v;
  const double W0 = model.strainEnergy();
  for (int s = 0; s < 10000; ++s) {
    vOld = v;
    const double W = model.strainEnergy();
    ASSERT_TRUE(model.step(dt));
    const double H = discreteEnergy(vOld) + W;  // v_{n-1/2}, v_{n+1/2}, x_n
    if (s == 0) first = H;
    last = H;
  }
  (void)W0;
  EXPECT_LT(std::fabs(last - first) / first, 1e-6) << "energy " << first << " -> " << last;
}

// A plane-strain P-wave in a bar with its lateral motion blocked travels at c_p = sqrt(M / rho).
TEST(FdemCst, PWaveSpeedInABarWithinOnePercent) {
  const double L = 4.0, H = 0.04;
  Grid g = MakeGrid(400, 2, L, H);
  ExplicitContinuum model;
  const double rho = 2580;
  ASSERT_EQ(model.init(g.nodes, g.tris, Rock(), rho), "");
  for (size_t n = 0; n < model.nodes(); ++n) model.fix(n, 1);  // lateral rollers everywhere
  const analytic::Elastic e;
  const double cp = std::sqrt(e.M() / rho), dt = 0.5 * model.criticalTimeStep();
  // A smooth velocity pulse imposed at x = 0 (half-sine, 20 element transits long).
  const double duration = 20 * (L / 400) / cp;
  auto arrival = [&](int column, const std::vector<double>& u) { return u[column]; };
  std::vector<double> crossing(2, -1.0);
  const int probes[2] = {100, 300};  // x = 1 m and x = 3 m
  double t = 0;
  auto& x = model.positions();
  auto& v = model.velocities();
  std::vector<double> disp(2);
  const double amplitude = 1e-3;  // m/s
  const double finalDisp = amplitude * duration * 2 / M_PI;
  while (t < 3.5 / cp && (crossing[0] < 0 || crossing[1] < 0)) {
    const double vin = t < duration ? amplitude * std::sin(M_PI * t / duration) : 0.0;
    for (int j = 0; j <= g.ny; ++j) v[2 * g.id(0, j)] = vin;
    ASSERT_TRUE(model.step(dt));
    for (int j = 0; j <= g.ny; ++j) x[2 * g.id(0, j)] = model.referencePositions()[2 * g.id(0, j)] + (t < duration ? amplitude * duration / M_PI * (1 - std::cos(M_PI * (t + dt) / duration)) : finalDisp);
    t += dt;
    for (int k = 0; k < 2; ++k) {
      const int n = g.id(probes[k], 1);
      disp[k] = x[2 * n] - model.referencePositions()[2 * n];
      if (crossing[k] < 0 && arrival(k, disp) > 0.5 * finalDisp) crossing[k] = t;
    }
  }
  ASSERT_GT(crossing[0], 0);
  ASSERT_GT(crossing[1], 0);
  const double measured = 2.0 / (crossing[1] - crossing[0]);
  EXPECT_NEAR(measured / cp, 1.0, 0.01) << "measured " << measured << " m/s, expected " << cp;
}

// 0.9 dt_crit stays bounded over 1e5 steps; 1.5 dt_crit grows without bound, which the run
// detects (energy beyond 1e6 times its start) instead of crashing.
TEST(FdemCst, StabilityLimitIsTheComputedOne) {
  Grid g = MakeGrid(5, 5, 1.0, 1.0);
  for (double factor : {0.9, 1.5}) {
    ExplicitContinuum model;
    ASSERT_EQ(model.init(g.nodes, g.tris, Rock(), 2580), "");
    const double dtc = model.criticalTimeStep();
    auto& v = model.velocities();
    for (size_t i = 0; i < v.size(); ++i) v[i] = 1e-6 * std::sin(1.3 + 7.7 * i);
    const double E0 = model.kineticEnergy();
    long unstableAt = -1;
    for (long s = 0; s < 100000; ++s) {
      std::size_t bad = 0;
      if (!model.step(factor * dtc, &bad)) {
        unstableAt = s;
        break;
      }
      if (s % 100 == 0) {
        const double Ek = model.kineticEnergy() + model.strainEnergy();
        if (!std::isfinite(Ek) || Ek > 1e6 * E0) {
          unstableAt = s;
          break;
        }
      }
    }
    if (factor < 1) EXPECT_EQ(unstableAt, -1) << "0.9 dt_crit must stay bounded";
    else EXPECT_GE(unstableAt, 0) << "1.5 dt_crit must be detected as unstable";
    std::printf("dt = %.1f dt_crit (%.3e s): %s\n", factor, factor * dtc,
                unstableAt < 0 ? "bounded over 1e5 steps" : ("unstable, detected at step " + std::to_string(unstableAt)).c_str());
  }
}

TEST(FdemCst, InvertedElementIsReportedWithItsIndexAndCoordinates) {
  Grid g = MakeGrid(2, 2, 1.0, 1.0);
  std::swap(g.tris[3 * 5 + 1], g.tris[3 * 5 + 2]);  // element 5 clockwise
  ExplicitContinuum model;
  const std::string error = model.init(g.nodes, g.tris, Rock(), 2580);
  EXPECT_NE(error.find("element 5 is inverted"), std::string::npos) << error;
  EXPECT_NE(error.find("(0.000000, 0.500000), (0.000000, 1.000000), (0.500000, 1.000000)"), std::string::npos) << error;
}

// ---- intact joints ----
#include <Eigen/Dense>
#include <map>

#include "physics/fdem/joint.hpp"

namespace {

// Every triangle of the grid with its own three nodes, and a joint on every interior edge.
struct Jointed {
  std::vector<double> nodes;
  std::vector<std::int32_t> tris;
  std::vector<Joint> joints;
  std::vector<std::int32_t> original;  // grid node of each split node
};

Jointed Split(const Grid& g) {
  Jointed s;
  const size_t ne = g.tris.size() / 3;
  std::map<std::pair<int, int>, std::pair<size_t, int>> edges;  // (min,max) grid nodes -> (element, local edge)
  for (size_t e = 0; e < ne; ++e)
    for (int k = 0; k < 3; ++k) {
      const int n = g.tris[3 * e + k];
      s.nodes.insert(s.nodes.end(), {g.nodes[2 * n], g.nodes[2 * n + 1]});
      s.tris.push_back(static_cast<std::int32_t>(3 * e + k));
      s.original.push_back(n);
    }
  auto area = [&](size_t e) {
    const double* a = &g.nodes[2 * g.tris[3 * e]];
    const double* b = &g.nodes[2 * g.tris[3 * e + 1]];
    const double* c = &g.nodes[2 * g.tris[3 * e + 2]];
    return 0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1]));
  };
  for (size_t e = 0; e < ne; ++e)
    for (int k = 0; k < 3; ++k) {
      const int p = g.tris[3 * e + k], q = g.tris[3 * e + (k + 1) % 3];
      const auto key = std::make_pair(std::min(p, q), std::max(p, q));
      auto it = edges.find(key);
      if (it == edges.end()) {
        edges[key] = {e, k};
        continue;
      }
      const size_t e1 = it->second.first;
      const int k1 = it->second.second;
      const std::int32_t a1 = static_cast<std::int32_t>(3 * e1 + k1), b1 = static_cast<std::int32_t>(3 * e1 + (k1 + 1) % 3);
      // In triangle 2 the shared edge runs the other way: q -> p is a1 -> b1 reversed.
      const std::int32_t b2 = static_cast<std::int32_t>(3 * e + k), a2 = static_cast<std::int32_t>(3 * e + (k + 1) % 3);
      const double h = 0.5 * (std::sqrt(2 * area(e1)) + std::sqrt(2 * area(e)));
      s.joints.push_back({a1, b1, a2, b2, h});
    }
  return s;
}

// Static equilibrium of the linearised model K u = f_ext (K by finite differences of the
// internal force about the reference state), with the left edge clamped.
template <class Force>
Eigen::VectorXd Equilibrium(const std::vector<double>& x0, const std::vector<bool>& fixed, const Eigen::VectorXd& fext,
                            Force internal) {
  const int n = static_cast<int>(x0.size());
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n, n);
  // Central differences with a step of 1e-6 m: positions are absolute, so a smaller step would
  // drown in their rounding (1e-16 m relative to the step), a larger one in the geometry's curvature.
  std::vector<double> x = x0, f0(n), f1(n);
  const double eps = 1e-6;
  for (int j = 0; j < n; ++j) {
    x[j] = x0[j] + eps;
    internal(x, f1);
    x[j] = x0[j] - eps;
    internal(x, f0);
    x[j] = x0[j];
    for (int i = 0; i < n; ++i) K(i, j) = -(f1[i] - f0[i]) / (2 * eps);
  }
  for (int i = 0; i < n; ++i)
    if (fixed[i]) K.row(i).setZero(), K.col(i).setZero(), K(i, i) = 1.0;
  Eigen::VectorXd rhs = fext;
  for (int i = 0; i < n; ++i)
    if (fixed[i]) rhs[i] = 0;
  return K.ldlt().solve(rhs);
}

}  // namespace

// A cantilever 2 m x 0.5 m, clamped on the left, pulled and sheared on the right end. Intact
// joints add a compliance of about E/p per element layer (the joint law's stiffness is p/h, an
// element layer's E/h), so the end displacement differs from the shared-node continuum by a
// relative amount proportional to E/p_n: measured here at p_n = 50, 200 and 500 E (p_t = 10 p_n,
// the report's ratio). The difference must fall as 1/p_n (difference x p_n constant within 10 %)
// and be below 1 % from p_n = 200 E on. Measured: 2.74 % at 50 E, 0.69 % at 200 E, 0.27 % at 500 E.
TEST(FdemJoints, IntactJointsConvergeToTheSharedNodeContinuumAsOneOverPenalty) {
  const Grid g = MakeGrid(8, 2, 2.0, 0.5);
  const CstMaterial mat = Rock();
  const analytic::Elastic e;
  const Jointed s = Split(g);
  ASSERT_EQ(s.joints.size(), 38u);  // interior edges of an 8 x 2 grid: 7*2 vertical + 8 horizontal + 16 diagonals
  std::vector<CstReference> gref(g.tris.size() / 3), sref(s.tris.size() / 3);
  for (size_t k = 0; k < gref.size(); ++k) {
    MakeReference(&g.nodes[2 * g.tris[3 * k]], &g.nodes[2 * g.tris[3 * k + 1]], &g.nodes[2 * g.tris[3 * k + 2]], gref[k]);
    MakeReference(&s.nodes[2 * s.tris[3 * k]], &s.nodes[2 * s.tris[3 * k + 1]], &s.nodes[2 * s.tris[3 * k + 2]], sref[k]);
  }
  const double load = 1e6 * 0.5;  // 1 MPa on the 0.5 m end
  // The same nodal loads in both models: each right-end grid node's share is split equally among
  // its copies in the jointed model.
  auto endLoad = [&](const std::vector<double>& nodes, const std::vector<std::int32_t>* original, std::vector<bool>& fixed) {
    Eigen::VectorXd f = Eigen::VectorXd::Zero(nodes.size());
    std::map<int, int> copies;
    const int rightNodes = g.ny + 1;
    for (size_t n = 0; n < nodes.size() / 2; ++n) {
      if (nodes[2 * n] < 1e-12) fixed[2 * n] = fixed[2 * n + 1] = true;
      if (nodes[2 * n] > 2.0 - 1e-12) ++copies[original ? (*original)[n] : static_cast<int>(n)];
    }
    for (size_t n = 0; n < nodes.size() / 2; ++n) {
      if (nodes[2 * n] <= 2.0 - 1e-12) continue;
      const double share = 1.0 / (rightNodes * copies[original ? (*original)[n] : static_cast<int>(n)]);
      f[2 * n] += load * share, f[2 * n + 1] += 0.1 * load * share;
    }
    return f;
  };
  std::vector<bool> gfix(g.nodes.size(), false), sfix(s.nodes.size(), false);
  const Eigen::VectorXd gf = endLoad(g.nodes, nullptr, gfix), sf = endLoad(s.nodes, &s.original, sfix);
  const std::vector<double> zeroG(g.nodes.size(), 0.0), zeroS(s.nodes.size(), 0.0);
  const Eigen::VectorXd ug = Equilibrium(g.nodes, gfix, gf, [&](const std::vector<double>& x, std::vector<double>& f) {
    std::fill(f.begin(), f.end(), 0.0);
    CstForces(0, gref.size(), g.tris.data(), gref.data(), mat, x.data(), zeroG.data(), f.data(), nullptr);
  });
  std::vector<double> diff;
  for (double ratio : {50.0, 200.0, 500.0}) {
    const JointMaterial jm{ratio * e.E, 10 * ratio * e.E, 1e30};  // strength out of reach: pre-peak linear regime
    const Eigen::VectorXd us = Equilibrium(s.nodes, sfix, sf, [&](const std::vector<double>& x, std::vector<double>& f) {
      std::fill(f.begin(), f.end(), 0.0);
      CstForces(0, sref.size(), s.tris.data(), sref.data(), mat, x.data(), zeroS.data(), f.data(), nullptr);
      JointForces(0, s.joints.size(), s.joints.data(), jm, x.data(), f.data());
    });
    double worst = 0, scale = 0;  // at the right end: every split copy against its grid node
    for (size_t n = 0; n < s.original.size(); ++n) {
      const int o = s.original[n];
      if (g.nodes[2 * o] < 2.0 - 1e-12) continue;
      scale = std::max(scale, std::hypot(ug[2 * o], ug[2 * o + 1]));
      worst = std::max(worst, std::hypot(us[2 * n] - ug[2 * o], us[2 * n + 1] - ug[2 * o + 1]));
    }
    diff.push_back(worst / scale);
    std::printf("intact joints, p_n = %3.0f E: end displacement differs from the continuum by %.3f %%\n", ratio,
                100 * worst / scale);
  }
  EXPECT_NEAR(diff[1] * 200 / (diff[0] * 50), 1.0, 0.1) << "difference proportional to E/p_n";
  EXPECT_NEAR(diff[2] * 500 / (diff[0] * 50), 1.0, 0.1);
  EXPECT_LT(diff[1], 0.01);
  EXPECT_LT(diff[0], 0.05);
}

// The chunked CST loop (vector lanes, then the scatter in order) against the one-by-one loop: the
// forces bit for bit on a perturbed grid whose elements share nodes, undamped and with viscous
// damping, over more than two chunks; and an inverted element stops both at the same element with
// the same forces added before it.
TEST(FdemCst, ChunkedForcesEqualOneByOneBitForBit) {
  const int nx = 13, ny = 11;  // 2 * 12 * 10 = 240 triangles: three chunks and a partial one
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> x0, x, v;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) x0.push_back(0.01 * i), x0.push_back(0.01 * j);
  std::vector<std::int32_t> conn;
  for (int j = 0; j + 1 < ny; ++j)
    for (int i = 0; i + 1 < nx; ++i) {
      const std::int32_t a = j * nx + i, b = a + 1, c = a + nx, d = c + 1;
      conn.insert(conn.end(), {a, b, d, a, d, c});
    }
  const std::size_t ne = conn.size() / 3;
  std::vector<CstReference> ref(ne);
  for (std::size_t e = 0; e < ne; ++e)
    ASSERT_TRUE(MakeReference(&x0[2 * conn[3 * e]], &x0[2 * conn[3 * e + 1]], &x0[2 * conn[3 * e + 2]], ref[e]));
  x = x0;
  for (double& xi : x) xi += 1e-4 * u(rng);
  for (std::size_t i = 0; i < x.size(); ++i) v.push_back(0.1 * u(rng));
  for (double damping : {0.0, 3e3}) {
    const CstMaterial mat{1.9e9, 2.1e9, damping};
    std::vector<double> fa(x.size(), 0.0), fb(x.size(), 0.0);
    std::size_t badA = 0, badB = 0;
    ASSERT_TRUE(CstForcesOneByOne(0, ne, conn.data(), ref.data(), mat, x.data(), v.data(), fa.data(), &badA));
    ASSERT_TRUE(CstForces(0, ne, conn.data(), ref.data(), mat, x.data(), v.data(), fb.data(), &badB));
    for (std::size_t i = 0; i < fa.size(); ++i) ASSERT_EQ(fa[i], fb[i]) << "damping " << damping << " dof " << i;
    // Element 150 (third chunk) turned inside out: its third corner moved across the first edge.
    std::vector<double> xi = x;
    const std::int32_t* c = &conn[3 * 150];
    xi[2 * c[2]] = 2 * xi[2 * c[0]] - xi[2 * c[2]], xi[2 * c[2] + 1] = 2 * xi[2 * c[0] + 1] - xi[2 * c[2] + 1];
    std::fill(fa.begin(), fa.end(), 0.0), std::fill(fb.begin(), fb.end(), 0.0);
    const bool okA = CstForcesOneByOne(0, ne, conn.data(), ref.data(), mat, xi.data(), v.data(), fa.data(), &badA);
    const bool okB = CstForces(0, ne, conn.data(), ref.data(), mat, xi.data(), v.data(), fb.data(), &badB);
    ASSERT_FALSE(okA);
    ASSERT_FALSE(okB);
    EXPECT_EQ(badA, badB);
    EXPECT_LE(badA, 150u);
    for (std::size_t i = 0; i < fa.size(); ++i) ASSERT_EQ(fa[i], fb[i]) << "inverted, dof " << i;
  }
}
