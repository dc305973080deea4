// Fragments and the transport definition of "produced" (physics/fdem/fragments.hpp, issue 18
// item 3): the census on a hand-made mesh, and a single loose fragment at the TWC's wall carried
// into the hole by the seepage force, its travel time against the free flight under that force.
#include <cmath>
#include <memory>

#include "app/mechanics.hpp"
#include "physics/fdem/fragments.hpp"
#include "physics/fdem/loads.hpp"
#include "physics/fdem/model.hpp"
#include "physics/fdem/system.hpp"
#include "fdem_support.hpp"
#include "support.hpp"

using namespace breakout;
using namespace breakout::test;

// Five triangles in a strip. 0 and 1 share a node (the bonded continuum); 2, 3 and 4 have their
// own nodes, with joints 1-2, 2-3 and 3-4. Nothing is anchored.
struct Strip {
  std::vector<std::int32_t> tri = {0, 1, 2, 1, 3, 2,  // 0, 1 share nodes 1, 2
                                   4, 5, 6, 7, 8, 9, 10, 11, 12};
  std::vector<std::int32_t> jointElements = {1, 2, 2, 3, 3, 4};
  std::vector<std::uint8_t> broken = {0, 0, 0}, removed = {0, 0, 0, 0, 0}, anchored = {0, 0, 0, 0, 0};
  std::vector<double> area = {1, 1, 1, 1, 1}, x = std::vector<double>(26, 0.0), v = std::vector<double>(26, 0.0);
  fdem::FragmentInput input() {
    fdem::FragmentInput in;
    in.elements = 5, in.nodes = 13, in.joints = 3;
    in.triangles = tri.data(), in.jointElements = jointElements.data(), in.jointBroken = broken.data();
    in.removed = removed.data(), in.anchored = anchored.data(), in.area = area.data(), in.x = x.data(), in.v = v.data();
    return in;
  }
};

TEST(Fragments, TheRockIsTheLargestOrAnchoredPieceAndTheRestAreFragments) {
  Strip s;
  fdem::FragmentCensus c;
  fdem::FragmentScratch scratch;
  fdem::FindFragments(s.input(), c, scratch);
  EXPECT_EQ(c.count(), 0u) << "every joint holds: one piece, the rock";
  EXPECT_EQ(c.rockElements, 5u);

  // Joint 2-3 fully broken (3), joint 3-4 broken at one end only (1: still holding): {3, 4} is
  // cut loose. Its centre of mass and velocity are the area-weighted means of its elements'.
  s.broken[1] = 3, s.broken[2] = 1;
  for (int k = 0; k < 3; ++k) {
    s.x[2 * s.tri[9 + k]] = 3.0, s.x[2 * s.tri[9 + k] + 1] = 1.0, s.v[2 * s.tri[9 + k]] = 2.0;  // element 3
    s.x[2 * s.tri[12 + k]] = 6.0, s.v[2 * s.tri[12 + k] + 1] = -4.0;                             // element 4
  }
  s.area[4] = 1.5;
  fdem::FindFragments(s.input(), c, scratch);
  ASSERT_EQ(c.count(), 1u);
  EXPECT_EQ(c.rockElements, 3u);
  ASSERT_EQ(c.start[1] - c.start[0], 2);
  EXPECT_EQ(c.elements[0], 3);
  EXPECT_EQ(c.elements[1], 4);
  EXPECT_DOUBLE_EQ(c.area[0], 2.5);
  EXPECT_DOUBLE_EQ(c.cx[0], (3.0 + 1.5 * 6.0) / 2.5);
  EXPECT_DOUBLE_EQ(c.cy[0], 1.0 / 2.5);
  EXPECT_DOUBLE_EQ(c.vx[0], 2.0 / 2.5);
  EXPECT_DOUBLE_EQ(c.vy[0], -4.0 * 1.5 / 2.5);
  EXPECT_DOUBLE_EQ(c.speed(0), std::hypot(0.8, 2.4));
  // In a hole when half of its area or more is: element 4 (1.5 of 2.5) is, element 3 (1) is not.
  EXPECT_DOUBLE_EQ(fdem::FragmentAreaWithin(s.input(), c, 0, 6.0, 0.0, 0.5), 1.5);
  EXPECT_TRUE(fdem::FragmentInHole(s.input(), c, 0, 6.0, 0.0, 0.5));
  EXPECT_FALSE(fdem::FragmentInHole(s.input(), c, 0, 3.0, 1.0, 0.5));
  EXPECT_FALSE(fdem::FragmentInHole(s.input(), c, 0, 4.8, 0.4, 0.1)) << "its centre of mass alone is not enough";

  // The larger piece is the rock: with element 4 at area 10 the piece {3, 4} outweighs {0, 1, 2}.
  s.area[4] = 10;
  fdem::FindFragments(s.input(), c, scratch);
  ASSERT_EQ(c.count(), 1u);
  EXPECT_EQ(c.start[1] - c.start[0], 3) << "{0, 1, 2} is the fragment now";
  // ... unless a piece is anchored (outside the zone, or held): then the anchored pieces are the
  // rock, and the largest piece is not rock for its size.
  s.anchored[0] = 1;
  fdem::FindFragments(s.input(), c, scratch);
  ASSERT_EQ(c.count(), 1u);
  EXPECT_EQ(c.start[1] - c.start[0], 2) << "{3, 4} is a fragment, however large";

  // Element 1 shares nodes with 0: breaking the joint 1-2 as well leaves 2 on its own, while
  // 0 and 1 stay one piece through their nodes. Removed elements belong to no piece.
  s.anchored[0] = 0, s.area[4] = 1, s.broken[0] = 3;
  fdem::FindFragments(s.input(), c, scratch);
  EXPECT_EQ(c.count(), 2u) << "{2} and {3, 4} cut loose from {0, 1}";
  EXPECT_EQ(c.rockElements, 2u);
  s.removed[2] = 1;
  fdem::FindFragments(s.input(), c, scratch);
  EXPECT_EQ(c.count(), 1u);
  EXPECT_EQ(c.rockElements + c.elements.size(), 4u);
}

// The report's TWC disc at 3 mm with a fixed fracture zone of 12 mm under the case's loads at
// confinement P, its system built and loaded.
struct TwcDisc {
  std::unique_ptr<Mesh> mesh;
  fdem::FdemMesh fm;
  fdem::FdemSystem sys;
  ElasticityProblem p;
};
void BuildTwcDisc(TwcDisc& d, double P, const fdem::FdemParameters& par, const char* name) {
  d.mesh = MakeMesh(PETSC_COMM_WORLD, TwcDiscMesh(3e-3), name);
  ASSERT_TRUE(d.mesh);
  d.p = TwcProblem(P);
  ASSERT_PETSC(fdem::BuildFdemMesh(*d.mesh, 12e-3, d.p.labels(), d.fm));
  ASSERT_EQ(d.sys.init(d.fm, par), "");
  ASSERT_PETSC(fdem::ApplyLoads(*d.mesh, d.fm, d.p, d.sys));
}

// A wall element of the TWC disc (3 mm, fixed zone of 12 mm, no confinement: the seepage force of
// the report's Thiem field alone) with all its joints broken. Nothing but the seepage force acts
// on it (its joints are broken, it moves away from its neighbours, and it is undamped: damping on
// the bonded elements only), so its centre of mass flies at the constant acceleration
// a = F/m, F = -alpha \int grad p dA of its cell, m its mass: it enters the hole (|c| < R_w)
// at t* with |c0 + a t*^2/2| = R_w. The census every k steps sees it within k steps after t*;
// the central difference's half-step start moves the arrival by at most a step. Its speed then
// is |a| t to the same order.
TEST(Fragments, LooseWallFragmentIsCarriedIntoTheHoleByTheSeepageForceInItsFreeFlightTime) {
  fdem::FdemParameters par = TwcRockParameters(fdem::Damping::Local, true);
  par.dampBondedOnly = true;
  TwcDisc disc;
  BuildTwcDisc(disc, 0.0, par, "fragment-flight");
  if (HasFatalFailure()) return;
  fdem::FdemSystem& sys = disc.sys;
  const double Rw = 9.5e-3;
  // The wall element with the largest inward seepage force per mass (two vertices on the wall).
  long pick = -1;
  double best = 0;
  for (std::size_t e = 0; e < sys.elements(); ++e) {
    if (!sys.inZone(e)) continue;
    const std::int32_t* t = &sys.triangles()[3 * e];
    int onWall = 0;
    for (int k = 0; k < 3; ++k) onWall += std::fabs(std::hypot(sys.x0()[2 * t[k]], sys.x0()[2 * t[k] + 1]) - Rw) < 1e-9;
    if (onWall != 2) continue;
    double F = 0;
    for (int k = 0; k < 3; ++k) F += std::hypot(sys.constantForce()[2 * t[k]], sys.constantForce()[2 * t[k] + 1]);
    if (F > best) best = F, pick = static_cast<long>(e);
  }
  ASSERT_GE(pick, 0);
  const std::int32_t* t = &sys.triangles()[3 * pick];
  for (std::size_t j = 0; j < sys.joints(); ++j)
    if (sys.jointElements()[2 * j] == pick || sys.jointElements()[2 * j + 1] == pick) sys.breakJoint(j);
  double F[2] = {0, 0}, m = 0, c0[2] = {0, 0};
  for (int k = 0; k < 3; ++k) {
    for (int i = 0; i < 2; ++i) F[i] += sys.constantForce()[2 * t[k] + i], c0[i] += sys.x0()[2 * t[k] + i] / 3;
    m += sys.masses()[t[k]];
  }
  const double a[2] = {F[0] / m, F[1] / m}, a2 = a[0] * a[0] + a[1] * a[1], ca = c0[0] * a[0] + c0[1] * a[1];
  ASSERT_LT(ca, 0.0) << "the seepage force points into the hole";
  // s = t^2/2: |c0 + s a|^2 = R_w^2, the smaller root.
  const double sArrive = (-ca - std::sqrt(ca * ca - a2 * (c0[0] * c0[0] + c0[1] * c0[1] - Rw * Rw))) / a2;
  const double tArrive = std::sqrt(2 * sArrive);
  // The seepage gradient at the wall, Thiem: dp/dr = (P_o - P_w) / (r ln(R_o/R_w)); the element's
  // mean acceleration is its cell's mean gradient over rho (alpha = 1).
  const double gradWall = 0.12e6 / (Rw * std::log(47.5e-3 / Rw));
  EXPECT_GT(std::sqrt(a2), 0.5 * gradWall / par.rho);
  EXPECT_LT(std::sqrt(a2), gradWall / par.rho);

  const double dt = 0.5 * sys.criticalTimeStep(200);
  const int every = 10;
  fdem::FragmentCensus census;
  double tSeen = NAN, speedSeen = NAN;
  std::size_t fragmentsBefore = 0;
  const int maxSteps = static_cast<int>(3 * tArrive / dt);
  for (int n = 1; n <= maxSteps && std::isnan(tSeen); ++n) {
    std::size_t bad;
    bool nonFinite;
    sys.setTime((n - 1) * dt);
    ASSERT_TRUE(sys.step(dt, 0.0, &bad, &nonFinite));
    if (n % every) continue;
    sys.fragments(census);
    if (n == every) fragmentsBefore = census.count();
    for (std::size_t f = 0; f < census.count(); ++f)
      if (sys.fragmentInHole(census, f, 0, 0, Rw)) {
        ASSERT_EQ(census.start[f + 1] - census.start[f], 1);
        EXPECT_EQ(census.elements[census.start[f]], pick);
        tSeen = n * dt, speedSeen = census.speed(f);
      }
  }
  EXPECT_EQ(fragmentsBefore, 1u) << "one fragment, the element cut loose";
  ASSERT_FALSE(std::isnan(tSeen)) << "the fragment never entered the hole (t* = " << tArrive << " s)";
  PetscPrintf(PETSC_COMM_WORLD,
              "loose wall fragment (element %ld, |a| = %.4g m/s^2, wall gradient/rho %.4g): in the hole at %.6e s, free "
              "flight %.6e s (dt %.3e s, census every %d steps); speed %.5g m/s against |a| t %.5g\n",
              pick, std::sqrt(a2), gradWall / par.rho, tSeen, tArrive, dt, every, speedSeen, std::sqrt(a2) * tSeen);
  EXPECT_GE(tSeen, tArrive - dt);
  EXPECT_LE(tSeen, tArrive + (every + 1) * dt);
  EXPECT_NEAR(speedSeen, std::sqrt(a2) * tSeen, std::sqrt(a2) * dt);

  // Produced: removed, its area counted, nothing left loose.
  const std::size_t removed = sys.removeElements(&census.elements[0], census.elements.size());
  EXPECT_EQ(removed, 1u);
  EXPECT_TRUE(sys.removed(pick));
  EXPECT_DOUBLE_EQ(sys.fracture().removedArea, sys.references()[pick].area0);
  sys.fragments(census);
  EXPECT_EQ(census.count(), 0u);
}

// A ring cut loose at the wall has its centre of mass at the hole's centre before it moves, so a
// rule on the centre alone would produce it at rest. The wall ring of the TWC disc (3 mm, zone
// 12 mm; every zone element with a vertex on the wall), its joints to the rest broken: one
// fragment, centre of mass within 0.1 R_w of the origin (0.04 R_w: the ring is uneven), and none of it in the hole; the rock is the
// rest (anchored: outside the zone, and the outer boundary). Then it moves in by 0.6 of its
// width: in the hole.
TEST(Fragments, WallRingCutLooseIsNotInTheHoleUntilHalfOfItIs) {
  TwcDisc disc;
  BuildTwcDisc(disc, 1e6, TwcRockParameters(fdem::Damping::Local, true), "fragment-ring");
  if (HasFatalFailure()) return;
  fdem::FdemSystem& sys = disc.sys;
  sys.anchorNodes(disc.fm.nodesOf("outer"));
  const double Rw = 9.5e-3;
  std::vector<std::uint8_t> ring(sys.elements(), 0);
  std::size_t inRing = 0;
  for (std::size_t e = 0; e < sys.elements(); ++e) {
    const std::int32_t* t = &sys.triangles()[3 * e];
    for (int k = 0; k < 3; ++k)
      if (sys.inZone(e) && std::fabs(std::hypot(sys.x0()[2 * t[k]], sys.x0()[2 * t[k] + 1]) - Rw) < 1e-9) ring[e] = 1;
    inRing += ring[e];
  }
  for (std::size_t j = 0; j < sys.joints(); ++j)
    if (ring[sys.jointElements()[2 * j]] != ring[sys.jointElements()[2 * j + 1]]) sys.breakJoint(j);
  fdem::FragmentCensus c;
  sys.fragments(c);
  ASSERT_EQ(c.count(), 1u);
  EXPECT_EQ(c.elements.size(), inRing);
  EXPECT_EQ(c.rockElements, sys.elements() - inRing);
  EXPECT_LT(std::hypot(c.cx[0], c.cy[0]), 0.1 * Rw) << "the ring's centre of mass is deep inside the hole";
  EXPECT_FALSE(sys.fragmentInHole(c, 0, 0, 0, Rw)) << "a ring at rest is not in the hole";
  // Shrink it towards the centre by 0.6 of its radial width (its elements' centroids lie within
  // 2 h of the wall): half of it or more is then inside R_w.
  double outer = 0;
  for (std::int32_t e : c.elements) {
    const std::int32_t* t = &sys.triangles()[3 * e];
    for (int k = 0; k < 3; ++k) outer = std::max(outer, std::hypot(sys.x0()[2 * t[k]], sys.x0()[2 * t[k] + 1]));
  }
  const double scale = (Rw - 0.6 * (outer - Rw)) / Rw;
  for (std::int32_t e : c.elements)
    for (int k = 0; k < 3; ++k)
      for (int i = 0; i < 2; ++i) sys.x()[2 * sys.triangles()[3 * e + k] + i] *= scale;
  sys.fragments(c);
  ASSERT_EQ(c.count(), 1u);
  EXPECT_TRUE(sys.fragmentInHole(c, 0, 0, 0, Rw));
}
