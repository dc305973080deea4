// Fracture in the assembled FDEM system (joint law, contact, removal, energy ledger) on the TWC
// geometry of report 5.2 (hole 19 mm, disc 95 mm), coarse: the invariants a fracture run must
// keep, on hard cases.
#include <cmath>

#include "app/mechanics.hpp"
#include "physics/fdem/loads.hpp"
#include "physics/fdem/model.hpp"
#include "physics/fdem/system.hpp"
#include "fdem_support.hpp"
#include "support.hpp"

using namespace breakout;
using namespace breakout::test;

namespace {

MeshOptions TwcDisc(double h) { return TwcDiscMesh(h); }

fdem::FdemParameters TwcRock(fdem::Damping damping) { return TwcRockParameters(damping, true); }

std::array<double, 2> Centroid(const fdem::FdemSystem& sys, std::size_t e) {
  const std::int32_t* t = &sys.triangles()[3 * e];
  return {(sys.x()[2 * t[0]] + sys.x()[2 * t[1]] + sys.x()[2 * t[2]]) / 3,
          (sys.x()[2 * t[0] + 1] + sys.x()[2 * t[1] + 1] + sys.x()[2 * t[2] + 1]) / 3};
}

}  // namespace

// A fragment ejected fast into the hole: the wall element on the +x axis is thrown inward at
// 20 m/s (about 2 % of the P-wave speed, far above anything a quasi-static run sees). Its joints
// break, it flies through the hole, and once its centroid enters the removal circle it is removed.
// Undamped, nothing loaded: the initial kinetic energy must be found again as kinetic + strain +
// fracture + friction + removed energy (no energy created beyond the 2 %); no NaN; removal
// only inside d_r; the removed area is the element's. 60 000 steps: the damaged joints left
// behind vibrate undamped long after the removal (step 4490), and with the secant shear
// unloading their Coulomb coupling made the error grow from 1.4 % at 20 000 steps to 278 % at
// 60 000 (docs/fracture.md, Findings).
TEST(Fracture, FragmentEjectedIntoTheHoleIsRemovedWithoutCreatingEnergy) {
  auto mesh = MakeMesh(PETSC_COMM_WORLD, TwcDisc(3e-3), "fracture-eject");
  ASSERT_TRUE(mesh);
  fdem::FdemMesh fm;
  ASSERT_PETSC(fdem::BuildFdemMesh(*mesh, 20e-3, {}, fm));
  fdem::FdemSystem sys;
  ASSERT_EQ(sys.init(fm, TwcRock(fdem::Damping::None)), "");
  sys.trackEnergy(true);
  // The zone element whose centroid is nearest to (R_w, 0).
  std::size_t fragment = 0;
  double best = INFINITY;
  for (std::size_t e = 0; e < sys.elements(); ++e) {
    const auto c = Centroid(sys, e);
    const double d = std::hypot(c[0] - 9.5e-3, c[1]);
    if (fm.fractureZone[e] && d < best) best = d, fragment = e;
  }
  for (int k = 0; k < 3; ++k) sys.v()[2 * sys.triangles()[3 * fragment + k]] = -20.0;
  const double K0 = sys.kineticEnergy();
  double omega;
  const double dt = 0.5 * sys.criticalTimeStep(200, &omega);
  const double removalRadius = 0.5 * 16e-3;
  std::size_t bad;
  bool nonFinite;
  std::size_t removedAt = 0;
  for (std::size_t step = 1; step <= 60000; ++step) {
    sys.setTime(step * dt);
    ASSERT_TRUE(sys.step(dt, 1.0, &bad, &nonFinite)) << "step " << step << (nonFinite ? ": NaN" : ": inverted");
    if (step % 10 == 0 && sys.removeElementsWithin(0, 0, removalRadius) && !removedAt) removedAt = step;
  }
  ASSERT_GT(removedAt, 0u) << "the fragment never reached the removal circle";
  for (std::size_t e = 0; e < sys.elements(); ++e)
    if (sys.removed(e)) {
      const auto c = Centroid(sys, e);
      EXPECT_LT(std::hypot(c[0], c[1]), removalRadius) << "element " << e << " removed outside d_r";
    }
  EXPECT_TRUE(sys.removed(fragment));
  EXPECT_NEAR(sys.fracture().removedArea, sys.references()[fragment].area0, 1e-12 * sys.references()[fragment].area0)
      << "only the fragment left";
  const double stored = sys.kineticEnergy() + sys.strainEnergy() + sys.fractureDissipated() +
                        sys.fracture().frictionDissipated + sys.fracture().removedEnergy;
  PetscPrintf(PETSC_COMM_WORLD,
              "ejected fragment: removed at step %zu; K0 %.5e J/m, now kinetic %.4e + strain %.4e + fracture %.4e + "
              "friction %.4e + removed %.4e = %.5e (relative %.2e); broken joint ends %zu\n",
              removedAt, K0, sys.kineticEnergy(), sys.strainEnergy(), sys.fractureDissipated(),
              sys.fracture().frictionDissipated, sys.fracture().removedEnergy, stored, (stored - K0) / K0,
              sys.fracture().brokenEnds);
  EXPECT_EQ(sys.energy().external, 0.0);
  EXPECT_LT(stored, 1.02 * K0) << "energy created";
  EXPECT_GT(stored, 0.98 * K0) << "energy lost";
}

namespace {
struct ZoneEdgeImpact {
  std::size_t fragment = 0, ringElements = 0;
  double h = 0, freeTravel = 0, travel = 0, vxMin = INFINITY, K0 = 0, stored = 0, friction = 0;
};

// The zone element nearest the +x axis with a joint to a continuum element (the farthest out),
// its joints broken, thrown outward at `speed` into the continuum; undamped, 3000 steps.
void ImpactTheContinuum(double speed, double jointTanPhi, ZoneEdgeImpact& out) {
  auto mesh = MakeMesh(PETSC_COMM_WORLD, TwcDisc(3e-3), "fracture-zone-edge");
  ASSERT_TRUE(mesh);
  fdem::FdemMesh fm;
  ASSERT_PETSC(fdem::BuildFdemMesh(*mesh, 20e-3, {}, fm));
  fdem::FdemSystem sys;
  auto rock = TwcRock(fdem::Damping::None);
  fdem::MunjizaMixedLaw::Parameters joints;
  joints.tanPhi = jointTanPhi;
  rock.jointLaw = fdem::JointLawChoice::Of<fdem::MunjizaMixedLaw>(joints);
  ASSERT_EQ(sys.init(fm, rock), "");
  sys.trackEnergy(true);
  out.fragment = sys.elements();
  double best = -INFINITY;
  const auto& je = sys.jointElements();
  for (std::size_t j = 0; j < sys.joints(); ++j)
    for (int s = 0; s < 2; ++s) {
      const std::size_t e = je[2 * j + s], other = je[2 * j + 1 - s];
      if (!fm.fractureZone[e] || fm.fractureZone[other]) continue;
      const auto c = Centroid(sys, e);
      const double score = c[0] - 10 * std::fabs(c[1]);
      if (score > best) best = score, out.fragment = e;
    }
  ASSERT_LT(out.fragment, sys.elements());
  for (std::size_t e = 0; e < sys.elements(); ++e) out.ringElements += sys.contactRegion(e) && !fm.fractureZone[e];
  for (std::size_t j = 0; j < sys.joints(); ++j)
    if (je[2 * j] == static_cast<std::int32_t>(out.fragment) || je[2 * j + 1] == static_cast<std::int32_t>(out.fragment))
      sys.breakJoint(j);
  const std::int32_t* t = &sys.triangles()[3 * out.fragment];
  for (int k = 0; k < 3; ++k) sys.v()[2 * t[k]] = speed;
  out.K0 = sys.kineticEnergy();
  const double x0 = Centroid(sys, out.fragment)[0];
  out.h = std::sqrt(2 * sys.references()[out.fragment].area0);
  double omega;
  const double dt = 0.5 * sys.criticalTimeStep(200, &omega);
  const std::size_t steps = 3000;
  out.freeTravel = speed * dt * steps;
  std::size_t bad;
  bool nonFinite;
  for (std::size_t step = 1; step <= steps; ++step) {
    sys.setTime(step * dt);
    ASSERT_TRUE(sys.step(dt, 1.0, &bad, &nonFinite)) << "step " << step << (nonFinite ? ": NaN" : ": inverted");
    out.travel = std::max(out.travel, Centroid(sys, out.fragment)[0] - x0);
    out.vxMin = std::min(out.vxMin, (sys.v()[2 * t[0]] + sys.v()[2 * t[1]] + sys.v()[2 * t[2]]) / 3);
  }
  out.friction = sys.fracture().frictionDissipated;
  out.stored = sys.kineticEnergy() + sys.strainEnergy() + sys.fractureDissipated() + out.friction;
}
}  // namespace

// An element on the fracture zone's edge, its joints broken, thrown outward into the bonded
// continuum beyond the zone: the continuum elements touching the zone are contact candidates, so
// it bounces. (They used to be left out, and such an element moved into the continuum
// unopposed: on the 1.5 mm TWC, elements at r = 24-25 mm had moved 2 mm.) Undamped, with the
// Table 3.2.3.1 rock, so the ledger must close (the 2 %) on a hard case:
//  * at 0.2 m/s, the speed of a loosened fragment in the TWC runs, half of the energy goes into
//    contact friction (what this measures: the booking of a slip and of a spring released by a
//    parting pair; mu |F_n| x slip missed 5 %);
//  * at 1 and 20 m/s the impact stress (rho c v: 4 and 80 MPa) damages the neighbours' joints
//    under compression, where f_s = c + sigma_n tan(phi) follows the opening: with the secant
//    shear unloading the ledger read +12 % and +48 % (the joint law's Coulomb coupling,
//    docs/fracture.md); the damaged shear is now a slider under Munjiza's curve.
// In each the fragment stops within a small share of the distance it would fly unopposed, and
// rebounds (its mean velocity turns inward, at more than a tenth of the impact speed).
TEST(Fracture, ElementOnTheZoneEdgeBouncesOffTheContinuum) {
  for (const double speed : {0.2, 1.0, 20.0}) {
    const double tanPhi = 0.39;
    ZoneEdgeImpact r;
    ImpactTheContinuum(speed, tanPhi, r);
    if (HasFatalFailure()) return;
    PetscPrintf(PETSC_COMM_WORLD,
                "zone-edge fragment at %.1f m/s, joints' tan(phi) %.2f (element %zu, h %.2e m, %zu ring elements): "
                "outward travel %.3e m = %.2e of the unopposed %.3e m, rebound velocity %.3f m/s; K0 %.5e "
                "J/m, stored + dissipated %.5e (relative %.2e), of which friction %.3e\n",
                speed, tanPhi, r.fragment, r.h, r.ringElements, r.travel, r.travel / r.freeTravel, r.freeTravel,
                -r.vxMin, r.K0, r.stored, (r.stored - r.K0) / r.K0, r.friction);
    EXPECT_GT(r.ringElements, 0u);
    EXPECT_LT(r.travel, 0.1 * r.freeTravel) << "the fragment went into the continuum at " << speed << " m/s";
    EXPECT_LT(r.vxMin, -0.1 * speed) << "the fragment did not bounce at " << speed << " m/s";
    EXPECT_LT(r.stored, 1.02 * r.K0) << "energy created at " << speed << " m/s";
    EXPECT_GT(r.stored, 0.98 * r.K0) << "energy lost at " << speed << " m/s";
  }
}

// Damping scope "bonded" (-fdem_damping_scope): Cundall's local damping a |F| sign(v) stands in
// for the quasi-static loading of the intact rock; once an element has a broken joint it must
// move by its own dynamics. A wall element with both its joints broken is pushed into the hole by
// a constant force of g per unit mass: undamped, the central-difference update gives exactly
// x_n = g dt^2 n (n + 1)/2, while the "all" scope holds it back to (1 - a) of that. The element
// moves away from its neighbours, so no contact acts. Both elements beside a broken joint move
// undamped: the fragment and its two neighbours, nine nodes.
TEST(Fracture, BondedDampingScopeLetsLooseElementsMoveUndamped) {
  auto mesh = MakeMesh(PETSC_COMM_WORLD, TwcDisc(3e-3), "fracture-scope");
  ASSERT_TRUE(mesh);
  fdem::FdemMesh fm;
  ASSERT_PETSC(fdem::BuildFdemMesh(*mesh, 20e-3, {}, fm));
  std::size_t fragment = 0;
  {
    fdem::FdemSystem probe;
    ASSERT_EQ(probe.init(fm, TwcRock(fdem::Damping::Local)), "");
    double best = INFINITY;
    for (std::size_t e = 0; e < probe.elements(); ++e) {
      const auto c = Centroid(probe, e);
      const double d = std::hypot(c[0] - 9.5e-3, c[1]);
      if (fm.fractureZone[e] && d < best) best = d, fragment = e;
    }
  }
  const double g = 100.0;  // m/s^2, along -x (into the hole)
  const int steps = 2000;
  double moved[2] = {0, 0};
  std::size_t undamped[2] = {0, 0};
  for (int bondedOnly = 0; bondedOnly < 2; ++bondedOnly) {
    fdem::FdemParameters par = TwcRock(fdem::Damping::Local);
    par.dampBondedOnly = bondedOnly;
    fdem::FdemSystem sys;
    ASSERT_EQ(sys.init(fm, par), "");
    std::size_t broken = 0;
    for (std::size_t j = 0; j < sys.joints(); ++j)
      if (sys.jointElements()[2 * j] == static_cast<std::int32_t>(fragment) ||
          sys.jointElements()[2 * j + 1] == static_cast<std::int32_t>(fragment))
        sys.breakJoint(j), ++broken;
    ASSERT_EQ(broken, 2u) << "a wall element: one edge on the hole, two joints";
    for (int k = 0; k < 3; ++k) {
      const std::int32_t n = sys.triangles()[3 * fragment + k];
      sys.externalForce()[2 * n] = -g * sys.masses()[n];
    }
    undamped[bondedOnly] = sys.undampedNodes();
    const double x0 = Centroid(sys, fragment)[0];
    const double dt = 0.5 * sys.criticalTimeStep(200);
    std::size_t bad;
    bool nonFinite;
    for (int n = 1; n <= steps; ++n) {
      sys.setTime(n * dt);
      ASSERT_TRUE(sys.step(dt, 1.0, &bad, &nonFinite));
    }
    moved[bondedOnly] = (x0 - Centroid(sys, fragment)[0]) / (g * dt * dt * steps * (steps + 1) / 2.0);
  }
  PetscPrintf(PETSC_COMM_WORLD,
              "loose element pushed by g: travel / undamped travel = %.6f (scope all, a = 0.8), %.9f (scope bonded); "
              "undamped nodes %zu and %zu\n",
              moved[0], moved[1], undamped[0], undamped[1]);
  EXPECT_EQ(undamped[0], 0u);
  EXPECT_EQ(undamped[1], 9u) << "the loose element and its two neighbours across the broken joints";
  EXPECT_NEAR(moved[1], 1.0, 1e-9) << "the loose element must move undamped";
  // Scope all: the first step starts from v = 0 (no damping), then each step adds (1 - a) g dt:
  // x_n = g dt^2 (n + (1 - a) n (n - 1)/2).
  const double n = steps, held = (n + 0.2 * n * (n - 1) / 2) / (n * (n + 1) / 2);
  EXPECT_NEAR(moved[0], held, 1e-9) << "scope all: local damping takes a = 0.8 of the push";
}

// Near-collapse loading: the TWC at a confinement above its collapse (20 MPa, ramped in 20 P-wave
// transits, so many joints break at once) with local damping, at the report's stiff tangential
// penalty (p_t = 2.35e12 Pa = 500 E) and the computed time step: no NaN, and the energy balance
// (external work = damping + stored + fracture + friction + removed) closes within 2 %.
TEST(Fracture, NearCollapseLoadingKeepsTheEnergyBalance) {
  auto mesh = MakeMesh(PETSC_COMM_WORLD, TwcDisc(3e-3), "fracture-collapse");
  ASSERT_TRUE(mesh);
  MechanicsOptions o;
  o.kind = MechKind::Fdem;
  ElasticityProblem& p = o.problem;
  p.flow.R_w = 9.5e-3, p.flow.R_o = 47.5e-3, p.flow.P_w = 0, p.flow.P_o = 0.12e6;
  p.confinement = 20e6;
  p.convention = analytic::TractionConvention::Effective;
  const double transit = 0.095 / std::sqrt((p.material.lambda() + 2 * p.material.G()) / p.rho);
  o.scheduleTime = {20 * transit};
  o.scheduleFactor = {1.0};
  FdemOptions f;
  f.fractureRadius = 20e-3;
  f.jointLaw.name = "munjiza-mixed";
  f.removalDiameter = 16e-3;
  f.monitorSeconds = 0;
  f.stop = false;
  f.maxTime = 40 * transit;
  MechanicsResult r;
  ASSERT_PETSC(RunFdem(*mesh, o, f, r));
  const std::string json = r.json.str();
  auto value = [&](const std::string& key) {
    const auto at = json.find("\"" + key + "\": ");
    return at == std::string::npos ? NAN : std::stod(json.substr(at + key.size() + 4));
  };
  const double error = value("relative_error"), broken = value("broken_joints");
  PetscPrintf(PETSC_COMM_WORLD, "near-collapse TWC: %g joints broken, solids %g %%, energy balance error %.3e\n", broken,
              value("solids_percent"), error);
  EXPECT_GT(broken, 20) << "the case must break many joints to mean something";
  EXPECT_LT(error, 0.02);
}
