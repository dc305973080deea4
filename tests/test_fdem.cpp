// The FDEM on the DMPlex (-mech fdem): zones and joints built from the mesh, the consistency of
// the fracture-zone / continuum interface, and verification against the exact solutions on the
// quarter annulus of report 3.5 (rollers on the symmetry lines) and on Kirsch's plate, run to
// equilibrium by dynamic relaxation with the stop rule. The shared-node FDEM is the P1 (CST)
// discretisation, so the expected L2 orders are those of P1: displacement 2, stress 1.
#include <limits>
#include <map>
#include <set>

#include "physics/darcy/darcy.hpp"
#include "app/mechanics.hpp"
#include "physics/fdem/rigid_motion.hpp"
#include "physics/fdem/loads.hpp"
#include "physics/fdem/model.hpp"
#include "physics/fdem/perturb.hpp"
#include "physics/fdem/system.hpp"
#include "poro_cases.hpp"
#include "support.hpp"

using namespace breakout;
using namespace breakout::test;
using analytic::TractionConvention;

namespace {

MeshOptions QuarterAnnulus(double h, int refine) {
  MeshOptions mo = Annulus(h, refine, 1);
  mo.kind = SceneKind::QuarterDisc;
  return mo;
}

MechanicsOptions Problem(double P_o, double confinement, TractionConvention convention) {
  MechanicsOptions o;
  o.kind = MechKind::Fdem;
  ElasticityProblem& p = o.problem;  // rho 2580, E 4.7 GPa, nu 0.26 (report 3.5)
  p.flow.P_o = P_o;
  p.flow.P_w = 0;
  p.confinement = confinement;
  p.convention = convention;
  p.rollers = {{"bottom", 1}, {"left", 0}};
  return o;
}

FdemOptions Quiet(double fractureRadius = 0) {
  FdemOptions f;
  f.fractureRadius = fractureRadius;
  f.monitorSeconds = 0;
  return f;
}

std::string OrderText(const std::vector<double>& e, size_t i) {
  return i ? std::to_string(Order(e[i - 1], e[i])).substr(0, 4) : "-";
}

}  // namespace

TEST(FdemMesh, ZonesNodesAndJointsFollowTheMesh) {
  auto mesh = MakeMesh(PETSC_COMM_WORLD, QuarterAnnulus(0.4, 1), "fdem-zones");
  ASSERT_TRUE(mesh);
  PetscInt eStart, eEnd;
  DMPlexGetHeightStratum(mesh->dm, 1, &eStart, &eEnd);
  size_t interior = 0;
  for (PetscInt e = eStart; e < eEnd; ++e) {
    PetscInt n;
    DMPlexGetSupportSize(mesh->dm, e, &n);
    interior += n == 2;
  }
  const size_t nc = mesh->cellVertices.size() / 3, nv = mesh->vertexXY.size() / 2;
  fdem::FdemMesh continuum, jointed, mixed;
  ASSERT_PETSC(fdem::BuildFdemMesh(*mesh, 0.0, {"well", "outer"}, continuum));
  ASSERT_PETSC(fdem::BuildFdemMesh(*mesh, -1.0, {"well", "outer"}, jointed));
  ASSERT_PETSC(fdem::BuildFdemMesh(*mesh, 1.5, {"well", "outer"}, mixed));
  EXPECT_EQ(continuum.nodes(), nv);
  EXPECT_EQ(continuum.joints.size(), 0u);
  EXPECT_EQ(jointed.nodes(), 3 * nc);
  EXPECT_EQ(jointed.joints.size(), interior);
  // Mixed: own nodes for the zone's cells, shared ones for the vertices of the other cells; a
  // joint on every interior edge with a zone cell on either side.
  size_t zone = 0, zoneEdges = 0;
  std::set<PetscInt> continuumVertices;
  for (size_t c = 0; c < nc; ++c) {
    if (mixed.fractureZone[c]) ++zone;
    else for (int k = 0; k < 3; ++k) continuumVertices.insert(mesh->cellVertices[3 * c + k]);
  }
  for (PetscInt e = eStart; e < eEnd; ++e) {
    PetscInt n;
    const PetscInt* s;
    DMPlexGetSupportSize(mesh->dm, e, &n);
    DMPlexGetSupport(mesh->dm, e, &s);
    if (n == 2 && (mixed.fractureZone[s[0]] || mixed.fractureZone[s[1]])) ++zoneEdges;
  }
  EXPECT_GT(zone, 0u);
  EXPECT_LT(zone, nc);
  EXPECT_EQ(mixed.nodes(), 3 * zone + continuumVertices.size());
  EXPECT_EQ(mixed.joints.size(), zoneEdges);
  // Every joint joins two coincident edges, and each side's edge runs counter-clockwise in its
  // own triangle with the other side reversed.
  for (const auto& j : mixed.joints) {
    EXPECT_EQ(mixed.nodeVertex[j.a1], mixed.nodeVertex[j.a2]);
    EXPECT_EQ(mixed.nodeVertex[j.b1], mixed.nodeVertex[j.b2]);
    EXPECT_NE(j.a1 == j.a2 && j.b1 == j.b2, true) << "a joint between shared nodes";
  }
  // Boundary segments cover the well and outer arcs: each chord l subtends the arc 2R asin(l/2R)
  // (its nodes lie on the circle), and the arcs add up to the quarter circle.
  for (const char* label : {"well", "outer"}) {
    const double R = std::string(label) == "well" ? 0.5 : 3.0;
    double arcs = 0;
    for (const auto& s : jointed.segmentsOf(label)) {
      const double l = std::hypot(jointed.x0[2 * s.b] - jointed.x0[2 * s.a], jointed.x0[2 * s.b + 1] - jointed.x0[2 * s.a + 1]);
      arcs += 2 * R * std::asin(l / (2 * R));
    }
    EXPECT_NEAR(arcs, 0.5 * M_PI * R, 1e-9) << label;
  }
}

// A uniform strain on every node (all copies of a vertex moved alike): the joints stay closed, and
// the forces on the copies of each interior vertex -- zone nodes, continuum nodes, and both across
// the interface -- sum to zero. A missing or doubled element or joint at the interface breaks it.
TEST(FdemMesh, InterfaceBetweenZonesPassesAUniformStrain) {
  auto mesh = MakeMesh(PETSC_COMM_WORLD, QuarterAnnulus(0.4, 1), "fdem-interface");
  ASSERT_TRUE(mesh);
  fdem::FdemMesh fm;
  ASSERT_PETSC(fdem::BuildFdemMesh(*mesh, 1.5, {"well", "outer", "left", "bottom"}, fm));
  fdem::FdemParameters par;
  par.cst.G = 1.8e9, par.cst.lambda = 2.1e9;
  par.joint = {2.35e11, 2.35e12, 1e6};
  fdem::FdemSystem sys;
  ASSERT_EQ(sys.init(fm, par), "");
  const double A[2][2] = {{1e-4, 3e-5}, {-2e-5, 2e-4}};
  std::vector<double> x(fm.x0), v(fm.x0.size(), 0.0), f(fm.x0.size());
  for (size_t n = 0; n < fm.nodes(); ++n)
    for (int i = 0; i < 2; ++i) x[2 * n + i] += A[i][0] * fm.x0[2 * n] + A[i][1] * fm.x0[2 * n + 1];
  size_t bad;
  ASSERT_TRUE(sys.internalForces(x.data(), v.data(), f.data(), &bad));
  std::set<std::int32_t> boundary;
  for (const char* l : {"well", "outer", "left", "bottom"})
    for (std::int32_t n : fm.nodesOf(l)) boundary.insert(fm.nodeVertex[n]);
  std::map<std::int32_t, std::array<double, 2>> sum;
  double scale = 0;
  for (size_t n = 0; n < fm.nodes(); ++n) {
    sum[fm.nodeVertex[n]][0] += f[2 * n], sum[fm.nodeVertex[n]][1] += f[2 * n + 1];
    scale = std::max(scale, std::hypot(f[2 * n], f[2 * n + 1]));
  }
  size_t checked = 0;
  for (const auto& [vertex, s] : sum) {
    if (boundary.count(vertex)) continue;
    ++checked;
    // Rounding: positions of O(1 m) carry strains of 1e-4 to about 1e-15 absolute, 1e-11 relative.
    EXPECT_LT(std::hypot(s[0], s[1]), 1e-10 * scale) << "vertex " << vertex;
  }
  EXPECT_GT(checked, 20u);
  // Some joints tie zone nodes to the continuum's shared nodes.
  size_t interfaceJoints = 0;
  for (size_t j = 0; j < fm.joints.size(); ++j)
    interfaceJoints += fm.fractureZone[fm.jointElements[2 * j]] != fm.fractureZone[fm.jointElements[2 * j + 1]];
  EXPECT_GT(interfaceJoints, 5u);
}

// The analytic solutions are small-strain; the FDEM triangle is finite-strain (B = F F^T), which
// at the report's 1 MPa (strain 2e-4) differs from them by O(strain) -- comparable to the P1
// error on fine meshes. The order study therefore runs the same cases at 10 kPa (strain 2e-6,
// under 1 % of the finest P1 error; relative errors of a linear problem do not depend on the
// load), and the finite-strain effect is measured on its own below. (Much smaller loads meet the
// rounding of absolute positions: strains of 1e-7 carry 1e-14 of noise, an out-of-balance floor
// near 2e-7.)
constexpr double kLinearLoad = 1e-2;

// Bonded FDEM (shared nodes) against the exact solutions: observed orders on four meshes, and
// the distance to the static P1 FE solution on the same mesh.
TEST(FdemVerification, BondedFdemConvergesLikeP1OnTheCylinderCases) {
  for (const auto& c : kPoroCases) {
    std::vector<double> u, s, gap;
    for (int level = 0; level < 4; ++level) {
      auto mesh = MakeMesh(PETSC_COMM_WORLD, QuarterAnnulus(0.4, level), "fdem-verify");
      ASSERT_TRUE(mesh);
      MechanicsOptions o = Problem(kLinearLoad * c.P_o, kLinearLoad * c.confinement, c.convention);
      MechanicsResult r, fe;
      ASSERT_PETSC(RunFdem(*mesh, o, Quiet(), r));
      o.kind = MechKind::Fe;
      ASSERT_PETSC(RunStaticFe(*mesh, o, fe));
      double d2 = 0, n2 = 0;
      for (size_t i = 0; i < r.vertexDisplacement.size(); ++i)
        d2 += std::pow(r.vertexDisplacement[i] - fe.vertexDisplacement[i], 2), n2 += std::pow(fe.vertexDisplacement[i], 2);
      u.push_back(r.uError);
      s.push_back(r.hoopError);
      gap.push_back(std::sqrt(d2 / n2));
      PetscPrintf(PETSC_COMM_WORLD, "FDEM %s: level %d, %zu cells, u L2 rel. error %.4e (order %s), hoop stress %.4e "
                  "(order %s); |u_fdem - u_fe|/|u_fe| at the vertices %.2e\n",
                  c.name, level, mesh->cellVertices.size() / 3, r.uError, OrderText(u, level).c_str(), r.hoopError,
                  OrderText(s, level).c_str(), gap.back());
    }
    EXPECT_NEAR(Order(u[2], u[3]), 2.0, 0.2) << c.name;
    EXPECT_NEAR(Order(s[2], s[3]), 1.0, 0.2) << c.name;
    // Dry, the FDEM and FE solve the same discrete problem: the gap is what the relaxation left.
    // Wet, the FDEM shares the element's seepage force equally (docs/design.md
    // "Governing equations") where FE weights it with the shape functions: two O(h^2) schemes,
    // whose gap falls at order 2 and stays below the error itself.
    if (c.P_o == 0) {
      EXPECT_LT(gap[3], 1e-2 * u[3]) << c.name;
    } else {
      EXPECT_LT(gap[3], 0.5 * u[3]) << c.name;
      EXPECT_GT(Order(gap[2], gap[3]), 1.8) << c.name;
    }
  }
}

// At the report's loads the finite-strain triangle departs from the small-strain reference by a
// relative amount of the order of the strain, proportional to the load: measured against the P1
// FE solution on the same mesh at 1 MPa and 0.1 MPa (case c, effective).
TEST(FdemVerification, FiniteStrainDepartureIsOfTheOrderOfTheStrain) {
  auto mesh = MakeMesh(PETSC_COMM_WORLD, QuarterAnnulus(0.4, 1), "fdem-finite");
  ASSERT_TRUE(mesh);
  std::vector<double> gaps;
  for (double load : {1e6, 1e5}) {
    MechanicsOptions o = Problem(load, load, TractionConvention::Effective);
    MechanicsResult r, fe, rl;
    ASSERT_PETSC(RunFdem(*mesh, o, Quiet(), r));
    MechanicsOptions lin = Problem(kLinearLoad * load, kLinearLoad * load, TractionConvention::Effective);
    ASSERT_PETSC(RunFdem(*mesh, lin, Quiet(), rl));
    double d2 = 0, n2 = 0;
    for (size_t i = 0; i < r.vertexDisplacement.size(); ++i) {
      const double scaled = rl.vertexDisplacement[i] / kLinearLoad;
      d2 += std::pow(r.vertexDisplacement[i] - scaled, 2), n2 += scaled * scaled;
    }
    gaps.push_back(std::sqrt(d2 / n2));
    const double strain = load / o.problem.material.E;
    PetscPrintf(PETSC_COMM_WORLD, "FDEM finite strain at %.0e Pa (strain ~ %.1e): |u - u_linear|/|u_linear| = %.3e\n",
                load, strain, gaps.back());
    EXPECT_LT(gaps.back(), 5 * strain);
    EXPECT_GT(gaps.back(), 0.1 * strain);
  }
  EXPECT_NEAR(gaps[0] / gaps[1], 10.0, 1.0);  // proportional to the load
}

// Kirsch (report 6.1 rock, far-field stresses at 1 % of the report's to stay linear; hole radius
// 0.1 m) on a quarter plate of half edge 0.5 m with the exact traction on the outer sides:
// bonded FDEM, u order 2 and hoop stress order 1, like the P1 FE test.
TEST(FdemVerification, KirschWithExactTractionsConverges) {
  std::vector<double> u, s;
  for (int level = 0; level < 4; ++level) {
    MeshOptions mo;
    mo.kind = SceneKind::QuarterSquare;
    mo.R_w = 0.1;
    mo.L = 1.0;
    mo.h_well = 0.02;
    mo.h_outer = 0.1;
    mo.refine = level;
    auto mesh = MakeMesh(PETSC_COMM_WORLD, mo, "fdem-kirsch");
    ASSERT_TRUE(mesh);
    MechanicsOptions o = Problem(0, 0, TractionConvention::Effective);
    ElasticityProblem& p = o.problem;
    p.material.E = 19.5e9, p.material.nu = 0.265, p.rho = 2000;
    p.flow.R_w = 0.1;
    p.outerLoad = ElasticityProblem::OuterLoad::KirschExact;
    p.S_x = -12.76e6 * kLinearLoad, p.S_y = -25.51e6 * kLinearLoad;
    MechanicsResult r;
    ASSERT_PETSC(RunFdem(*mesh, o, Quiet(), r));
    ASSERT_EQ(r.reference, Reference::Kirsch);
    u.push_back(r.uError);
    s.push_back(r.hoopError);
    PetscPrintf(PETSC_COMM_WORLD, "FDEM Kirsch, exact tractions: level %d, %zu cells, u L2 rel. error %.4e (order %s), "
                "hoop stress %.4e (order %s)\n", level, mesh->cellVertices.size() / 3, r.uError,
                OrderText(u, level).c_str(), r.hoopError, OrderText(s, level).c_str());
  }
  EXPECT_NEAR(Order(u[2], u[3]), 2.0, 0.2);
  EXPECT_NEAR(Order(s[2], s[3]), 1.0, 0.2);
}

// Case c with the pore pressure of a Darcy P1 solve (homogeneous k) instead of the analytic
// Thiem field: the same orders, the Darcy error being of the same order as the mechanics'. The
// static FE P1 path takes the same pressure as an auxiliary field: it must pass the same checks,
// and as both integrate the constant per-cell gradient of the P1 pressure against the P1 basis
// (area/3 per node), the two meet to the FDEM's stop tolerance and its finite strain (the
// 1.6e-6 of the dry case at this load).
TEST(FdemVerification, DarcyPressureCaseCConvergesForFdemAndFe) {
  std::vector<double> u, s, ufe, sfe;
  for (int level = 0; level < 4; ++level) {
    auto mesh = MakeMesh(PETSC_COMM_WORLD, QuarterAnnulus(0.4, level), "fdem-darcy");
    ASSERT_TRUE(mesh);
    DarcyOptions d;
    d.P_o = 1e6 * kLinearLoad;
    d.P_w = 0;
    PermeabilityOptions po;
    PermeabilityField k = MakePermeability(*mesh, po);
    DarcySolver darcy;
    ASSERT_PETSC(darcy.setup(*mesh, d, k));
    ASSERT_PETSC(darcy.solve());
    MechanicsOptions o = Problem(d.P_o, 1e6 * kLinearLoad, TractionConvention::Total);
    ASSERT_PETSC(darcy.vertexPressure(o.problem.vertexPressure));
    MechanicsResult r, fe;
    ASSERT_PETSC(RunFdem(*mesh, o, Quiet(), r));
    o.kind = MechKind::Fe;
    ASSERT_PETSC(RunStaticFe(*mesh, o, fe));
    u.push_back(r.uError);
    s.push_back(r.hoopError);
    ufe.push_back(fe.uError);
    sfe.push_back(fe.hoopError);
    double d2 = 0, n2 = 0;
    for (size_t i = 0; i < fe.vertexDisplacement.size(); ++i)
      d2 += std::pow(r.vertexDisplacement[i] - fe.vertexDisplacement[i], 2), n2 += std::pow(fe.vertexDisplacement[i], 2);
    const double gap = std::sqrt(d2 / n2);
    PetscPrintf(PETSC_COMM_WORLD, "poro case c, total, Darcy pressure: level %d, FDEM u L2 rel. error %.4e (order %s), "
                "hoop %.4e (order %s); FE P1 u %.4e (order %s), hoop %.4e (order %s); FDEM-FE gap %.2e\n", level,
                r.uError, OrderText(u, level).c_str(), r.hoopError, OrderText(s, level).c_str(), fe.uError,
                OrderText(ufe, level).c_str(), fe.hoopError, OrderText(sfe, level).c_str(), gap);
    EXPECT_LT(gap, 1e-5) << "level " << level;
  }
  EXPECT_NEAR(Order(u[2], u[3]), 2.0, 0.25);
  EXPECT_NEAR(Order(s[2], s[3]), 1.0, 0.2);
  EXPECT_NEAR(Order(ufe[2], ufe[3]), 2.0, 0.25);
  EXPECT_NEAR(Order(sfe[2], sfe[3]), 1.0, 0.2);
}

// Intact joints everywhere (the report's fracture-zone FDEM) against the shared-node continuum on
// the same mesh: the joints add a compliance h/p per joint, so the displacement difference falls
// as 1/p_n (p_t = 10 p_n, the report's ratio). At p_n = 50 E it is a few per cent (see
// docs/fdem.md: the 1 % at 50 E does not hold for the p/h law of docs/design.md
// "Joint element").
TEST(FdemVerification, IntactJointsApproachTheContinuumAsOneOverPenalty) {
  auto mesh = MakeMesh(PETSC_COMM_WORLD, QuarterAnnulus(0.4, 0), "fdem-joints");
  ASSERT_TRUE(mesh);
  MechanicsOptions o = Problem(1e6 * kLinearLoad, 1e6 * kLinearLoad, TractionConvention::Effective);
  MechanicsResult bonded;
  ASSERT_PETSC(RunFdem(*mesh, o, Quiet(0), bonded));
  std::vector<double> diff;
  for (double ratio : {50.0, 200.0}) {
    FdemOptions f = Quiet(-1);
    f.pn = ratio * o.problem.material.E;
    f.pt = 10 * f.pn;
    MechanicsResult r;
    ASSERT_PETSC(RunFdem(*mesh, o, f, r));
    double d2 = 0, n2 = 0;
    for (size_t i = 0; i < r.vertexDisplacement.size(); ++i)
      d2 += std::pow(r.vertexDisplacement[i] - bonded.vertexDisplacement[i], 2), n2 += std::pow(bonded.vertexDisplacement[i], 2);
    diff.push_back(std::sqrt(d2 / n2));
    PetscPrintf(PETSC_COMM_WORLD, "FDEM intact joints p_n = %g E: |u_joints - u_bonded|/|u_bonded| = %.3e\n", ratio,
                diff.back());
  }
  EXPECT_LT(diff[0], 0.05);
  EXPECT_NEAR(diff[0] / diff[1], 4.0, 0.6);
}

// The two TS paths step the same scheme: PETSc's TSBASICSYMPLECTIC type 1 and breakout's own.
TEST(FdemTs, BasicSymplecticAndOwnTypeGiveTheSameSteps) {
  auto mesh = MakeMesh(PETSC_COMM_WORLD, QuarterAnnulus(0.4, 0), "fdem-ts");
  ASSERT_TRUE(mesh);
  MechanicsOptions o = Problem(1e4, 1e4, TractionConvention::Effective);
  FdemOptions f = Quiet();
  f.stop = false;
  f.maxSteps = 500;
  MechanicsResult a, b;
  ASSERT_PETSC(RunFdem(*mesh, o, f, a));
  f.ts = FdemOptions::Ts::BasicSymplectic;
  ASSERT_PETSC(RunFdem(*mesh, o, f, b));
  double d = 0, n = 0;
  for (size_t i = 0; i < a.vertexDisplacement.size(); ++i)
    d = std::max(d, std::fabs(a.vertexDisplacement[i] - b.vertexDisplacement[i])), n = std::max(n, std::fabs(a.vertexDisplacement[i]));
  EXPECT_LT(d, 1e-10 * n);
  EXPECT_GT(n, 0);
}

// A NaN that appears in the state is caught by the step that meets it, with an element touching
// the node, not left to spread.
TEST(FdemSystem, NonFiniteStateIsDetectedWithItsElement) {
  auto mesh = MakeMesh(PETSC_COMM_WORLD, QuarterAnnulus(0.4, 0), "fdem-nan");
  ASSERT_TRUE(mesh);
  fdem::FdemMesh fm;
  ASSERT_PETSC(fdem::BuildFdemMesh(*mesh, 0, {"well", "outer"}, fm));
  fdem::FdemParameters par;
  par.cst.G = 1.8e9, par.cst.lambda = 2.1e9;
  par.damping = fdem::Damping::None;
  fdem::FdemSystem sys;
  ASSERT_EQ(sys.init(fm, par), "");
  const double dt = 0.5 * sys.criticalTimeStep();
  std::size_t bad = 0;
  bool nonFinite = false;
  ASSERT_TRUE(sys.step(dt, 1.0, &bad, &nonFinite));
  const std::size_t node = fm.triangles[3 * 7 + 1];
  sys.v()[2 * node] = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(sys.step(dt, 1.0, &bad, &nonFinite));
  EXPECT_TRUE(nonFinite);
  bool touches = false;
  for (int k = 0; k < 3; ++k) touches |= static_cast<std::size_t>(fm.triangles[3 * bad + k]) == node;
  EXPECT_TRUE(touches) << "element " << bad;
}

// The ensemble perturbation (-fdem_perturb_seed, physics/fdem/perturb.hpp): a seed gives the same
// member every time, different seeds give different members, no node moves farther than the
// length, a constrained component does not move, and the displacements fill the disc uniformly
// (E[r^2] = L^2 / 2, checked to 4 standard errors of the sample mean: Var r^2 = L^4 / 12).
TEST(FdemEnsemble, PerturbationIsSeededBoundedUniformAndLeavesConstrainedComponents) {
  const std::size_t nodes = 4000;
  const double L = 1e-3;
  auto isConstrained = [](std::size_t dof) { return dof % 7 == 0; };
  std::vector<double> a(2 * nodes, 1.0), b(2 * nodes, 1.0), c(2 * nodes, 1.0);
  const double largest = fdem::PerturbNodePositions(a.data(), nodes, 42, L, isConstrained);
  fdem::PerturbNodePositions(b.data(), nodes, 42, L, isConstrained);
  fdem::PerturbNodePositions(c.data(), nodes, 43, L, isConstrained);
  EXPECT_EQ(a, b) << "the same seed must give the same member";
  EXPECT_NE(a, c) << "another seed must give another member";
  double sumR2 = 0, farthest = 0;
  std::size_t full = 0;
  for (std::size_t n = 0; n < nodes; ++n) {
    const double dx = a[2 * n] - 1.0, dy = a[2 * n + 1] - 1.0;
    for (int k = 0; k < 2; ++k) {
      if (isConstrained(2 * n + k)) {
        EXPECT_EQ(a[2 * n + k], 1.0) << "constrained dof " << 2 * n + k << " moved";
      }
    }
    farthest = std::max(farthest, std::hypot(dx, dy));
    if (!isConstrained(2 * n) && !isConstrained(2 * n + 1)) sumR2 += dx * dx + dy * dy, ++full;
  }
  EXPECT_LE(farthest, L * (1 + 1e-12));
  EXPECT_GT(farthest, 0.99 * L);
  EXPECT_NEAR(largest, farthest, 1e-15);
  const double meanR2 = sumR2 / full, se = L * L / std::sqrt(12.0 * full);
  EXPECT_NEAR(meanR2, 0.5 * L * L, 4 * se) << "not uniform in the disc";
}

// The rigid rotation measure (physics/fdem/rigid_motion.hpp): exact for a rigid rotation about
// any point, zero for a rigid translation and for a uniform strain of a point-symmetric node set.
TEST(FdemRigidMotion, RotationSineIsExactForARigidRotationAndBlindToTranslationAndStrain) {
  std::vector<double> x0;
  for (int i = -3; i <= 3; ++i)
    for (int j = -2; j <= 2; ++j) x0.push_back(0.7 + 0.1 * i), x0.push_back(-0.4 + 0.05 * j);
  const std::size_t n = x0.size() / 2;
  const double theta = 0.1, c = std::cos(theta), s = std::sin(theta), px = 5.0, py = -2.0;
  std::vector<double> rotated(x0.size()), moved(x0.size()), strained(x0.size());
  for (std::size_t i = 0; i < n; ++i) {
    const double dx = x0[2 * i] - px, dy = x0[2 * i + 1] - py;  // about a point far from the body
    rotated[2 * i] = px + c * dx - s * dy, rotated[2 * i + 1] = py + s * dx + c * dy;
    moved[2 * i] = x0[2 * i] + 0.3, moved[2 * i + 1] = x0[2 * i + 1] - 0.2;
    strained[2 * i] = 0.7 + (x0[2 * i] - 0.7) * 1.01, strained[2 * i + 1] = -0.4 + (x0[2 * i + 1] + 0.4) * 0.98;
  }
  EXPECT_NEAR(fdem::RigidRotationSine(x0.data(), rotated.data(), n), s, 1e-12);
  EXPECT_NEAR(fdem::RigidRotationSine(x0.data(), moved.data(), n), 0.0, 1e-12);
  EXPECT_NEAR(fdem::RigidRotationSine(x0.data(), strained.data(), n), 0.0, 1e-12);
}
