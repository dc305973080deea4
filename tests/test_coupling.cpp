// Two-way hydro-mechanics (physics/coupling): the cubic-law permeability of opened joints, the
// cavity that follows removal, and the seepage force recomputed after a re-solve.
#include <gtest/gtest.h>

#include <cmath>

#include "physics/darcy/darcy.hpp"
#include "physics/analytic/thiem.hpp"
#include "physics/coupling/flow_coupling.hpp"
#include "physics/fdem/loads.hpp"
#include "physics/fdem/model.hpp"
#include "physics/fdem/laws/munjiza_mixed.hpp"
#include "physics/fdem/system.hpp"
#include "support.hpp"

namespace breakout::test {
namespace {

// The mean of max(0, w)^3 along a joint, against a 2000-point midpoint rule of the linear opening.
TEST(Coupling, MeanCubedOpeningIsTheIntegralOfTheCubedPositiveOpening) {
  const double cases[][2] = {{1e-4, 1e-4}, {2e-4, 0.5e-4}, {0.5e-4, 2e-4}, {1e-4, -3e-4}, {-1e-4, 2e-4}, {-1e-4, -1e-4}, {0, 1e-4}};
  for (const auto& c : cases) {
    double sum = 0;
    const int n = 2000;
    for (int i = 0; i < n; ++i) {
      const double s = (i + 0.5) / n, w = std::max(0.0, c[0] + s * (c[1] - c[0]));
      sum += w * w * w / n;
    }
    const double exact = coupling::MeanCubedOpening(c[0], c[1]);
    // The midpoint rule's error on a kinked cubic: below 1e-5 of the largest w^3 at n = 2000.
    const double scale = std::pow(std::max({c[0], c[1], 0.0}), 3);
    EXPECT_NEAR(exact, sum, 1e-5 * scale + 1e-300) << c[0] << " " << c[1];
  }
}

// A disc with a hole and element edges along x = 0 (a straight crack path from the wall to the
// outer circle), every cell in the fracture zone.
struct CrackScene {
  std::unique_ptr<Mesh> mesh;
  fdem::FdemMesh fm;
  fdem::FdemSystem sys;
  ElasticityProblem problem;
  PermeabilityField rock;
  DarcySolver darcy;
  DarcyOptions darcyOpts;
  coupling::FlowCoupling flow;
  std::vector<double> elementPressure;
};

void BuildCrackScene(CrackScene& s, const std::string& name, double h, double k, double wellPressure = 0,
                     double anisotropy = 1.0, coupling::PoreFlow flow = coupling::PoreFlow::Darcy) {
  MeshOptions mo = Annulus(h, 0);
  mo.embedDiameter = true;
  s.mesh = MakeMesh(PETSC_COMM_WORLD, mo, name);
  ASSERT_TRUE(s.mesh);
  ASSERT_EQ(fdem::BuildFdemMesh(*s.mesh, -1.0, {"well", "outer"}, s.fm), 0);
  fdem::FdemParameters par;
  par.cst.G = 1.87e9, par.cst.lambda = 2.2e9;
  par.joint = {2.35e11, 2.35e12, 0.81e6};
  par.jointLaw = fdem::JointLawChoice::Of<fdem::MunjizaMixedLaw>({});  // G_I 10, G_II 30, c 3.5 MPa, tan phi 0.39
  ASSERT_TRUE(s.sys.init(s.fm, par).empty());
  s.darcyOpts.P_w = 0, s.darcyOpts.P_o = 1e6, s.darcyOpts.mu = 1e-3;
  PermeabilityOptions po;
  po.k = k;
  po.anisotropy = anisotropy;  // k_minor / k_major, k_major along x
  s.rock = MakePermeability(*s.mesh, po);
  ASSERT_EQ(s.darcy.setup(*s.mesh, s.darcyOpts, s.rock), 0);
  ASSERT_EQ(s.darcy.solve(), 0);
  s.problem.flow = analytic::Thiem{0.5, 3.0, 0.0, 1e6, k, 1e-3};
  s.problem.alpha = 1.0;
  s.problem.wellPressure = wellPressure;  // the effective convention (the default): on the skeleton as it is
  ASSERT_EQ(s.darcy.vertexPressure(s.problem.vertexPressure), 0);
  ASSERT_EQ(fdem::ApplyLoads(*s.mesh, s.fm, s.problem, s.sys), 0);
  s.elementPressure.assign(s.sys.elements(), 0.0);
  coupling::CouplingOptions co;
  co.flow = flow;
  ASSERT_EQ(s.flow.setup(*s.mesh, s.darcy, s.rock, co), 0);
  ASSERT_EQ(s.flow.attach(s.sys, s.fm, s.problem, &s.elementPressure), 0);
}

// Opens the crack x = 0, y > 0 by w (the elements right of it move along x) and marks its joints
// broken; returns its joints' count and adds their length to *length.
std::size_t OpenCrack(CrackScene& s, double w, double* length = nullptr) {
  const double* x0 = s.sys.x0().data();
  const auto& conn = s.sys.triangles();
  for (std::size_t e = 0; e < s.sys.elements(); ++e) {
    const double cx = (x0[2 * conn[3 * e]] + x0[2 * conn[3 * e + 1]] + x0[2 * conn[3 * e + 2]]) / 3;
    if (cx > 0)
      for (int k = 0; k < 3; ++k) s.sys.x()[2 * conn[3 * e + k]] = x0[2 * conn[3 * e + k]] + w;
  }
  std::size_t n = 0;
  for (std::size_t j = 0; j < s.sys.joints(); ++j) {
    const fdem::Joint& J = s.fm.joints[j];
    if (std::fabs(x0[2 * J.a1]) < 1e-9 && std::fabs(x0[2 * J.b1]) < 1e-9 && x0[2 * J.a1 + 1] > 0) {
      s.sys.breakJoint(j);
      if (length) *length += std::fabs(x0[2 * J.b1 + 1] - x0[2 * J.a1 + 1]);
      ++n;
    }
  }
  return n;
}

// A single crack of aperture w from the wall (P_w) to the outer circle (P_o), in a rock 1e-17 m^2:
// the flow into the well less the uncracked rock's is the parallel-plate rate
// Q = (w^3/12) (P_o - P_w) / (mu (R_o - R_w)) per unit thickness. (C1) with P1 is exact along a
// straight crack (the crack cells' k acts only along the crack edges, whose pressure gradient the
// two edge vertices fix: the 1-D linear FE of the crack, exact for its linear pressure), so what
// differs is the rock's flow disturbed by the crack, of order k_rock R / (w^3/12) = 3e-4 here; the
// issue's tolerance is 5 %.
TEST(Coupling, SingleOpenedCrackCarriesTheParallelPlateFlowRate) {
  CrackScene s;
  BuildCrackScene(s, "crack", 0.25, 1e-17);
  DarcyFluxes before;
  ASSERT_EQ(s.darcy.computeFluxes(before), 0);
  const double w = 1e-4;
  double crackLength = 0;
  const std::size_t crackJoints = OpenCrack(s, w, &crackLength);
  ASSERT_GT(crackJoints, 5u);
  EXPECT_NEAR(crackLength, 2.5, 1e-9) << "the crack's joints span the wall to the outer circle";
  ASSERT_EQ(s.flow.resolveNow(), 0);
  DarcyFluxes after;
  ASSERT_EQ(s.darcy.computeFluxes(after), 0);
  const double exact = w * w * w / 12 * 1e6 / (1e-3 * 2.5);
  const double crack = after.intoWell - before.intoWell;
  const double rel = std::fabs(crack - exact) / exact;
  PetscPrintf(PETSC_COMM_WORLD,
              "crack w = %g m over %zu joints: flow %.6e m^2/s (rock alone %.3e) against the parallel plate %.6e: "
              "relative error %.2e; mass balance %.1e\n",
              w, crackJoints, crack, before.intoWell, exact, rel, after.massBalance);
  EXPECT_LT(rel, 0.05);
  EXPECT_LT(rel, 2e-3) << "exact along a straight crack up to the rock's disturbed flow";
  EXPECT_LT(after.massBalance, 1e-10);
}

// Removing a wedge of elements at the wall: the cavity's vertices join 'well' (p = P_w exactly),
// the flow still balances (direct solver: < 1e-10), and the well takes more flow than before (the
// wall moved outward). Before the change the first solve's seepage force is reproduced by a
// re-solve with nothing changed.
TEST(Coupling, RemovedWedgeMovesTheWellBoundaryAndConservesMass) {
  CrackScene s;
  BuildCrackScene(s, "wedge", 0.2, 1e-13);
  const std::vector<double> seepage = s.sys.constantForce();
  ASSERT_EQ(s.flow.resolveNow(), 0);  // nothing removed, nothing cracked
  double diff = 0, norm = 0;
  for (std::size_t i = 0; i < seepage.size(); ++i)
    diff = std::max(diff, std::fabs(s.sys.constantForce()[i] - seepage[i])), norm = std::max(norm, std::fabs(seepage[i]));
  EXPECT_LT(diff, 1e-12 * norm) << "a re-solve of the same problem changed the seepage force";
  DarcyFluxes before;
  ASSERT_EQ(s.darcy.computeFluxes(before), 0);

  const std::size_t removed = s.sys.removeElementsWithin(0.0, 0.5, 0.3);
  ASSERT_GT(removed, 2u);
  ASSERT_EQ(s.flow.resolveNow(), 0);
  EXPECT_EQ(s.flow.stats().cavityCells, removed);
  DarcyFluxes after;
  ASSERT_EQ(s.darcy.computeFluxes(after), 0);
  const auto& p = s.flow.vertexPressure();
  double wall = 0, innerMin = INFINITY;
  for (std::size_t e = 0; e < s.sys.elements(); ++e) {
    if (!s.sys.removed(e)) continue;
    for (int k = 0; k < 3; ++k) wall = std::max(wall, std::fabs(p[s.mesh->cellVertices[3 * e + k]] - 0.0));
  }
  for (std::size_t e = 0; e < s.sys.elements(); ++e)
    if (!s.sys.removed(e)) innerMin = std::min(innerMin, s.elementPressure[e]);
  PetscPrintf(PETSC_COMM_WORLD,
              "wedge of %zu cells: |p - P_w| on the cavity vertices <= %.1e Pa; flow into the well %.6e -> %.6e m^2/s; "
              "mass balance %.1e\n",
              removed, wall, before.intoWell, after.intoWell, after.massBalance);
  EXPECT_LE(wall, 1e-9 * 1e6);
  EXPECT_LT(after.massBalance, 1e-10);
  EXPECT_GT(after.intoWell, before.intoWell * (1 + 1e-3));
  EXPECT_GE(innerMin, -1e-6);
  // The removed elements carry no seepage force any more.
  for (std::size_t e = 0; e < s.sys.elements(); ++e) {
    if (!s.sys.removed(e)) continue;
    for (int k = 0; k < 3; ++k)
      for (int c = 0; c < 2; ++c) EXPECT_EQ(s.sys.constantForce()[2 * s.sys.triangles()[3 * e + k] + c], 0.0);
  }
}

// Two wall elements still held by their joint, every other joint of theirs broken, moved into the
// hole together, are a loose fragment: their cells join the cavity at the next permeability check
// (p = P_w on their vertices). Then a wedge is
// removed beside it; with a well pressure of 2 MPa on the skeleton, the boundary loads must still
// integrate the pressure over a closed contour round the cavity (the hole, the fragment's cell,
// the wedge): their resultant is zero, which it is not if the new wall faces carry nothing (it is
// then the pressure times the chord of the removed arc).
TEST(Coupling, LooseFragmentAndWedgeJoinTheCavityAndTheWallPressureFollows) {
  CrackScene s;
  BuildCrackScene(s, "loose", 0.2, 1e-13, 2e6);
  const auto& conn = s.sys.triangles();
  const double* x0 = s.sys.x0().data();
  std::size_t wall = 0;
  double best = INFINITY;
  for (std::size_t e = 0; e < s.sys.elements(); ++e) {
    const double cx = (x0[2 * conn[3 * e]] + x0[2 * conn[3 * e + 1]] + x0[2 * conn[3 * e + 2]]) / 3;
    const double cy = (x0[2 * conn[3 * e] + 1] + x0[2 * conn[3 * e + 1] + 1] + x0[2 * conn[3 * e + 2] + 1]) / 3;
    if (std::hypot(cx - 0.55, cy) < best) best = std::hypot(cx - 0.55, cy), wall = e;
  }
  // Its face neighbour nearest the centre: the fragment is the pair, held by their joint.
  const auto& E = s.sys.jointElements();
  const auto wallId = static_cast<std::int32_t>(wall);
  std::int32_t mate = -1;
  std::size_t bond = 0;
  double nearest = INFINITY;
  for (std::size_t j = 0; j < s.sys.joints(); ++j) {
    if (E[2 * j] != wallId && E[2 * j + 1] != wallId) continue;
    const std::int32_t o = E[2 * j] == wallId ? E[2 * j + 1] : E[2 * j];
    const double cx = (x0[2 * conn[3 * o]] + x0[2 * conn[3 * o + 1]] + x0[2 * conn[3 * o + 2]]) / 3;
    const double cy = (x0[2 * conn[3 * o] + 1] + x0[2 * conn[3 * o + 1] + 1] + x0[2 * conn[3 * o + 2] + 1]) / 3;
    if (std::hypot(cx, cy) < nearest) nearest = std::hypot(cx, cy), mate = o, bond = j;
  }
  ASSERT_GE(mate, 0);
  for (std::size_t j = 0; j < s.sys.joints(); ++j) {
    const bool touches = E[2 * j] == wallId || E[2 * j + 1] == wallId || E[2 * j] == mate || E[2 * j + 1] == mate;
    if (touches && j != bond) s.sys.breakJoint(j);
  }
  for (std::int32_t e : {wallId, mate})
    for (int k = 0; k < 3; ++k) s.sys.x()[2 * conn[3 * e + k]] -= 0.3;  // into the hole, the pair together
  ASSERT_EQ(s.flow.afterStep(s.flow.options().interval), 0);  // a permeability check: loose fragments looked for
  EXPECT_EQ(s.flow.stats().cavityCells, 2u) << "the two-element fragment joins the cavity";
  const auto& p = s.flow.vertexPressure();
  for (std::int32_t e : {wallId, mate})
    for (int k = 0; k < 3; ++k) EXPECT_EQ(p[s.mesh->cellVertices[3 * e + k]], 0.0) << "the fragment's cells are at P_w";

  const std::size_t removed = s.sys.removeElementsWithin(0.0, -0.5, 0.3);
  ASSERT_GT(removed, 2u);
  ASSERT_EQ(s.flow.afterStep(1), 0);  // a removal: the cavity grows at once
  EXPECT_EQ(s.flow.stats().cavityCells, removed + 2);
  double F[2] = {0, 0}, sum = 0;
  const auto& f = s.sys.externalForce();
  for (std::size_t i = 0; i < f.size(); ++i) F[i % 2] += f[i], sum += std::fabs(f[i]);
  PetscPrintf(PETSC_COMM_WORLD, "loose fragment + wedge of %zu: wall loads' resultant (%.2e, %.2e) N/m of %.3e in all\n",
              removed, F[0], F[1], sum);
  EXPECT_LT(std::hypot(F[0], F[1]), 1e-12 * sum);
  EXPECT_GT(sum, 1e4) << "the well pressure acts";
}

// The re-solve trigger and the cap. An anisotropic rock (k_xx = 1e-13, k_yy = 1e-14) with a crack
// along y (the weak axis) adding about 4e-14 along y to its cells: the cells' largest eigenvalue
// (k_xx) does not move, their tensor does by 4 times k_change x 1e-13 -- one re-solve at the next
// check. A crack adding 1e-16 (below k_change) triggers none. A crack of 1 cm (5e-7 m^2) is capped at
// -couple_k_max (1e6 x the rock's largest).
TEST(Coupling, ReSolveFollowsTheTensorChangeAndTheCapHolds) {
  const double k = 1e-13;
  for (int kase = 0; kase < 3; ++kase) {
    CrackScene s;
    BuildCrackScene(s, "trigger-" + std::to_string(kase), 0.25, k, 0, 0.1);
    // The aperture that adds k_add to a crack cell of the mean size: (L/2) w^3 / (12 A) = k_add.
    const double kAdd = kase == 0 ? 4e-14 : 1e-16;
    const double hMean = 0.25, area = 0.433 * hMean * hMean, L = hMean;
    const double w = kase == 2 ? 1e-2 : std::cbrt(kAdd * 12 * area / (0.5 * L));
    OpenCrack(s, w);
    ASSERT_EQ(s.flow.afterStep(s.flow.options().interval), 0);
    const auto& st = s.flow.stats();
    PetscPrintf(PETSC_COMM_WORLD, "trigger case %d: w %.3e m, re-solves %d, largest cell k %.4e m^2, %zu capped\n", kase,
                w, static_cast<int>(st.solves), st.kMaxCell, st.cappedCells);
    if (kase == 0) {
      EXPECT_EQ(st.solves, 1) << "a change along the weak axis must re-solve";
      EXPECT_NEAR(st.kMaxCell, k, 1e-9 * k) << "the largest eigenvalue did not move";
    } else if (kase == 1) {
      EXPECT_EQ(st.solves, 0) << "a change below -couple_k_change must not re-solve";
    } else {
      EXPECT_EQ(st.solves, 1);
      EXPECT_GT(st.cappedCells, 0u);
      EXPECT_LE(st.kMaxCell, 1e6 * k * (1 + 1e-12));
      EXPECT_GT(st.kMaxCell, 0.999 * 1e6 * k);
    }
  }
}

// The tightly coupled reference (-couple_flow darcy_tight) re-solves after every step that changed
// the permeability at all -- a change far below -couple_k_change included -- and skips a step that
// changed nothing. The skip is exact to rounding: solving the unchanged system again only applies
// the Newton correction of the last solution's rounding-level residual, so the reference is the
// one that solves after every step. Bound: 1e-12 of the pressure drop (a backward-stable LU on
// this well-conditioned system lands within ~1e-15 of it).
TEST(Coupling, TightReSolvesAfterEveryChangeAndSkippingAnUnchangedStepIsExact) {
  const double k = 1e-13;
  CrackScene s;
  BuildCrackScene(s, "tight", 0.25, k, 0, 0.1, coupling::PoreFlow::DarcyTight);
  ASSERT_EQ(s.flow.afterStep(1), 0);
  EXPECT_EQ(s.flow.stats().solves, 0) << "nothing changed since the first solve";
  const double hMean = 0.25, area = 0.433 * hMean * hMean, L = hMean;
  const double w = std::cbrt(1e-16 * 12 * area / (0.5 * L));  // adds 1e-3 of k: below the loose threshold
  OpenCrack(s, w);
  ASSERT_EQ(s.flow.afterStep(2), 0);
  EXPECT_EQ(s.flow.stats().solves, 1) << "a change below -couple_k_change re-solves the tight reference";
  const std::vector<double> afterChange = s.flow.vertexPressure();
  ASSERT_EQ(s.flow.afterStep(3), 0);
  EXPECT_EQ(s.flow.stats().solves, 1) << "an unchanged step must not re-solve";
  ASSERT_EQ(s.flow.resolveNow(), 0);  // what the skipped step would have done
  EXPECT_EQ(s.flow.stats().solves, 2);
  double again = 0;
  for (size_t v = 0; v < afterChange.size(); ++v) again = std::max(again, std::fabs(s.flow.vertexPressure()[v] - afterChange[v]));
  EXPECT_LE(again, 1e-12 * 1e6) << "the skipped solve would have changed the pressure";
  PetscPrintf(PETSC_COMM_WORLD, "tight reference: an unchanged system solved again moves the pressure by %.2e Pa (of 1e6)\n",
              again);
  OpenCrack(s, 1.01 * w);
  ASSERT_EQ(s.flow.afterStep(4), 0);
  EXPECT_EQ(s.flow.stats().solves, 3) << "the next change re-solves";
  double dp = 0;
  for (size_t v = 0; v < afterChange.size(); ++v) dp = std::max(dp, std::fabs(s.flow.vertexPressure()[v] - afterChange[v]));
  EXPECT_GT(dp, 0.0);
}

// A rebuild (the cavity grew) starts the next solve from the last pressure, not from the uniform
// (P_w + P_o)/2: right after DarcySolver::rebuild the free vertices hold the last solution, bit
// for bit, and the Dirichlet ones their boundary value.
TEST(Coupling, RebuildStartsFromTheLastPressure) {
  CrackScene s;
  BuildCrackScene(s, "warm", 0.25, 1e-13);
  std::vector<double> last, guess;
  ASSERT_EQ(s.darcy.vertexPressure(last), 0);
  ASSERT_EQ(s.darcy.rebuild(), 0);
  ASSERT_EQ(s.darcy.vertexPressure(guess), 0);
  ASSERT_EQ(guess.size(), last.size());
  std::size_t interior = 0;
  for (std::size_t v = 0; v < last.size(); ++v) {
    EXPECT_EQ(guess[v], last[v]) << "vertex " << v;
    interior += last[v] > 0 && last[v] < 1e6;
  }
  EXPECT_GT(interior, last.size() / 2) << "the check must see free vertices";
  ASSERT_EQ(s.darcy.solve(), 0);
  std::vector<double> again;
  ASSERT_EQ(s.darcy.vertexPressure(again), 0);
  double d = 0;
  for (std::size_t v = 0; v < last.size(); ++v) d = std::max(d, std::fabs(again[v] - last[v]));
  EXPECT_LT(d, 1e-9 * 1e6);
}

}  // namespace
}  // namespace breakout::test
