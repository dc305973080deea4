// The FDEM's numerical rules (physics/fdem/rules.hpp): the contact penalty hands a joint over to
// contact without a force jump; selective mass scaling reaches the step it targets; the contact
// bound on the step is its formula, reduced under local damping.
#include <gtest/gtest.h>

#include <cmath>

#include "fdem_support.hpp"
#include "physics/fdem/contact.hpp"
#include "physics/fdem/rules.hpp"

using namespace breakout;
using namespace breakout::test;

namespace {

// Two right isosceles triangles of legs 1 sharing their hypotenuse (split nodes, one joint with
// h = sqrt(2 A) = 1): lower (0,0),(1,0),(0,1); upper (1,0),(1,1),(0,1).
fdem::FdemMesh TwoTriangles() {
  fdem::FdemMesh m;
  m.x0 = {0, 0, 1, 0, 0, 1, /* upper */ 1, 0, 1, 1, 0, 1};
  m.triangles = {0, 1, 2, 3, 4, 5};
  m.nodeVertex = {0, 1, 2, 1, 3, 2};
  m.fractureZone = {1, 1};
  m.joints.push_back({1, 2, 3, 5, 1.0});  // the hypotenuse (1,0) -> (0,1) in the lower triangle
  m.jointElements = {0, 1};
  return m;
}

// An n x n block of side L, each square cut into two triangles, every element in the zone with
// its own nodes and a joint on every interior edge.
fdem::FdemMesh JointedBlock(int n, double L) {
  fdem::FdemMesh m;
  const double h = L / n;
  std::vector<std::array<int, 3>> tri;
  auto vid = [&](int i, int j) { return j * (n + 1) + i; };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      tri.push_back({vid(i, j), vid(i + 1, j), vid(i + 1, j + 1)});
      tri.push_back({vid(i, j), vid(i + 1, j + 1), vid(i, j + 1)});
    }
  std::map<std::pair<int, int>, std::vector<int>> edges;
  for (std::size_t e = 0; e < tri.size(); ++e)
    for (int k = 0; k < 3; ++k) {
      const int v = tri[e][k], w = tri[e][(k + 1) % 3];
      m.x0.push_back((v % (n + 1)) * h), m.x0.push_back((v / (n + 1)) * h);
      m.nodeVertex.push_back(v);
      m.triangles.push_back(static_cast<std::int32_t>(3 * e + k));
      edges[{std::min(v, w), std::max(v, w)}].push_back(static_cast<int>(e));
    }
  m.fractureZone.assign(tri.size(), 1);
  auto nodeAt = [&](int e, int v) {
    for (int k = 0; k < 3; ++k)
      if (tri[e][k] == v) return static_cast<std::int32_t>(3 * e + k);
    return std::int32_t{-1};
  };
  for (const auto& [key, side] : edges) {
    if (side.size() != 2) continue;
    const int e1 = side[0], e2 = side[1];
    int va = -1, vb = -1;
    for (int k = 0; k < 3; ++k) {  // the edge a -> b counter-clockwise in e1
      const int v = tri[e1][k], w = tri[e1][(k + 1) % 3];
      if (std::min(v, w) == key.first && std::max(v, w) == key.second) va = v, vb = w;
    }
    m.joints.push_back({nodeAt(e1, va), nodeAt(e1, vb), nodeAt(e2, va), nodeAt(e2, vb), h});
    m.jointElements.push_back(e1), m.jointElements.push_back(e2);
  }
  return m;
}

}  // namespace

// The rule's value on the pair (a = 1/sqrt 2 onto the hypotenuse, h = 1), and its purpose: the
// upper triangle pushed by delta into the lower one, across their former joint, meets the force
// the joint's closed penalty p_n delta L / h gives (to O(delta / L): the overlap's ends).
TEST(FdemRules, ContactPenaltyMatchesTheClosedJointAtTheHandOver) {
  const fdem::FdemMesh m = TwoTriangles();
  const double pn = 2.35e11, L = std::sqrt(2.0), a = 1 / std::sqrt(2.0), h = 1;
  const double pc = fdem::JointMatchedContactPenalty(m, pn);
  EXPECT_NEAR(pc, pn * a / h / 6, 1e-12 * pn);
  for (double delta : {1e-6, 1e-5}) {
    double lower[6] = {0, 0, 1, 0, 0, 1}, upper[6] = {1, 0, 1, 1, 0, 1};
    for (int q = 0; q < 3; ++q) upper[2 * q] -= delta / std::sqrt(2.0), upper[2 * q + 1] -= delta / std::sqrt(2.0);
    double fa[6] = {0}, fb[6] = {0};
    ASSERT_TRUE(fdem::contact_detail::PairForces(lower, upper, 1.0, 1.0, pc, fa, fb, nullptr));
    double Fx = 0, Fy = 0;  // on the lower triangle: pushed away from the upper one, along -(1, 1)/sqrt 2
    for (int q = 0; q < 3; ++q) Fx += fa[2 * q], Fy += fa[2 * q + 1];
    const double normal = -(Fx + Fy) / std::sqrt(2.0), joint = pn * delta * L / h;
    EXPECT_NEAR(normal / joint, 1.0, 3 * delta) << "delta " << delta;
    EXPECT_NEAR(Fx - Fy, 0.0, 1e-9 * joint) << "the force is normal to the face";
  }
  fdem::FdemMesh bare = m;
  bare.joints.clear(), bare.jointElements.clear();
  EXPECT_DOUBLE_EQ(fdem::JointMatchedContactPenalty(bare, pn), pn / 6) << "<a/h> = 1 without joints";
}

// Mass scaling to three times the critical step: mass is added, and the system's own critical
// step (power iteration on the linearised elements and joints) then reaches the target; at a
// third of the critical step the Gershgorin bound asks for no mass anywhere.
TEST(FdemRules, MassScalingReachesItsTargetStep) {
  const fdem::FdemMesh m = JointedBlock(4, 0.04);
  fdem::FdemParameters par = TwcRockParameters(fdem::Damping::None, false);
  fdem::FdemSystem sys;
  ASSERT_EQ(sys.init(m, par), "");
  const double dt0 = sys.criticalTimeStep();
  const double total = [&] { double s = 0; for (double x : sys.masses()) s += x; return s; }();
  EXPECT_EQ(fdem::ScaleMassesToTimeStep(sys, m, par.joint.pn, par.joint.pt, dt0 / 3), 0.0);
  const double added = fdem::ScaleMassesToTimeStep(sys, m, par.joint.pn, par.joint.pt, 3 * dt0);
  sys.refreshMasses();
  const double scaledTotal = [&] { double s = 0; for (double x : sys.masses()) s += x; return s; }();
  EXPECT_GT(added, 1.0) << "nine times the stiffness-to-mass ratio needs more than the mass there was";
  EXPECT_NEAR(added, scaledTotal / total - 1, 1e-12);
  const double dt1 = sys.criticalTimeStep();
  EXPECT_GE(dt1, 3 * dt0 * (1 - 1e-3)) << "dt_crit " << dt0 << " -> " << dt1;
  PetscPrintf(PETSC_COMM_WORLD, "mass scaling: dt_crit %.4e s -> %.4e s (target %.4e s), %.3g of the mass added\n", dt0,
              dt1, 3 * dt0, added);
}

// The contact bound is the formula's over the elements that may touch (12 p_c L_max / a_min + 4 k_t
// over the lightest node), local damping reduces it by 1/sqrt(1 + a) as it does the elements'
// bound, and the two bounds combine in 1/dt^2.
TEST(FdemRules, ContactBoundOnTheStep) {
  const fdem::FdemMesh m = JointedBlock(2, 0.02);
  fdem::FdemParameters par = TwcRockParameters(fdem::Damping::None, true);
  fdem::FdemSystem sys;
  ASSERT_EQ(sys.init(m, par), "");
  const double dtc = fdem::ContactTimeStepBound(sys, m);
  double minMass = INFINITY;
  for (double x : sys.masses()) minMass = std::min(minMass, x);
  const double Lmax = 0.01 * std::sqrt(2.0), amin = 0.01 / std::sqrt(2.0);
  const double k = 12 * par.contactParameters.penalty * Lmax / amin + 4 * par.contactParameters.tangentialStiffness();
  EXPECT_NEAR(dtc, 2 / std::sqrt(k / minMass), 1e-12 * dtc);
  fdem::FdemParameters damped = par;
  damped.damping = fdem::Damping::Local;
  fdem::FdemSystem sysDamped;
  ASSERT_EQ(sysDamped.init(m, damped), "");
  EXPECT_NEAR(fdem::ContactTimeStepBound(sysDamped, m), dtc / std::sqrt(1 + damped.localDamping), 1e-12 * dtc);
  EXPECT_EQ(fdem::CombinedTimeStep(1e-7, 0.0), 1e-7);
  EXPECT_NEAR(fdem::CombinedTimeStep(3e-8, 4e-8), 2.4e-8, 1e-20);  // 1/dt^2 = 1/9 + 1/16 (x 1e16)
}
