// The FDEM run (-mech fdem): RunFdem reads as its phases -- the FDEM mesh and its zones, the
// parameters, the system and its loads, the time step, the procedures (platens, the two-way
// coupling), the integration through TS (integrate.cpp), then the report: results on the DMPlex,
// errors against a reference, the fracture's figures, the energy ledger and the run's own
// figures in summary.json. docs/design.md, "A run, phase by phase".
#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>

#include "app/fdem/procedures.hpp"
#include "app/mechanics.hpp"
#include "app/references.hpp"
#include "breakout/archive.hpp"
#include "physics/elasticity/static_fe.hpp"
#include "physics/coupling/flow_coupling.hpp"
#include "physics/fdem/loads.hpp"
#include "physics/fdem/model.hpp"
#include "physics/fdem/perturb.hpp"
#include "physics/fdem/rules.hpp"
#include "physics/fdem/system.hpp"

namespace breakout {

namespace {

// -fdem_initial_state static_fe: the FDEM starts from the static P1 equilibrium of the full loads
// on the same mesh (every node copy of a vertex takes the vertex's displacement), at rest. The
// far field is then loaded without the tens of wave transits of the whole domain a ramp from rest
// needs, which in a field-scale scene (8 m square, 5 mm elements at the hole) is most of the run.
// The joints start unloaded: they take their share in a transient of the size of their
// compliance, E/p_n of the strain, which the damping removes. The state is that of the loads at
// the load factor of t = 0 (linear: the FE solution of the full loads times it); the stored
// energy enters the energy balance as its initial term.
PetscErrorCode StartFromStaticFe(const Mesh& mesh, const MechanicsOptions& o, const fdem::FdemMesh& fm,
                                 fdem::FdemSystem& sys) {
  MPI_Comm comm = PetscObjectComm((PetscObject)mesh.dm);
  PetscFunctionBeginUser;
  const double lambda0 = o.loadFactor(0.0);
  PetscCheck(lambda0 > 0 && !o.staged(), comm, PETSC_ERR_USER_INPUT,
             "-fdem_initial_state static_fe starts from the equilibrium of the loads at t = 0: the load factor must be "
             "> 0 there (a -load_schedule starting above 0; not -load_ramp_time or -load_staged), got %g",
             lambda0);
  PetscCheck(o.problem.velocities.empty(), comm, PETSC_ERR_USER_INPUT,
             "-fdem_initial_state static_fe: -load_velocity (platens) has no static FE equilibrium to start from");
  // The seepage force is not scaled by the load factor (FdemSystem::constantForce), the FE
  // solution is: with pore pressure the two agree only at factor 1.
  const bool wet = o.problem.flow.P_o != 0 || o.problem.flow.P_w != 0 || !o.problem.vertexPressure.empty();
  PetscCheck(!wet || std::fabs(lambda0 - 1.0) < 1e-12, comm, PETSC_ERR_USER_INPUT,
             "-fdem_initial_state static_fe with pore pressure needs the load factor 1 at t = 0 (the seepage force is "
             "not scaled by it), got %g",
             lambda0);
  StaticElasticity fe;
  const double t0 = WallTime();
  PetscCall(fe.setup(mesh, 1, o.problem));
  PetscCall(fe.solve());
  std::vector<double> u;
  PetscCall(fe.vertexDisplacement(u));
  double* X = sys.x();
  for (std::size_t n = 0; n < sys.nodes(); ++n)
    for (int c = 0; c < 2; ++c) X[2 * n + c] = fm.x0[2 * n + c] + lambda0 * u[2 * fm.nodeVertex[n] + c];
  sys.bookInitialEnergy();
  PetscCall(PetscPrintf(comm, "fdem: initial state: static FE P1 equilibrium of the loads at factor %g (%" PetscInt_FMT
                              " unknowns, %.3g s), stored energy %.5g J/m\n",
                        lambda0, fe.globalDofs(), WallTime() - t0, sys.energy().initial));
  PetscFunctionReturn(0);
}

const char* TsName(FdemOptions::Ts ts) { return ts == FdemOptions::Ts::CentralDifference ? "cd" : "basicsymplectic"; }

// The system's parameters from the options: the triangle's elasticity, the joints' penalties and
// fracture law, damping, and contact (the penalty p_n <a/h> / 6 of rules.hpp unless given).
fdem::FdemParameters FdemParametersFrom(const MechanicsOptions& o, const FdemOptions& fo, const fdem::FdemMesh& fm) {
  fdem::FdemParameters par;
  par.cst.G = o.problem.material.G();
  par.cst.lambda = o.problem.material.lambda();
  par.joint = {fo.pn, fo.pt, fo.ft};
  par.rho = o.problem.rho;
  par.damping = fo.damping;
  par.localDamping = fo.localDamping;
  par.dampBondedOnly = fo.dampBondedOnly;
  par.jointLaw = fo.jointLaw;
  fdem::JointStrength strength;  // the law's: tan phi is the contacts' default friction
  fdem::JointLawMaterial(fo.jointLaw, par.joint, &strength);
  par.contact = fo.contact && fdem::JointLawBreaks(fo.jointLaw.name);
  // p_c = p_n <a/h> / 6: the hand-over from a joint to contact without a force jump (rules.hpp).
  par.contactParameters.penalty = fo.contactPenalty > 0 ? fo.contactPenalty : fdem::JointMatchedContactPenalty(fm, fo.pn);
  par.contactParameters.friction = fo.contactFriction >= 0 ? fo.contactFriction : strength.tanPhi;
  return par;
}

// The definitions of produced (the removal circle, transport) against the scene.
PetscErrorCode CheckProducedOptions(MPI_Comm comm, const Mesh& mesh, const FdemOptions& fo) {
  PetscFunctionBeginUser;
  PetscCheck(fo.removalDiameter == 0 || (mesh.geometry.hasHole() && fo.removalDiameter < 2 * mesh.geometry.R_w), comm,
             PETSC_ERR_USER_INPUT,
             "-fdem_removal_diameter %g m must be smaller than the hole's diameter %g m (-mesh_R_w %g m; a solid specimen has "
             "no hole): the wall elements would be removed at once",
             fo.removalDiameter, mesh.geometry.hasHole() ? 2 * mesh.geometry.R_w : 0.0,
             mesh.geometry.hasHole() ? mesh.geometry.R_w : 0.0);
  PetscCheck(fo.produced != FdemOptions::Produced::Transport || mesh.geometry.hasHole(),
             comm, PETSC_ERR_USER_INPUT,
             "-fdem_produced transport needs a hole (-mesh_geometry %s has none): a fragment is produced once half of "
             "its area is inside it",
             SceneKindName(mesh.geometry.kind));
  PetscCheck(fo.produced != FdemOptions::Produced::Transport || fo.fractureRadius != 0 || fo.zoneGrowth > 0, comm,
             PETSC_ERR_USER_INPUT,
             "-fdem_produced transport: only fracture-zone elements can come loose, and -fdem_fracture_radius is 0 (with "
             "no -fdem_zone_growth)");
  PetscCheck(fo.removalDiameter == 0 || fo.fractureRadius != 0 || fo.zoneGrowth > 0, comm, PETSC_ERR_USER_INPUT,
             "-fdem_removal_diameter %g: only fracture-zone elements can be removed, and -fdem_fracture_radius is 0 "
             "(with no -fdem_zone_growth)",
             fo.removalDiameter);
  PetscFunctionReturn(0);
}

// The system on the FDEM mesh, loaded, in its initial state: at rest or the static FE's
// equilibrium, an ensemble member's perturbation (its largest node displacement in `perturbation`).
PetscErrorCode SetUpSystem(const Mesh& mesh, const MechanicsOptions& o, const FdemOptions& fo, const fdem::FdemMesh& fm,
                           const fdem::FdemParameters& par, fdem::FdemSystem& sys, double& perturbation) {
  MPI_Comm comm = PetscObjectComm((PetscObject)mesh.dm);
  PetscFunctionBeginUser;
  const std::string bad = sys.init(fm, par);
  PetscCheck(bad.empty(), comm, PETSC_ERR_USER_INPUT, "FDEM mesh: %s", bad.c_str());
  sys.setZoneGrowth(fo.zoneGrowth, static_cast<long>(fo.zoneGrowthRelaxSteps));
  sys.trackEnergy(true);
  PetscCall(fdem::ApplyLoads(mesh, fm, o.problem, sys));
  if (o.problem.confinement != 0)  // a piece on the confined outer boundary is rock (fragments.hpp)
    sys.anchorNodes(fm.nodesOf("outer"));
  if (fo.initialState == FdemOptions::InitialState::StaticFe) PetscCall(StartFromStaticFe(mesh, o, fm, sys));
  perturbation = 0;
  if (fo.perturbSeed > 0) {
    perturbation = fdem::PerturbNodePositions(sys.x(), sys.nodes(), static_cast<std::uint64_t>(fo.perturbSeed),
                                              fo.perturbSize * mesh.stats.minEdge,  // the mesh's shortest edge
                                              [&](std::size_t dof) { return sys.constrained(dof) || sys.tiedFollower(dof / 2); });
    sys.bookInitialEnergy();  // the perturbation's strain energy (~1e-15 of the loads' work) enters the balance
    PetscCall(PetscPrintf(comm, "fdem: ensemble member %" PetscInt_FMT ": nodes displaced by up to %.3g m (%g of the shortest edge)\n",
                          fo.perturbSeed, perturbation, fo.perturbSize));
  }
  PetscFunctionReturn(0);
}

// The time step (docs/design.md, Time step): mass scaling if asked, the critical step of the
// elements and joints (and of viscous damping), combined with the contact bound of rules.hpp;
// dt = safety x dt_crit, or -fdem_dt, refused above dt_crit unless overridden.
struct TimeStep {
  double dt = 0, critical = 0, omega = 0, contact = 0, addedMass = 0;
};
PetscErrorCode ChooseTimeStep(MPI_Comm comm, const FdemOptions& fo, const fdem::FdemMesh& fm, const fdem::FdemParameters& par,
                              fdem::FdemSystem& sys, TimeStep& ts) {
  PetscFunctionBeginUser;
  if (fo.massScaling > 0) ts.addedMass = fdem::ScaleMassesToTimeStep(sys, fm, fo.pn, fo.pt, fo.massScaling);
  sys.refreshMasses();
  ts.critical = sys.criticalTimeStep(400, &ts.omega);
  if (par.damping == fdem::Damping::Viscous) {
    sys.setViscousDamping(fo.dampingRatio * 2 * par.cst.G / ts.omega);  // xi = mu_d omega / (2G)
    ts.critical = sys.criticalTimeStep(400, &ts.omega);
  }
  // The contact bound over the elements that may touch (rules.hpp), combined with the elements'.
  ts.contact = par.contact ? fdem::ContactTimeStepBound(sys, fm) : 0.0;
  ts.critical = fdem::CombinedTimeStep(ts.critical, ts.contact);
  ts.dt = fo.safety * ts.critical;
  if (fo.dt > 0) {
    PetscCheck(fo.dt <= ts.critical || fo.dtOverride, comm, PETSC_ERR_USER_INPUT,
               "-fdem_dt %g s is above the critical time step %g s of this mesh and these penalties (elements and "
               "joints); use at most %g s (safety %g), or -fdem_dt_override to run anyway",
               fo.dt, ts.critical, fo.safety * ts.critical, fo.safety);
    ts.dt = fo.dt;
  }
  PetscFunctionReturn(0);
}

// The driven labels (-load_velocity) as platens: their nodes and their width across the motion.
std::vector<FdemPlaten> PlatensOf(const ElasticityProblem& problem, const fdem::FdemMesh& fm) {
  std::vector<FdemPlaten> platens;
  for (const auto& v : problem.velocities) {
    FdemPlaten p;
    p.label = v.label, p.component = v.component, p.velocity = v.value, p.nodes = fm.nodesOf(v.label);
    double lo = INFINITY, hi = -INFINITY;
    for (std::int32_t n : p.nodes) lo = std::min(lo, fm.x0[2 * n + 1 - v.component]), hi = std::max(hi, fm.x0[2 * n + 1 - v.component]);
    p.width = hi - lo;
    if (p.width > 0) platens.push_back(p);
  }
  return platens;
}

// The two-way coupling's figures (physics/coupling), printed and in summary.json.
PetscErrorCode ReportCoupling(MPI_Comm comm, coupling::FlowCoupling* flow, const FdemTsRun& run, MechanicsResult& r) {
  PetscFunctionBeginUser;
  PetscCall(flow->finish());
  const coupling::CouplingStats& cs = flow->stats();
  PetscCall(PetscPrintf(comm,
                        "coupling: %" PetscInt_FMT " flow re-solves (%" PetscInt_FMT " after cavity growth, %zu cells in "
                        "the cavity), %" PetscInt_FMT " permeability checks; %.3g s in the coupling (%.3g s solving), "
                        "%.3g %% of the run; largest cell k %.4g m^2 (%zu capped); last mass balance %.2e\n",
                        cs.solves, cs.cavityUpdates, cs.cavityCells, cs.checks, cs.seconds, cs.solveSeconds,
                        run.wall > 0 ? 100 * cs.seconds / run.wall : 0.0, cs.kMaxCell, cs.cappedCells, cs.massBalance));
  Json cj;
  cj.set("mode", coupling::PoreFlowName(flow->options().flow))
      .set("k_law", coupling::FractureKLawName(flow->options().kLaw))
      .set("interval_steps", static_cast<long>(flow->options().interval))
      .set("k_change", flow->options().kChange)
      .set("resolves", static_cast<long>(cs.solves))
      .set("cavity_updates", static_cast<long>(cs.cavityUpdates))
      .set("cavity_cells", static_cast<long>(cs.cavityCells))
      .set("permeability_checks", static_cast<long>(cs.checks))
      .set("coupling_seconds", cs.seconds)
      .set("solve_seconds", cs.solveSeconds)
      .set("share_of_run", run.wall > 0 ? cs.seconds / run.wall : 0.0)
      .set("largest_cell_k_m2", cs.kMaxCell)
      .set("mass_balance", cs.massBalance);
  r.json.set("coupling", cj);
  PetscFunctionReturn(0);
}

// The platens' peaks (UCS, Brazilian, triaxial), printed and in summary.json.
PetscErrorCode ReportPlatens(MPI_Comm comm, const FdemTsRun& run, MechanicsResult& r) {
  PetscFunctionBeginUser;
  for (const auto& [label, peak] : run.peakPlatenStress) {
    PetscCall(PetscPrintf(comm, "fdem: platen '%s': peak compressive stress %.5g MPa\n", label.c_str(), peak / 1e6));
    r.json.set("peak_platen_stress_Pa_" + label, peak);
  }
  for (const auto& [label, force] : run.peakPlatenForce) r.json.set("peak_platen_force_N_per_m_" + label, force);
  if (!run.peakPlatenStress.empty()) {
    r.json.set("peak_mean_platen_stress_Pa", run.peakMeanPlatenStress)
        .set("peak_mean_platen_force_N_per_m", run.peakMeanPlatenForce);
    PetscCall(PetscPrintf(comm, "fdem: platens: peak of their mean stress %.5g MPa, force %.5g kN/m\n",
                          run.peakMeanPlatenStress / 1e6, run.peakMeanPlatenForce / 1e3));
  }
  PetscFunctionReturn(0);
}

// The results on the DMPlex: vertex displacement (the mean over a vertex's node copies), cell
// stresses and pressures.
void ResultsOnPlex(const Mesh& mesh, const fdem::FdemMesh& fm, const fdem::FdemSystem& sys,
                   const std::vector<double>& elementPressure, MechanicsResult& r) {
  const size_t nv = mesh.vertexXY.size() / 2;
  std::vector<double> count(nv, 0.0);
  r.vertexDisplacement.assign(2 * nv, 0.0);
  for (size_t i = 0; i < sys.nodes(); ++i) {
    const std::int32_t v = fm.nodeVertex[i];
    r.vertexDisplacement[2 * v] += sys.x()[2 * i] - fm.x0[2 * i];
    r.vertexDisplacement[2 * v + 1] += sys.x()[2 * i + 1] - fm.x0[2 * i + 1];
    count[v] += 1;
  }
  for (size_t v = 0; v < nv; ++v)
    if (count[v] > 0) r.vertexDisplacement[2 * v] /= count[v], r.vertexDisplacement[2 * v + 1] /= count[v];
  fdem::ElementStresses(sys, r.cellStress);
  r.cellPressure = elementPressure;
}

// The errors against the scene's elastic reference (an elastic run without removal only: a
// reference says nothing about a run that fractures).
void ErrorsAgainstReference(const Mesh& mesh, const MechanicsOptions& o, const FdemOptions& fo,
                            const fdem::FdemSystem& sys, MechanicsResult& r) {
  r.reference = !fdem::JointLawBreaks(fo.jointLaw.name) && fo.removalDiameter == 0 ? ReferenceFor(mesh, o) : Reference::None;
  if (r.reference == Reference::PoroCylinder) {
    const analytic::PoroCylinder exact = PoroReference(o.problem);
    fdem::FdemErrors(
        sys,
        [&](double x, double y) {
          const double rr = std::hypot(x, y), ur = exact.u_r(rr);
          return std::array<double, 2>{ur * x / rr, ur * y / rr};
        },
        [&](double x, double y) { return exact.effectiveStress(std::hypot(x, y)).tt; }, r.uError, r.hoopError);
  } else if (r.reference == Reference::Kirsch) {
    const analytic::Kirsch exact = KirschReference(o.problem);
    fdem::FdemErrors(
        sys,
        [&](double x, double y) {
          const double rr = std::hypot(x, y), t = std::atan2(y, x);
          const analytic::Polar d = exact.displacement(rr, t);
          return std::array<double, 2>{d.rr * std::cos(t) - d.tt * std::sin(t), d.rr * std::sin(t) + d.tt * std::cos(t)};
        },
        [&](double x, double y) { return exact.stress(std::hypot(x, y), std::atan2(y, x)).tt; }, r.uError,
        r.hoopError);
  }
}

// The run's milestones into summary.json's "fracture": onset, first loose and in-the-hole
// fragment, collapse, stages, first broken and damaged joint, the zone's growth and its edge.
void SetFractureMilestones(Json& fr, const MechanicsOptions& o, const FdemOptions& fo, const fdem::FdemSystem& sys,
                           const FdemTsRun& run) {
  if (!std::isnan(run.onsetConfinement))
    fr.set("onset_confinement_Pa", run.onsetConfinement)
        .set("onset_load_factor", run.onsetLoadFactor)
        .set("onset_time_s", run.onsetTime);
  if (!std::isnan(run.fragments.firstLooseTime))
    fr.set("first_loose_time_s", run.fragments.firstLooseTime)
        .set("first_loose_confinement_Pa", run.fragments.firstLooseLoadFactor * o.problem.confinement);
  if (!std::isnan(run.fragments.firstInHoleTime))
    fr.set("first_in_hole_time_s", run.fragments.firstInHoleTime)
        .set("first_in_hole_confinement_Pa", run.fragments.firstInHoleLoadFactor * o.problem.confinement);
  if (!std::isnan(run.collapseConfinement))
    fr.set("collapse_confinement_Pa", run.collapseConfinement).set("collapse_reason", run.collapseReason);
  if (o.staged()) fr.set("stages", run.stage + 1).set("stages_done", run.stagesDone);
  if (!std::isnan(run.firstBreakTime))
    fr.set("first_break_time_s", run.firstBreakTime).set("first_break_load_factor", run.firstBreakLoadFactor);
  if (!std::isnan(run.firstDamageTime))
    fr.set("first_damage_time_s", run.firstDamageTime)
        .set("first_damage_load_factor", run.firstDamageLoadFactor)
        .set("first_damage_radius_m", run.firstDamageRadius);
  fr.set("zone_edge_joints", static_cast<long>(sys.zoneEdgeJoints().size()));
  if (fo.zoneGrowth > 0)
    fr.set("zone_growth_threshold", fo.zoneGrowth)
        .set("zone_growth_relax_steps", static_cast<long>(fo.zoneGrowthRelaxSteps))
        .set("zone_elements_final", static_cast<long>(sys.zoneElements()))
        .set("zone_elements_joined", static_cast<long>(sys.zoneGrowth().converted))
        .set("zone_growth_events", static_cast<long>(sys.zoneGrowth().events))
        .set("zone_growth_clipped_ends", static_cast<long>(sys.zoneGrowth().clippedEnds))
        .set("zone_growth_inserted_ends", static_cast<long>(sys.zoneGrowth().insertedEnds))
        .set("zone_growth_near_peak_ends", static_cast<long>(sys.zoneGrowth().nearPeakEnds))
        .set("inserted_energy_J_per_m", sys.energy().inserted);
  if (!std::isnan(run.zoneEdgeTime))
    fr.set("zone_edge_damage_time_s", run.zoneEdgeTime)
        .set("zone_edge_damage_load_factor", run.zoneEdgeLoadFactor)
        .set("zone_edge_damage_radius_m", run.zoneEdgeRadius)
        .set("zone_edge_damage_on_interface", run.zoneEdgeInterface);
}

// Scenes with a hole: the broken fraction of the ring at the wall against the ring at the zone's
// edge (a warning where the edge broke more), and the breakout's azimuth, spread and depth.
PetscErrorCode ReportWallAndBreakout(MPI_Comm comm, const Mesh& mesh, const fdem::FdemMesh& fm,
                                     const fdem::FdemSystem& sys, Json& fr) {
  PetscFunctionBeginUser;
  if (!(mesh.geometry.R_w > 0 && !IsSolidSpecimen(mesh.geometry.kind))) PetscFunctionReturn(0);
  const RingFractions rings = WallAndZoneEdgeRings(sys, fm, mesh.geometry.R_w);
  if (rings.wallElements) fr.set("wall_ring_broken_fraction", rings.wall);
  if (rings.edgeElements) fr.set("zone_edge_ring_broken_fraction", rings.edge);
  if (rings.wallElements && rings.edgeElements && rings.edge > rings.wall)
    PetscCall(PetscPrintf(comm,
                          "fdem: warning: the ring at the fracture zone's edge broke more (%.3g %% of %zu elements) "
                          "than the ring at the hole's wall (%.3g %% of %zu): the fixed zone, not the rock, shapes "
                          "the failure (docs/prediction.md); compare with -fdem_fracture_radius -1\n",
                          100 * rings.edge, rings.edgeElements, 100 * rings.wall, rings.wallElements));
  const Breakout b = MeasureBreakout(sys, fm, mesh.geometry.R_w);
  if (b.elements > 0) {
    fr.set("breakout_elements", static_cast<long>(b.elements))
        .set("breakout_azimuth_deg", b.azimuthDeg)
        .set("breakout_spread_deg", b.spreadDeg)
        .set("breakout_depth_m", b.depth);
    PetscCall(PetscPrintf(comm,
                          "fdem: breakout: %zu elements with a broken joint, centred on azimuth %.1f deg (mod 180, "
                          "from +x; spread %.1f deg), reaching %.4g m beyond the wall (%.2f R)\n",
                          b.elements, b.azimuthDeg, b.spreadDeg, b.depth, b.depth / mesh.geometry.R_w));
  }
  PetscFunctionReturn(0);
}

// The fracture's figures: joints broken and how, removal and the fragments, onset and collapse,
// the failure's milestones, the zone's growth, the rings at the wall and the zone's edge, the
// breakout's shape; printed and in summary.json.
PetscErrorCode ReportFracture(const Mesh& mesh, const MechanicsOptions& o, const FdemOptions& fo,
                              const fdem::FdemMesh& fm, const fdem::FdemSystem& sys, const FdemTsRun& run,
                              MechanicsResult& r) {
  MPI_Comm comm = PetscObjectComm((PetscObject)mesh.dm);
  PetscFunctionBeginUser;
  const fdem::FractureCounters& f = sys.fracture();
  const double solids = 100.0 * f.removedArea / f.intactArea;
  Json fr;
  fr.set("joint_law", fo.jointLaw.name)
      .set("broken_joints", static_cast<long>(f.brokenJoints))
      .set("broken_joint_ends", static_cast<long>(f.brokenEnds))
      .set("removed_elements", static_cast<long>(f.removedElements))
      .set("joints_broken_in_mode_I", static_cast<long>(std::count(sys.jointState().mode.begin(), sys.jointState().mode.end(), 1)))
      .set("joints_broken_in_mode_II", static_cast<long>(std::count(sys.jointState().mode.begin(), sys.jointState().mode.end(), 2)))
      .set("joints_broken_in_mixed_mode", static_cast<long>(std::count(sys.jointState().mode.begin(), sys.jointState().mode.end(), 3)))
      .set("removed_area_m2", f.removedArea)
      .set("solids_percent", solids)
      .set("removal_diameter_m", fo.removalDiameter)
      .set("removed_centroid_radius_max_m", f.removedRadiusMax)
      .set("produced_definition", fo.produced == FdemOptions::Produced::Transport ? "transport" : "circle")
      .set("fragments_produced", static_cast<long>(run.fragments.produced))
      .set("fragment_elements_produced", static_cast<long>(run.fragments.producedElements))
      .set("produced_fragment_elements_max", static_cast<long>(run.fragments.producedElementsMax))
      .set("produced_fragment_area_max_m2", run.fragments.producedAreaMax)
      .set("loose_fragments", static_cast<long>(run.fragments.loose))
      .set("loose_fragment_elements", static_cast<long>(run.fragments.looseElements))
      .set("loose_area_m2", run.fragments.looseArea)
      .set("loose_in_hole_area_m2", run.fragments.inHoleArea)
      .set("loose_speed_max_m_per_s", run.fragments.speedMax)
      .set("fracture_energy_J_per_m", sys.fractureDissipated())
      .set("friction_energy_J_per_m", f.frictionDissipated)
      .set("contact_searches", static_cast<long>(f.contactSearches))
      .set("final_confinement_Pa", run.loadFactor * o.problem.confinement)
      .set("collapsed", run.collapsed)
      .set("stopped_at_onset", run.stoppedAtOnset)
      .set("stop_at_solids_percent", fo.stopAtSolids)
      .set("stopped_at_solids", run.stoppedAtSolids)
      .set("stop_solids_confinement_Pa", run.stopSolidsConfinement);
  SetFractureMilestones(fr, o, fo, sys, run);
  PetscCall(ReportWallAndBreakout(comm, mesh, fm, sys, fr));
  r.json.set("fracture", fr);
  PetscCall(PetscPrintf(comm,
                        "fdem: fracture: %zu joints broken, %zu elements removed, solids %.4g %%; onset %s, collapse "
                        "%s\n",
                        f.brokenJoints, f.removedElements, solids,
                        std::isnan(run.onsetConfinement) ? "none" : (FormatReal(run.onsetConfinement / 1e6) + " MPa").c_str(),
                        std::isnan(run.collapseConfinement) ? "none"
                                                            : (FormatReal(run.collapseConfinement / 1e6) + " MPa").c_str()));
  PetscFunctionReturn(0);
}

// The energy ledger at the end (procedures.hpp), printed and in summary.json.
PetscErrorCode ReportEnergy(MPI_Comm comm, const fdem::FdemSystem& sys, MechanicsResult& r) {
  PetscFunctionBeginUser;
  const EnergyBalance e = Balance(sys);
  Json eb;
  eb.set("external_work_J_per_m", e.external).set("damping_J_per_m", e.damping).set("kinetic_J_per_m", e.kinetic)
      .set("strain_J_per_m", e.strain).set("fracture_J_per_m", e.fracture).set("friction_J_per_m", e.friction)
      .set("removed_J_per_m", e.removed).set("relative_error", e.error);
  r.json.set("energy_balance", eb);
  PetscCall(PetscPrintf(comm,
                        "fdem: energy [J/m]: external work %.5g = damping %.5g + kinetic %.5g + strain %.5g + fracture "
                        "%.5g + friction %.5g + removed %.5g (balance error %.2e)\n",
                        e.external, e.damping, e.kinetic, e.strain, e.fracture, e.friction, e.removed, e.error));
  PetscFunctionReturn(0);
}

// The state's fingerprint: runs that must agree bit for bit (a restart, a rank count) compare it.
std::string StateFingerprint(const fdem::FdemSystem& sys) {
  std::uint64_t h = Fnv1a(sys.x(), 4 * sys.nodes() * sizeof(double));
  const fdem::JointState& js = sys.jointState();
  h = Fnv1a(js.damage.data(), js.damage.size() * sizeof(double), h);
  h = Fnv1a(js.broken.data(), js.broken.size(), h);
  char hex[24];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

// The checkpoints written and the restart, printed and in summary.json.
PetscErrorCode ReportCheckpoint(MPI_Comm comm, const FdemSeries* series, MechanicsResult& r) {
  PetscFunctionBeginUser;
  if (series && !series->checkpoint.path.empty()) {
    const FdemCheckpoint& ck = series->checkpoint;
    Json cj;
    cj.set("written", ck.written).set("last_step", static_cast<long>(ck.lastStep));
    if (!ck.restartFile.empty())
      cj.set("restarted_from", ck.restartFile).set("restart_step", static_cast<long>(ck.restartStep));
    if (ck.signal) cj.set("stopped_by_signal", std::string(ck.signal == SIGTERM ? "SIGTERM" : "SIGUSR1"));
    r.json.set("checkpoint", cj);
    if (ck.written)
      PetscCall(PetscPrintf(comm, "fdem: %ld checkpoint%s written, the last at step %" PetscInt_FMT " (checkpoint.bin)\n",
                            ck.written, ck.written == 1 ? "" : "s", ck.lastStep));
  }
  PetscFunctionReturn(0);
}

}  // namespace

PetscErrorCode RunFdem(const Mesh& mesh, const MechanicsOptions& o, const FdemOptions& fo, MechanicsResult& r,
                       FdemSeries* series, coupling::FlowCoupling* flow) {
  MPI_Comm comm = PetscObjectComm((PetscObject)mesh.dm);
  PetscFunctionBeginUser;
  const double tSetup = WallTime();
  // 1. The FDEM mesh and its zones; a growing zone runs on the whole mesh's topology, the
  //    continuum's copies tied (system.hpp).
  fdem::FdemMesh fm;
  PetscCall(fdem::BuildFdemMesh(mesh, fo.fractureRadius, o.problem.labels(), fm, fo.zoneGrowth > 0 && fo.fractureRadius >= 0));
  // 2. The parameters and the definition of produced.
  const fdem::FdemParameters par = FdemParametersFrom(o, fo, fm);
  PetscCall(CheckProducedOptions(comm, mesh, fo));
  // 3. The system, loaded, in its initial state.
  fdem::FdemSystem sys;
  double perturbation = 0;
  PetscCall(SetUpSystem(mesh, o, fo, fm, par, sys, perturbation));
  // 4. The time step.
  TimeStep step;
  PetscCall(ChooseTimeStep(comm, fo, fm, par, sys, step));
  const double setupTime = WallTime() - tSetup;
  char scaling[128] = "";
  if (fo.massScaling > 0)
    std::snprintf(scaling, sizeof scaling, ", mass scaling to dt %g s adds %.3g %% of the mass", fo.massScaling,
                  100 * step.addedMass);
  if (par.contact)
    PetscCall(PetscPrintf(comm, "fdem: joint law %s, contact penalty %g Pa, friction %g (contact alone: dt %.4e s)\n",
                          par.jointLaw.name.c_str(), par.contactParameters.penalty, par.contactParameters.friction,
                          step.contact));
  PetscCall(PetscPrintf(comm,
                        "fdem: %zu triangles (%zu in the fracture zone), %zu nodes, %zu joints; dt_crit %.4e s "
                        "(omega_max %.4e rad/s), dt %.4e s%s; damping %s%s; TS %s\n",
                        sys.elements(), static_cast<size_t>(std::count(fm.fractureZone.begin(), fm.fractureZone.end(), 1)),
                        sys.nodes(), sys.joints(), step.critical, step.omega, step.dt,
                        fo.dt > step.critical ? " (ABOVE dt_crit: override)" : "",
                        (std::string(fdem::DampingName(fo.damping)) +
                         (fo.damping == fdem::Damping::Local ? (fo.dampBondedOnly ? " (bonded)" : " (all)") : ""))
                            .c_str(),
                        scaling, TsName(fo.ts)));
  // 5. What the steps read beside the system: the pore pressure per element, the time series,
  //    the platens, the two-way coupling.
  std::vector<double> elementPressure(sys.elements());
  for (size_t e = 0; e < sys.elements(); ++e) elementPressure[e] = CellPressure(mesh, o.problem, e);  // element = cell
  if (series && !series->h5Path.empty())
    PetscCall(series->writer.open(series->h5Path, series->xmfPath, series->h5NameInXmf, fm.x0, fm.triangles));
  const std::vector<FdemPlaten> platens = PlatensOf(o.problem, fm);
  if (flow) PetscCall(flow->attach(sys, fm, o.problem, &elementPressure));
  // 6. The integration through TS, with the post-step rules (integrate.cpp).
  FdemTsRun run;
  PetscCall(IntegrateFdem(sys, o, fo, step.dt, run, series, &elementPressure, &platens, flow,
                          mesh.geometry.hasHole() ? mesh.geometry.R_w : 0.0));
  // 7. The report.
  if (flow) PetscCall(ReportCoupling(comm, flow, run, r));
  PetscCall(ReportPlatens(comm, run, r));
  double residual, external;
  sys.balance(run.loadFactor, residual, external);
  const double K = sys.kineticEnergy(), W = sys.strainEnergy();
  const PetscInt stepsHere = run.steps - (series && series->checkpoint.restartStep > 0 ? series->checkpoint.restartStep : 0);
  const double rate = static_cast<double>(stepsHere) * sys.elements() / run.wall;  // this run's own steps
  PetscCall(PetscPrintf(comm,
                        "fdem: %s after %" PetscInt_FMT " steps, t = %.4e s, in %.3g s (%.3g triangle-steps/s); "
                        "out-of-balance %.2e, E_k/E_s %.2e\n",
                        run.converged ? "equilibrium" : run.stagnated ? "stagnated" : "stopped", run.steps, run.time,
                        run.wall, rate, external > 0 ? residual / external : residual, W > 0 ? K / W : 0.0));
  ResultsOnPlex(mesh, fm, sys, elementPressure, r);
  if (series) PetscCall(series->writer.close());
  ErrorsAgainstReference(mesh, o, fo, sys, r);
  if (CountsFracture(fo))
    PetscCall(ReportFracture(mesh, o, fo, fm, sys, run, r));
  PetscCall(ReportEnergy(comm, sys, r));
  r.json.set("method", "fdem")
      .set("triangles", static_cast<long>(sys.elements()))
      .set("fracture_zone_triangles", static_cast<long>(std::count(fm.fractureZone.begin(), fm.fractureZone.end(), 1)))
      .set("nodes", static_cast<long>(sys.nodes()))
      .set("joints", static_cast<long>(sys.joints()))
      .set("dt_crit_s", step.critical)
      .set("dt_s", step.dt)
      .set("omega_max_rad_per_s", step.omega)
      .set("damping", fdem::DampingName(fo.damping))
      .set("damping_scope", fo.dampBondedOnly ? "bonded" : "all")
      .set("initial_state", fo.initialState == FdemOptions::InitialState::StaticFe ? "static_fe" : "rest")
      .set("perturb_seed", static_cast<long>(fo.perturbSeed))
      .set("perturbation_m", perturbation)
      .set("mass_scaling_added_fraction", step.addedMass)
      .set("ts", TsName(fo.ts))
      .set("steps", static_cast<long>(run.steps))
      .set("time_s", static_cast<double>(run.time))
      .set("equilibrium", run.converged)
      .set("stagnated", run.stagnated)
      .set("ts_reason", run.reason)
      .set("out_of_balance", external > 0 ? residual / external : residual)
      .set("kinetic_strain_ratio", W > 0 ? K / W : 0.0)
      .set("setup_s", setupTime)
      .set("run_s", run.wall)
      .set("triangle_steps_per_s", rate);
  r.json.set("state_fingerprint", StateFingerprint(sys));
  PetscCall(ReportCheckpoint(comm, series, r));
  PetscFunctionReturn(0);
}

}  // namespace breakout
