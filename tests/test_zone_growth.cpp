// The fracture zone that grows with the failure (physics/fdem/zone_growth.hpp, issue 18): the
// pointwise rules against their closed forms, the tied continuum against the shared-node one, a
// joint inserted under load without a force jump, the growth rule, and the TWC against the
// whole-disc jointed run.
#include <cmath>
#include <map>

#include "app/mechanics.hpp"
#include "physics/fdem/loads.hpp"
#include "physics/fdem/model.hpp"
#include "physics/fdem/laws/munjiza_mixed.hpp"
#include "physics/fdem/system.hpp"
#include "physics/fdem/zone_growth.hpp"
#include "fdem_support.hpp"
#include "support.hpp"

using namespace breakout;
using namespace breakout::test;

namespace {

fdem::FdemParameters Rock(bool contact) { return TwcRockParameters(fdem::Damping::Local, contact); }

// An n x n block of side L, each square cut into two triangles, split everywhere (every element
// its own nodes, a joint on every interior edge), no element in the zone: the whole block a tied
// continuum. boundaryNodes: the copies at the block's boundary vertices.
fdem::FdemMesh SplitBlock(int n, double L, std::vector<std::int32_t>& boundaryNodes) {
  fdem::FdemMesh m;
  m.splitEverywhere = true;
  const double h = L / n;
  auto vid = [&](int i, int j) { return j * (n + 1) + i; };
  std::vector<std::array<int, 3>> tri;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      tri.push_back({vid(i, j), vid(i + 1, j), vid(i + 1, j + 1)});
      tri.push_back({vid(i, j), vid(i + 1, j + 1), vid(i, j + 1)});
    }
  std::map<std::pair<int, int>, std::vector<std::pair<int, int>>> edges;  // (v, w) -> (element, local k)
  for (std::size_t e = 0; e < tri.size(); ++e)
    for (int k = 0; k < 3; ++k) {
      const int v = tri[e][k], w = tri[e][(k + 1) % 3];
      const int i = v % (n + 1), jv = v / (n + 1);
      m.x0.push_back(i * h), m.x0.push_back(jv * h);
      m.nodeVertex.push_back(v);
      m.triangles.push_back(static_cast<std::int32_t>(3 * e + k));
      edges[{std::min(v, w), std::max(v, w)}].push_back({static_cast<int>(e), k});
      if (i == 0 || i == n || jv == 0 || jv == n) boundaryNodes.push_back(static_cast<std::int32_t>(3 * e + k));
    }
  m.fractureZone.assign(tri.size(), 0);
  for (const auto& [key, side] : edges) {
    if (side.size() != 2) continue;
    const auto [e1, k1] = side[0];
    const auto [e2, k2] = side[1];
    const int va = tri[e1][k1], vb = tri[e1][(k1 + 1) % 3];  // a -> b counter-clockwise in e1
    auto nodeAt = [&](int e, int v) {
      for (int k = 0; k < 3; ++k)
        if (tri[e][k] == v) return static_cast<std::int32_t>(3 * e + k);
      return std::int32_t{-1};
    };
    (void)k2;
    m.joints.push_back({nodeAt(e1, va), nodeAt(e1, vb), nodeAt(e2, va), nodeAt(e2, vb), h});  // h: sqrt(2 A) of either triangle
    m.jointElements.push_back(e1), m.jointElements.push_back(e2);
  }
  return m;
}

double RelativeGap(double a, double b) { return std::fabs(a - b) / std::max(std::fabs(a), std::fabs(b)); }

}  // namespace

// eta against its closed forms (tension positive; c cos(phi) the circle radius that touches the
// envelope at zero mean stress).
TEST(ZoneGrowthRule, UtilisationIsTheMohrCircleOverItsReachToTheEnvelope) {
  const double c = 3.5e6, tanPhi = 0.39, ft = 0.81e6;
  const double cosPhi = 1 / std::sqrt(1 + tanPhi * tanPhi), sinPhi = tanPhi * cosPhi;
  // Pure shear tau: R = tau, s = 0.
  EXPECT_NEAR(fdem::FailureUtilisation(0, 0, 2e6, c, tanPhi, ft), std::max(2e6 / (c * cosPhi), 2e6 / ft), 1e-12);
  // Hydrostatic compression: a point on the axis, never near the envelope.
  EXPECT_EQ(fdem::FailureUtilisation(-10e6, -10e6, 0, c, tanPhi, 0.81e6), 0.0);
  // Uniaxial compression q: R = q/2, p = q/2; the UCS 2c cos(phi)/(1 - sin(phi)) gives eta = 1.
  const double ucs = 2 * c * cosPhi / (1 - sinPhi);
  EXPECT_NEAR(fdem::FailureUtilisation(-ucs, 0, 0, c, tanPhi, ft), 1.0, 1e-12);
  const double q = 0.4 * ucs;  // not 0.4: the reach grows with the mean stress
  EXPECT_NEAR(fdem::FailureUtilisation(0, -q, 0, c, tanPhi, ft), 0.5 * q / (c * cosPhi + 0.5 * q * sinPhi), 1e-12);
  // Uniaxial tension f_t: the cut-off.
  EXPECT_NEAR(fdem::FailureUtilisation(ft, 0, 0, c, tanPhi, ft), std::max(1.0, 0.5 * ft / (c * cosPhi - 0.5 * ft * sinPhi)), 1e-12);
  // Rotating the stress does not change it.
  const double a = 0.3, C = std::cos(a), S = std::sin(a), s1 = -2e6, s2 = -7e6;
  EXPECT_NEAR(fdem::FailureUtilisation(s1 * C * C + s2 * S * S, s1 * S * S + s2 * C * C, (s1 - s2) * C * S, c, tanPhi, ft),
              fdem::FailureUtilisation(s1, s2, 0, c, tanPhi, ft), 1e-12);
}

// The offsets invert the intact law: JointEndIntactTraction at (delta_0, s_0) gives back (sigma,
// tau), closed and open, either sign of shear; a traction past the peak is held below it.
TEST(ZoneGrowthRule, InsertionOffsetsInvertTheIntactLaw) {
  fdem::FractureMaterial m;
  m.pn = 2.35e11, m.pt = 2.35e12, m.ft = 0.81e6, m.GI = 10, m.GII = 30, m.cohesion = 3.5e6, m.tanPhi = 0.39;
  const double h = 1.5e-3;
  for (double sigma : {-12e6, -1e6, 0.0, 0.3e6, 0.8e6})
    for (double tau : {-4e6, -0.5e6, 0.0, 1e6, 3e6}) {
      const double fs = m.cohesion + std::max(0.0, -sigma) * m.tanPhi;
      if (std::fabs(tau) >= 0.999 * fs) continue;
      double d0, s0, sOut, tOut;
      ASSERT_TRUE(fdem::IntactEndOffsets(m, h, sigma, tau, d0, s0)) << sigma << " " << tau;
      ASSERT_TRUE(fdem::JointEndIntactTraction(m, 1 / h, d0, s0, 0.0, sOut, tOut));
      EXPECT_NEAR(sOut, sigma, 1e-9 * m.cohesion) << sigma << " " << tau;
      EXPECT_NEAR(tOut, tau, 1e-9 * m.cohesion) << sigma << " " << tau;
    }
  double d0, s0;
  EXPECT_FALSE(fdem::IntactEndOffsets(m, h, 2 * m.ft, 0, d0, s0)) << "past the tensile peak: clipped";
  EXPECT_LT(d0, 2 * h * m.ft / m.pn);
}

// Tied copies are the shared node: the TWC disc (3 mm) with a 20 mm zone, loaded by the report's
// confinement and seepage, 3000 steps of the fused update from rest, once on the usual mesh
// (continuum nodes shared) and once on the mesh split everywhere with the continuum's copies
// tied. Every element's nodes, the energies and the out-of-balance force agree to round-off.
TEST(ZoneGrowth, TiedContinuumMovesAsTheSharedNodeContinuum) {
  auto mesh = MakeMesh(PETSC_COMM_WORLD, TwcDiscMesh(3e-3), "zone-tied");
  ASSERT_TRUE(mesh);
  const ElasticityProblem p = TwcProblem(5e6);
  fdem::FdemMesh shared, split;
  ASSERT_PETSC(fdem::BuildFdemMesh(*mesh, 20e-3, p.labels(), shared));
  ASSERT_PETSC(fdem::BuildFdemMesh(*mesh, 20e-3, p.labels(), split, true));
  ASSERT_EQ(shared.elements(), split.elements());
  ASSERT_GT(split.nodes(), shared.nodes());
  fdem::FdemSystem a, b;
  ASSERT_EQ(a.init(shared, Rock(true)), "");
  ASSERT_EQ(b.init(split, Rock(true)), "");
  ASSERT_TRUE(b.growable());
  EXPECT_EQ(a.joints(), b.joints()) << "the same joints act";
  ASSERT_PETSC(fdem::ApplyLoads(*mesh, shared, p, a));
  ASSERT_PETSC(fdem::ApplyLoads(*mesh, split, p, b));
  a.trackEnergy(true), b.trackEnergy(true);
  double omega;
  const double dt = 0.5 * a.criticalTimeStep(200, &omega);
  // The power iteration converged (on this mesh 1000 and 4000 iterations agree to 1e-12; after 200
  // the estimate still depends on the start vector, which depends on the node numbering, by 3e-8).
  EXPECT_LE(b.criticalTimeStep(1000, &omega), a.criticalTimeStep(1000, &omega) * (1 + 1e-9))
      << "split everywhere: bounded as if every joint acted";
  const int steps = 3000;
  for (int n = 0; n < steps; ++n) {
    std::size_t bad;
    bool nonFinite;
    const double lambda = std::min(1.0, 2.0 * n / steps);
    a.setTime(n * dt), b.setTime(n * dt);
    ASSERT_TRUE(a.step(dt, lambda, &bad, &nonFinite));
    ASSERT_TRUE(b.step(dt, lambda, &bad, &nonFinite));
  }
  double gap = 0, moved = 0;
  for (std::size_t e = 0; e < a.elements(); ++e)
    for (int k = 0; k < 3; ++k)
      for (int c = 0; c < 2; ++c) {
        const std::int32_t na = a.triangles()[3 * e + k], nb = b.triangles()[3 * e + k];
        gap = std::max(gap, std::fabs(a.x()[2 * na + c] - b.x()[2 * nb + c]));
        moved = std::max(moved, std::fabs(a.x()[2 * na + c] - a.x0()[2 * na + c]));
      }
  PetscPrintf(PETSC_COMM_WORLD, "tied vs shared: largest node gap %.3e m, largest displacement %.3e m\n", gap, moved);
  ASSERT_GT(moved, 1e-7) << "the disc must have been loaded";
  EXPECT_LT(gap, 1e-9 * moved);
  EXPECT_LT(RelativeGap(a.strainEnergy(), b.strainEnergy()), 1e-9);
  EXPECT_LT(RelativeGap(a.kineticEnergy(), b.kineticEnergy()), 1e-9);
  EXPECT_LT(RelativeGap(a.energy().external, b.energy().external), 1e-9);
  EXPECT_LT(RelativeGap(a.energy().damping, b.energy().damping), 1e-9);
  double ra, ea, rb, eb;
  a.balance(1.0, ra, ea), b.balance(1.0, rb, eb);
  EXPECT_LT(RelativeGap(ea, eb), 1e-9) << "the loads, summed per vertex";
  EXPECT_LT(RelativeGap(ra, rb), 1e-6) << "the out-of-balance force (a difference of large terms)";
  // The right-hand side an external integrator (a TS other than breakout's cd) takes: every copy
  // of a group has its leader's acceleration, the shared node's.
  std::vector<double> accA(2 * a.nodes()), accB(2 * b.nodes());
  std::size_t bad;
  ASSERT_TRUE(a.acceleration(a.x(), a.v(), 1.0, accA.data(), &bad));
  ASSERT_TRUE(b.acceleration(b.x(), b.v(), 1.0, accB.data(), &bad));
  double accGap = 0, accMax = 0;
  for (std::size_t e = 0; e < a.elements(); ++e)
    for (int k = 0; k < 3; ++k)
      for (int c = 0; c < 2; ++c) {
        const std::int32_t na = a.triangles()[3 * e + k], nb = b.triangles()[3 * e + k];
        accGap = std::max(accGap, std::fabs(accA[2 * na + c] - accB[2 * nb + c]));
        accMax = std::max(accMax, std::fabs(accA[2 * na + c]));
      }
  PetscPrintf(PETSC_COMM_WORLD, "tied vs shared: acceleration gap %.3e of the largest %.3e m/s^2\n", accGap, accMax);
  ASSERT_GT(accMax, 0.0);
  // (round-off: the two sum the same element forces, the loads in another order)
  EXPECT_LT(accGap, 1e-12 * accMax) << "tied vs shared: the acceleration of an element's corner";
}

// The mesh split everywhere numbers each continuum vertex's first copy (its group's leader) first,
// in the order the fixed-zone mesh numbers its shared nodes, so the step moves one contiguous
// block of leaders and the zone's copies. And a group is one node for its constraints too: a
// constraint put on one follower holds its leader and every copy at that vertex.
TEST(ZoneGrowth, LeadersAreNumberedFirstAndAConstraintOnOneCopyHoldsTheGroup) {
  auto mesh = MakeMesh(PETSC_COMM_WORLD, TwcDiscMesh(4e-3), "zone-leaders");
  ASSERT_TRUE(mesh);
  const ElasticityProblem p = TwcProblem(5e6);
  fdem::FdemMesh shared, split;
  ASSERT_PETSC(fdem::BuildFdemMesh(*mesh, 20e-3, p.labels(), shared));
  ASSERT_PETSC(fdem::BuildFdemMesh(*mesh, 20e-3, p.labels(), split, true));
  // The continuum's vertices in the order the shared mesh first meets them.
  std::vector<std::int32_t> order, leader(mesh->vertexXY.size() / 2, -1);
  std::vector<std::uint8_t> seen(leader.size(), 0);
  for (std::size_t e = 0; e < shared.elements(); ++e)
    for (int k = 0; k < 3 && !shared.fractureZone[e]; ++k) {
      const std::int32_t v = shared.nodeVertex[shared.triangles[3 * e + k]];
      if (!seen[v]) seen[v] = 1, order.push_back(v);
    }
  ASSERT_GT(order.size(), 10u);
  for (std::size_t e = 0; e < split.elements(); ++e)
    for (int k = 0; k < 3 && !split.fractureZone[e]; ++k) {
      const std::int32_t n = split.triangles[3 * e + k], v = split.nodeVertex[n];
      if (leader[v] < 0 || n < leader[v]) leader[v] = n;
    }
  for (std::size_t i = 0; i < order.size(); ++i) ASSERT_EQ(leader[order[i]], static_cast<std::int32_t>(i)) << i;

  fdem::FdemSystem sys;
  ASSERT_EQ(sys.init(split, Rock(false)), "");
  ASSERT_PETSC(fdem::ApplyLoads(*mesh, split, p, sys));
  // A follower at a vertex with four or more continuum copies, held in x only.
  std::int32_t held = -1;
  std::vector<std::int32_t> copies;
  for (std::size_t n = 0; n < sys.nodes() && held < 0; ++n) {
    if (!sys.tiedFollower(n) || sys.constrained(2 * n) || sys.constrained(2 * n + 1)) continue;
    copies.clear();
    for (std::size_t m = 0; m < sys.nodes(); ++m)
      if (split.nodeVertex[m] == split.nodeVertex[n] && !split.fractureZone[sys.elementOfNode(m)]) copies.push_back(m);
    if (copies.size() >= 4) held = static_cast<std::int32_t>(n);
  }
  ASSERT_GE(held, 0);
  sys.constrain(held, 0);
  const double dt = 0.5 * sys.criticalTimeStep(200);
  for (int k = 0; k < 2000; ++k) {
    std::size_t bad;
    bool nonFinite;
    ASSERT_TRUE(sys.step(dt, std::min(1.0, k / 1000.0), &bad, &nonFinite));
  }
  double moved = 0;
  for (std::size_t n = 0; n < sys.nodes(); ++n) moved = std::max(moved, std::fabs(sys.x()[2 * n] - split.x0[2 * n]));
  ASSERT_GT(moved, 1e-7) << "the disc must have been loaded";
  for (const std::int32_t n : copies) {
    EXPECT_EQ(sys.x()[2 * n], split.x0[2 * n]) << "copy " << n << " of the held vertex moved in x";
    EXPECT_NE(sys.x()[2 * n + 1], split.x0[2 * n + 1]) << "copy " << n << ": y is free";
    EXPECT_EQ(sys.x()[2 * n + 1], sys.x()[2 * held + 1]) << "the copies move as one node";
  }
}

// No force jump in a non-uniform stress field: the TWC disc (3 mm, tied outside a 12 mm zone),
// loaded as above, run twice to the same state; in one of the two a ring of continuum elements
// (centroids at 13..17 mm: fans with joined and tied copies, and fans closed by joined ones)
// joins. Every node's force was kept, so in the next step they part by round-off only, against
// dt^2 F/m for a jump of one node's force F (the mean stress's tractions alone left jumps of
// 25-50 % of it); afterwards the joints' compliance, which the continuum lacks, parts them.
TEST(ZoneGrowth, RingJoinsInTheLoadedTwcWithoutAForceJump) {
  auto mesh = MakeMesh(PETSC_COMM_WORLD, TwcDiscMesh(3e-3), "zone-ring");
  ASSERT_TRUE(mesh);
  const ElasticityProblem p = TwcProblem(5e6);
  fdem::FdemMesh split;
  ASSERT_PETSC(fdem::BuildFdemMesh(*mesh, 12e-3, p.labels(), split, true));
  fdem::FdemSystem a, b;
  for (fdem::FdemSystem* s : {&a, &b}) {
    ASSERT_EQ(s->init(split, Rock(true)), "");
    ASSERT_PETSC(fdem::ApplyLoads(*mesh, split, p, *s));
  }
  double omega;
  const double dt = 0.5 * a.criticalTimeStep(200, &omega);
  auto advance = [&](fdem::FdemSystem& s, int from, int to) {
    for (int n = from; n < to; ++n) {
      std::size_t bad;
      bool nonFinite;
      s.setTime(n * dt);
      ASSERT_TRUE(s.step(dt, std::min(1.0, n / 2000.0), &bad, &nonFinite));
    }
  };
  advance(a, 0, 3000), advance(b, 0, 3000);
  std::vector<std::int32_t> ring;
  for (std::size_t e = 0; e < b.elements(); ++e) {
    const std::int32_t* t = &b.triangles()[3 * e];
    const double r = std::hypot((b.x0()[2 * t[0]] + b.x0()[2 * t[1]] + b.x0()[2 * t[2]]) / 3,
                                (b.x0()[2 * t[0] + 1] + b.x0()[2 * t[1] + 1] + b.x0()[2 * t[2] + 1]) / 3);
    if (r > 13e-3 && r < 17e-3) ring.push_back(static_cast<std::int32_t>(e));
  }
  ASSERT_GT(ring.size(), 20u);
  const std::size_t before = b.joints();
  b.joinZone(ring, 1.0);
  ASSERT_GT(b.joints(), before);
  EXPECT_EQ(b.zoneGrowth().clippedEnds, 0u);
  auto gapOf = [&] {
    double g = 0;
    for (std::size_t i = 0; i < 2 * a.nodes(); ++i) g = std::max(g, std::fabs(a.x()[i] - b.x()[i]));
    return g;
  };
  advance(a, 3000, 3001), advance(b, 3000, 3001);
  const double gap = gapOf();  // the step right after the join: the accelerations alone
  advance(a, 3001, 3020), advance(b, 3001, 3020);
  const double later = gapOf();  // then the joints' compliance, which the continuum lacks, shows
  double force = 0, mass = INFINITY;
  for (std::size_t n = 0; n < a.nodes(); ++n) mass = std::min(mass, a.masses()[n]);
  for (std::size_t i = 0; i < 2 * a.nodes(); ++i) force = std::max(force, std::fabs(a.externalForce()[i]));
  const double jump = dt * dt * force / mass;  // one step's motion under a node's (boundary) force
  PetscPrintf(PETSC_COMM_WORLD, "ring of %zu elements joined (%zu joints): nodes part by %.3e m in the next step (%.3e m "
              "in 20); a force jump would move them by %.3e m per step\n", ring.size(), b.joints() - before, gap, later, jump);
  EXPECT_LT(gap, 1e-6 * jump);
}

// A joint that starts to act in a loaded rock carries the rock's traction: a block under a uniform
// strain (the continuum in equilibrium, boundary held), one interior element joins the zone. With
// the offsets the out-of-balance force stays at round-off (without them it would be the element's
// edge forces, sigma L); 2000 steps later nothing has moved, the element's stress is unchanged,
// and the energy balance holds with the inserted energy booked.
TEST(ZoneGrowth, ElementJoinsUnderLoadWithoutAForceJump) {
  std::vector<std::int32_t> boundary;
  const int n = 6;
  const double L = 0.012;
  const fdem::FdemMesh m = SplitBlock(n, L, boundary);
  fdem::FdemSystem sys;
  ASSERT_EQ(sys.init(m, Rock(true)), "");
  ASSERT_EQ(sys.joints(), 0u) << "nothing in the zone: no joint acts";
  const double exx = -1.2e-3, eyy = -0.4e-3, exy = 0.25e-3;  // compression with shear: eta about 0.5
  for (std::size_t k = 0; k < sys.nodes(); ++k) {
    const double X = m.x0[2 * k], Y = m.x0[2 * k + 1];
    sys.x()[2 * k] = X + exx * X + exy * Y, sys.x()[2 * k + 1] = Y + exy * X + eyy * Y;
  }
  for (const auto k : boundary) sys.constrain(k, 0), sys.constrain(k, 1);
  sys.trackEnergy(true);
  sys.bookInitialEnergy();
  const std::size_t e = 2 * (n * (n / 2) + n / 2);  // an element in the middle
  const auto s0 = sys.elementStress(e);
  const double eta = sys.utilisation(e);
  EXPECT_GT(eta, 0.2);
  EXPECT_LT(eta, 1.0);
  const double edgeForce = std::fabs(s0[0]) * L / n;  // sigma L: what a joint without offsets would leave
  double r0, ext;
  sys.balance(0, r0, ext);
  EXPECT_LT(r0, 1e-9 * edgeForce) << "the uniform strain is the continuum's equilibrium";
  const double W0 = sys.strainEnergy();
  sys.joinZone({static_cast<std::int32_t>(e)});
  EXPECT_EQ(sys.joints(), 3u) << "its three edges";
  EXPECT_TRUE(sys.inZone(e));
  EXPECT_EQ(sys.zoneGrowth().clippedEnds, 0u);
  double r1;
  sys.balance(0, r1, ext);
  PetscPrintf(PETSC_COMM_WORLD, "join under load: out-of-balance %.3e N/m before, %.3e after (edge force %.3e)\n", r0, r1,
              edgeForce);
  EXPECT_LT(r1, 1e-6 * edgeForce) << "the inserted joints carry the continuum's traction";
  EXPECT_GT(sys.energy().inserted, 0.0);
  EXPECT_NEAR(sys.strainEnergy() - W0, sys.energy().inserted, 1e-9 * W0) << "the joints' stored energy is booked";
  double omega;
  const double dt = 0.5 * sys.criticalTimeStep(200, &omega);
  const std::vector<double> x1(sys.x(), sys.x() + 2 * sys.nodes());
  for (int k = 0; k < 2000; ++k) {
    std::size_t bad;
    bool nonFinite;
    sys.setTime(k * dt);
    ASSERT_TRUE(sys.step(dt, 0.0, &bad, &nonFinite));
  }
  double moved = 0;
  for (std::size_t i = 0; i < x1.size(); ++i) moved = std::max(moved, std::fabs(sys.x()[i] - x1[i]));
  const auto s1 = sys.elementStress(e);
  PetscPrintf(PETSC_COMM_WORLD, "after 2000 steps: largest move %.3e m (strain x size %.3e m), stress change %.3e Pa\n", moved,
              std::fabs(exx) * L, std::fabs(s1[0] - s0[0]) + std::fabs(s1[1] - s0[1]) + std::fabs(s1[2] - s0[2]));
  EXPECT_LT(moved, 1e-9 * std::fabs(exx) * L);
  for (int c = 0; c < 3; ++c) EXPECT_LT(std::fabs(s1[c] - s0[c]), 1e-7 * std::fabs(s0[0])) << "stress component " << c;
  const double stored = sys.kineticEnergy() + sys.strainEnergy() + sys.fractureDissipated();
  const double supplied = sys.energy().initial + sys.energy().inserted + sys.energy().external - sys.energy().damping;
  EXPECT_LT(std::fabs(stored - supplied), 1e-9 * W0);
}

// From its damage onset an inserted joint's offsets relax to zero over relaxSteps steps (so that
// contact takes over a geometric closure at breakage): the block of the test above, one element
// joined under compression with shear, then sheared further by its held boundary until a joint of
// the element passes its peak. relaxSteps later that joint's offsets are zero, the intact ones
// keep theirs, and the energy balance (with the relaxation's work booked) holds.
TEST(ZoneGrowth, DamagedInsertedJointRelaxesItsOffsetsAndKeepsTheBalance) {
  std::vector<std::int32_t> boundary;
  const int n = 6;
  const double L = 0.012;
  const fdem::FdemMesh m = SplitBlock(n, L, boundary);
  const long relax = 100;
  const std::size_t e = 2 * (n * (n / 2) + n / 2);
  // The same shear on the block with the element joined and on the plain continuum: the CST's
  // energy is read at small strain (cst.hpp), an O(strain) error of the balance that both share;
  // the joined block's balance must match the continuum's to well below it.
  auto shear = [&](bool join, long& onset, std::size_t& first, std::vector<double>& offsets) {
    fdem::FdemSystem sys;
    EXPECT_EQ(sys.init(m, Rock(true)), "");
    sys.setZoneGrowth(0, relax);  // no growth rule (it would join the neighbours at the damage): the element alone
    for (std::size_t k = 0; k < sys.nodes(); ++k) {
      const double X = m.x0[2 * k], Y = m.x0[2 * k + 1];
      sys.x()[2 * k] = X - 1.2e-3 * X + 0.25e-3 * Y, sys.x()[2 * k + 1] = Y + 0.25e-3 * X - 0.4e-3 * Y;
    }
    sys.trackEnergy(true);
    sys.bookInitialEnergy();
    if (join) sys.joinZone({static_cast<std::int32_t>(e)});
    const double dt = 2.0e-8;  // below either system's critical step (3e-8 s here)
    const double rate = 2e-3 / (20000 * dt);  // simple shear, 2e-3 over 20 000 steps: quasi-static
    for (const auto k : boundary) sys.constrain(k, 0, rate * m.x0[2 * k + 1]), sys.constrain(k, 1, 0.0);
    auto damaged = [&](std::size_t j) { return sys.jointState().damage[2 * j] > 0 || sys.jointState().damage[2 * j + 1] > 0; };
    onset = -1;
    for (long k = 0; k < 40000 && (onset < 0 || k < onset + relax + 2); ++k) {
      std::size_t bad;
      bool nonFinite;
      sys.setTime(k * dt);
      EXPECT_TRUE(sys.step(dt, 0.0, &bad, &nonFinite));
      if (onset < 0 && join)
        for (std::size_t j = 0; j < 3; ++j)
          if (damaged(j)) onset = k, first = j;
      if (!join && k == 31000) break;
    }
    offsets = sys.jointState().offset;
    for (std::size_t j = 0; join && j < 3; ++j)
      if (!damaged(j) && j != first) {
        EXPECT_NE(offsets[4 * j], 0.0) << "an intact joint keeps its offsets";
      }
    const double stored = sys.kineticEnergy() + sys.strainEnergy() + sys.fractureDissipated() + sys.fracture().frictionDissipated;
    const double supplied = sys.energy().initial + sys.energy().inserted + sys.energy().external - sys.energy().damping;
    PetscPrintf(PETSC_COMM_WORLD, "%s: balance %.4e of the supplied %.4e J/m (inserted %.3e), onset at step %ld\n",
                join ? "joined" : "continuum", stored - supplied, supplied, sys.energy().inserted, onset);
    return (stored - supplied) / supplied;
  };
  long onset = -1, none = -1;
  std::size_t first = 0, unused = 0;
  std::vector<double> off, unusedOff;
  const double joined = shear(true, onset, first, off), continuum = shear(false, none, unused, unusedOff);
  ASSERT_GE(onset, 0) << "the shear must damage a joint of the element";
  EXPECT_EQ(off[4 * first] + off[4 * first + 1] + off[4 * first + 2] + off[4 * first + 3], 0.0) << "relaxed";
  EXPECT_LT(std::fabs(continuum), 5e-3) << "the CST's small-strain reading: O(strain)";
  EXPECT_LT(std::fabs(joined - continuum), 1e-4);
}

// The rule: every continuum element at or above the threshold joins, none below it; the joined
// elements' neighbours stay tied to each other; damage at the zone's edge makes the continuum
// beyond it join whatever its stress.
TEST(ZoneGrowth, ElementsJoinAtTheThresholdAndNextToDamageAtTheEdge) {
  std::vector<std::int32_t> boundary;
  const int n = 6;
  const fdem::FdemMesh m = SplitBlock(n, 0.012, boundary);
  auto strained = [&](fdem::FdemSystem& sys, double scale) {
    ASSERT_EQ(sys.init(m, Rock(true)), "");
    for (std::size_t k = 0; k < sys.nodes(); ++k) {
      const double X = m.x0[2 * k], Y = m.x0[2 * k + 1];
      sys.x()[2 * k] = X - scale * 1.2e-3 * X, sys.x()[2 * k + 1] = Y - scale * 0.4e-3 * Y;
    }
  };
  fdem::FdemSystem sys;
  strained(sys, 1.0);
  const double eta = sys.utilisation(0);  // uniform: every element alike
  sys.setZoneGrowth(1.01 * eta, 0);
  EXPECT_EQ(sys.growZone(), 0u) << "below the threshold";
  sys.setZoneGrowth(0.99 * eta, 0);
  EXPECT_EQ(sys.growZone(), sys.elements()) << "at the threshold: all";
  EXPECT_EQ(sys.zoneElements(), sys.elements());
  EXPECT_EQ(sys.joints(), m.joints.size());
  // Damage at the edge: one element in the zone, its joints to the continuum; one of them damaged.
  fdem::FdemSystem edge;
  strained(edge, 0.1);
  edge.setZoneGrowth(0.99, 0);
  const std::size_t e = 2 * (n * (n / 2) + n / 2);
  edge.joinZone({static_cast<std::int32_t>(e)});
  EXPECT_EQ(edge.growZone(), 0u) << "nothing near the envelope, nothing damaged";
  ASSERT_EQ(edge.zoneEdgeJoints().size(), 3u);
  // Joint 0 is an interface joint of e: the continuum neighbours of both its elements join (e's
  // other two, the neighbour itself, and the neighbour's two).
  edge.breakJoint(0);
  EXPECT_EQ(edge.growZone(), 5u);
  EXPECT_EQ(edge.zoneElements(), 6u);
  // The damaged joint is now inside the last layer (both its elements have continuum neighbours
  // joined or to join): growth goes on until it is not, and then stops.
  int rounds = 0;
  while (edge.growZone() > 0 && rounds < 10) ++rounds;
  EXPECT_LT(rounds, 3);
  EXPECT_EQ(edge.growZone(), 0u);
  double radius;
  bool interface;
  EXPECT_LT(edge.damagedZoneEdgeJoint(radius, interface), 0) << "the damage is no longer at the edge";
}

// The TWC (4 mm mesh) under a ramped confinement at the staged rule's rate (1.15 MPa per 10
// P-wave transits): the first joint past its peak comes at the same load with a zone that grows
// from nothing as with every element jointed from the start, near the wall, and never at the
// zone's edge; the energy balance holds with the inserted energy booked. The fixed 25 mm zone's
// first damage is at its edge, much earlier (the artefact the growth removes).
// Tolerance 2 E/p_n (4 %): the two models differ by the joints' penalty compliance E/p_n where
// joints have not acted yet (the continuum, and the inserted joints below their insertion load).
// A compliance contrast eps between the inner rock and the outer moves the wall's hoop stress by
// at most 0.72 eps (the composite-cylinder Lame solution for an inner ring out to 12..35 mm), and
// a joint's traction differs from its elements' stress by O(E/p_n) again
// (FdemVerification.IntactJointsApproachTheContinuumAsOneOverPenalty). Measured: +2.0 % here,
// -1.2 % on the case's 4 mm mesh (5 members each, scatter 0.2 %), +0.35 % on 3 mm.
TEST(ZoneGrowth, TwcFirstDamageMatchesTheWholeDiscJointedRun) {
  auto mesh = MakeMesh(PETSC_COMM_WORLD, TwcDiscMesh(4e-3), "zone-twc");
  ASSERT_TRUE(mesh);
  auto run = [&](double radius, double growth) {
    MechanicsOptions o;
    o.kind = MechKind::Fdem;
    o.problem = TwcProblem(8e6);
    const ElasticityProblem& p = o.problem;
    const double transit = 0.095 / std::sqrt((p.material.lambda() + 2 * p.material.G()) / p.rho);
    o.scheduleTime = {8.0 / 1.15 * 10 * transit};
    o.scheduleFactor = {1.0};
    FdemOptions f;
    f.fractureRadius = radius;
    f.zoneGrowth = growth;
    f.jointLaw.name = "munjiza-mixed";
    f.dampBondedOnly = true;
    f.monitorSeconds = 0;
    f.stop = false;
    f.maxTime = 0.8 * o.scheduleTime[0];  // to 6.4 MPa
    MechanicsResult r;
    EXPECT_EQ(RunFdem(*mesh, o, f, r), 0);
    return r.json.str();
  };
  auto value = [](const std::string& json, const std::string& key) {
    const auto at = json.find("\"" + key + "\": ");
    return at == std::string::npos ? NAN : std::stod(json.substr(at + key.size() + 4));
  };
  const std::string grown = run(0, 0.3), whole = run(-1, 0), fixed = run(25e-3, 0);
  const double lg = value(grown, "first_damage_load_factor"), lw = value(whole, "first_damage_load_factor");
  const double lf = value(fixed, "first_damage_load_factor");
  PetscPrintf(PETSC_COMM_WORLD,
              "TWC 4 mm first damage at %.4g MPa (zone grown to %g elements, r = %.4g m), whole disc %.4g MPa (r = %.4g "
              "m), fixed 25 mm zone %.4g MPa (r = %.4g m); energy balance error %.2e (grown)\n",
              8 * lg, value(grown, "zone_elements_final"), value(grown, "first_damage_radius_m"), 8 * lw,
              value(whole, "first_damage_radius_m"), 8 * lf, value(fixed, "first_damage_radius_m"),
              value(grown, "relative_error"));
  ASSERT_TRUE(std::isfinite(lg) && std::isfinite(lw)) << "both runs must reach the first damage";
  EXPECT_LT(std::fabs(lg - lw) / lw, 2 * 4.7e9 / 2.35e11);
  EXPECT_LT(value(grown, "first_damage_radius_m"), 9.5e-3 + 2 * 4e-3) << "at the wall, as the whole disc";
  EXPECT_EQ(grown.find("zone_edge_damage_load_factor"), std::string::npos) << "damage never at the zone's edge";
  EXPECT_GT(value(grown, "zone_elements_joined"), 0);
  EXPECT_LT(value(grown, "relative_error"), 0.02);
  EXPECT_LT(lf, 0.9 * lw) << "the fixed zone's edge breaks early (if this fails, the artefact is gone: say so)";
}
