// Mechanics options and the two solvers behind -mech: the static FE solve (SNES) and the
// explicit FDEM driven by PETSc TS. The FDEM steps with either
//   * "cd": breakout's own TS type (TSRegister), one fused loop per step over the contiguous
//     state (forces, damping, update) -- the default, see docs/fdem.md for the measurement; or
//   * "basicsymplectic": PETSc's TSBASICSYMPLECTIC type "1" (symplectic Euler = central
//     differences) with the position/momentum split, each half a separate right-hand side.
// Both give the same steps; TS brings the time loop, monitors, post-step hooks (the stop rule)
// and events for the staggered coupling.
#include "breakout/mechanics.hpp"

#include <petsc/private/tsimpl.h>  // for the TS type of our own (ops->step)

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstring>
#include <sstream>

#include "breakout/archive.hpp"
#include "breakout/checkpoint.hpp"

#include "breakout/logging.hpp"
#include "breakout/options_check.hpp"
#include "physics/fdem/loads.hpp"
#include "physics/coupling/flow_coupling.hpp"
#include "physics/fdem/model.hpp"
#include "physics/fdem/perturb.hpp"
#include "physics/fdem/rigid_motion.hpp"
#include "physics/fdem/rules.hpp"
#include "physics/fdem/system.hpp"

namespace breakout {

// ---------------------------------------------------------------------------------------------
// Options.

double MechanicsOptions::loadFactor(double t) const {
  if (t <= scheduleTime.front()) return scheduleTime.front() > 0 ? scheduleFactor.front() * t / scheduleTime.front()
                                                                 : scheduleFactor.front();
  for (size_t i = 1; i < scheduleTime.size(); ++i)
    if (t <= scheduleTime[i]) {
      const double s = (t - scheduleTime[i - 1]) / (scheduleTime[i] - scheduleTime[i - 1]);
      return scheduleFactor[i - 1] + s * (scheduleFactor[i] - scheduleFactor[i - 1]);
    }
  return scheduleFactor.back();
}

namespace {

int ComponentIndex(const std::string& c) { return c == "x" ? 0 : c == "y" ? 1 : -1; }

std::vector<std::string> Split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, sep)) out.push_back(item);
  return out;
}

}  // namespace

std::vector<std::string> ElasticityProblem::labels() const {
  // 'well' and 'outer' where something acts on them: a solid specimen (no hole) loaded by
  // platens needs neither.
  const bool wet = flow.P_o != 0 || flow.P_w != 0 || !vertexPressure.empty();
  std::vector<std::string> l;
  if (wellPressure != 0 || wet) l.push_back("well");
  if (confinement != 0 || outerLoad != OuterLoad::Pressure || wet) l.push_back("outer");
  for (const auto& r : rollers) l.push_back(r.first);
  for (const auto& v : velocities) l.push_back(v.label);
  return l;
}

PetscErrorCode MechanicsOptionsFromOptions(MPI_Comm comm, const Mesh* mesh, MechanicsOptions& o) {
  const char* kinds[] = {"none", "fe", "fdem"};
  const char* flows[] = {"thiem", "darcy_once", "darcy", "darcy_tight"};
  const char* conventions[] = {"total", "effective"};
  const char* outers[] = {"pressure", "kirsch_exact", "far_field"};
  PetscInt kind = static_cast<PetscInt>(o.kind), flow = 1;
  for (PetscInt i = 0; i < 4; ++i)
    if (o.flow == flows[i]) flow = i;
  PetscBool flowSet = o.flowGiven ? PETSC_TRUE : PETSC_FALSE;
  ElasticityProblem& p = o.problem;
  PetscInt convention = p.convention == analytic::TractionConvention::Total ? 0 : 1;
  PetscInt outer = static_cast<PetscInt>(p.outerLoad), degree = o.feDegree;
  PetscBool conventionSet = PETSC_FALSE;
  char rollers[PETSC_MAX_PATH_LEN] = "", velocity[PETSC_MAX_PATH_LEN] = "";
  PetscReal fix[64] = {0}, schedule[256] = {0}, ramp = 0;
  PetscInt nFix = 64, nSchedule = 256;
  PetscBool fixSet = PETSC_FALSE, scheduleSet = PETSC_FALSE, rampSet = PETSC_FALSE;
  PetscFunctionBeginUser;
  PetscOptionsBegin(comm, "", "Mechanics", "breakout");
  PetscCall(PetscOptionsEList("-mech", "Mechanics: none, static FE (SNES) or explicit FDEM (TS)", "", kinds, 3,
                              kinds[kind], &kind, nullptr));
  PetscBool quiet = o.quiet ? PETSC_TRUE : PETSC_FALSE;
  PetscCall(PetscOptionsBool("-quiet", "No progress lines during a run (the FDEM monitor and its ETA)", "", quiet, &quiet,
                             nullptr));
  o.quiet = quiet;
  PetscOptionsEnd();
  PetscOptionsBegin(comm, "mech_", "Rock (both mechanics paths)", "breakout");
  PetscCall(PetscOptionsReal("-E", "Young's modulus [Pa]", "", p.material.E, &p.material.E, nullptr));
  PetscCall(PetscOptionsReal("-nu", "Poisson's ratio (plane strain)", "", p.material.nu, &p.material.nu, nullptr));
  PetscCall(PetscOptionsReal("-rho", "Density [kg/m^3]", "", p.rho, &p.rho, nullptr));
  PetscCall(PetscOptionsReal("-alpha", "Biot coefficient", "", p.alpha, &p.alpha, nullptr));
  PetscCall(PetscOptionsInt("-fe_degree", "Degree of the static FE displacement (1 or 2)", "", degree, &degree, nullptr));
  PetscOptionsEnd();
  PetscOptionsBegin(comm, "couple_", "Hydro-mechanical coupling", "breakout");
  PetscCall(PetscOptionsEList("-flow",
                              "Pore pressure of the mechanics: darcy_once (one Darcy solve on the run's mesh; the "
                              "default), thiem (the analytic field: only on a concentric annulus, or for a uniform "
                              "pressure), darcy (two-way: re-solved as the cavity and the cracks change, FDEM), "
                              "darcy_tight (re-solved after every step that changed the permeability or the cavity: "
                              "the tightly coupled reference)",
                              "", flows, 4, flows[flow], &flow, &flowSet));
  PetscOptionsEnd();
  PetscBool staged = o.stagedLoading ? PETSC_TRUE : PETSC_FALSE;
  PetscOptionsBegin(comm, "load_", "Mechanical loads", "breakout");
  PetscCall(PetscOptionsEList("-convention",
                              "Which stress the boundary pressures act on: total (Biot) or effective (the report's)",
                              "", conventions, 2, conventions[convention], &convention, &conventionSet));
  PetscCall(PetscOptionsReal("-confinement", "Confining pressure on 'outer' [Pa], compression positive", "",
                             p.confinement, &p.confinement, nullptr));
  PetscCall(PetscOptionsReal("-well_pressure", "Mechanical pressure on 'well' [Pa], compression positive", "",
                             p.wellPressure, &p.wellPressure, nullptr));
  PetscCall(PetscOptionsEList("-outer", "What acts on 'outer': the confinement, the exact Kirsch traction, or sigma.n "
                              "of the far-field stresses",
                              "", outers, 3, outers[outer], &outer, nullptr));
  PetscCall(PetscOptionsReal("-sx", "Far-field stress sigma_x [Pa], tension positive", "", p.S_x, &p.S_x, nullptr));
  PetscCall(PetscOptionsReal("-sy", "Far-field stress sigma_y [Pa], tension positive", "", p.S_y, &p.S_y, nullptr));
  PetscCall(PetscOptionsString("-rollers", "Symmetry rollers, label:component pairs, e.g. bottom:y,left:x", "",
                               rollers, rollers, sizeof rollers, nullptr));
  PetscCall(PetscOptionsString("-velocity", "Driven components (FDEM), label:component:value [m/s], e.g. top:y:-0.01",
                               "", velocity, velocity, sizeof velocity, nullptr));
  PetscCall(PetscOptionsRealArray("-fix_points", "Points x1,y1,x2,y2,... whose nearest nodes are fixed (FDEM)", "",
                                  fix, &nFix, &fixSet));
  PetscCall(PetscOptionsReal("-ramp_time", "Ramp every load from 0 to its value over this time [s], then hold (0: at once)",
                             "", ramp, &ramp, &rampSet));
  PetscCall(PetscOptionsRealArray("-schedule", "Load factor over time, t1,f1,t2,f2,... (linear between, held after)", "",
                                  schedule, &nSchedule, &scheduleSet));
  PetscCall(PetscOptionsBool("-staged",
                             "Staged confinement (FDEM, the TWC procedure): ramp until production starts, hold until no "
                             "element is removed for -load_stage_hold, raise by -load_stage_increase, ... up to "
                             "-load_stage_max or collapse",
                             "", staged, &staged, nullptr));
  PetscCall(PetscOptionsReal("-stage_first", "Staged confinement: the first level [Pa] (0: ramp until the first removal)",
                             "", o.stageFirst, &o.stageFirst, nullptr));
  PetscCall(PetscOptionsReal("-stage_increase", "Staged confinement: relative raise per stage", "", o.stageIncrease,
                             &o.stageIncrease, nullptr));
  PetscCall(PetscOptionsReal("-stage_max", "Staged confinement: the last level [Pa] (0: -load_confinement)", "",
                             o.stageMax, &o.stageMax, nullptr));
  PetscCall(PetscOptionsReal("-stage_rate",
                             "Staged confinement: ramp rate [Pa/s] (0: increase x max per 10 P-wave transits of the domain)",
                             "", o.stageRate, &o.stageRate, nullptr));
  PetscCall(PetscOptionsReal("-stage_hold",
                             "Staged confinement: a stage ends after this time without removal [s] (0: 20 P-wave transits)",
                             "", o.stageHold, &o.stageHold, nullptr));
  PetscCall(PetscOptionsReal("-stage_kinetic_ratio",
                             "Staged confinement: the ramp pauses while kinetic/strain energy exceeds this", "",
                             o.stageKineticRatio, &o.stageKineticRatio, nullptr));
  PetscBool transportPause = o.stageTransportPause ? PETSC_TRUE : PETSC_FALSE;
  PetscCall(PetscOptionsBool("-stage_transport_pause",
                             "Staged confinement: the ramp also pauses while a fragment cut loose from the rock is on its "
                             "way to the hole (the fragment census, physics/fdem/fragments.hpp), up to one hold time from "
                             "its release: it travels at the confinement that cut it loose, as in the laboratory, whose "
                             "ramp is slow against the travel",
                             "", transportPause, &transportPause, nullptr));
  o.stageTransportPause = transportPause;
  PetscOptionsEnd();
  o.kind = static_cast<MechKind>(kind);
  o.feDegree = static_cast<int>(degree);
  if (flowSet || o.flowGiven) o.flow = flows[flow];
  o.flowGiven = flowSet || o.flowGiven;
  o.conventionGiven = conventionSet;
  p.convention = convention == 0 ? analytic::TractionConvention::Total : analytic::TractionConvention::Effective;
  p.outerLoad = static_cast<ElasticityProblem::OuterLoad>(outer);

  PetscCheck(p.material.E > 0, comm, PETSC_ERR_USER_INPUT, "-mech_E must be > 0, got %g", p.material.E);
  PetscCheck(p.material.nu > -1 && p.material.nu < 0.5, comm, PETSC_ERR_USER_INPUT,
             "-mech_nu must lie in (-1, 0.5), got %g", p.material.nu);
  PetscCheck(p.rho > 0, comm, PETSC_ERR_USER_INPUT, "-mech_rho must be > 0, got %g", p.rho);
  PetscCheck(p.alpha >= 0 && p.alpha <= 1, comm, PETSC_ERR_USER_INPUT, "-mech_alpha must lie in [0, 1], got %g", p.alpha);
  PetscCheck(o.feDegree == 1 || o.feDegree == 2, comm, PETSC_ERR_USER_INPUT, "-mech_fe_degree must be 1 or 2, got %d",
             o.feDegree);
  p.rollers.clear();
  for (const auto& item : Split(rollers, ',')) {
    if (item.empty()) continue;
    const auto parts = Split(item, ':');
    PetscCheck(parts.size() == 2 && ComponentIndex(parts[1]) >= 0, comm, PETSC_ERR_USER_INPUT,
               "-load_rollers: '%s' is not label:x or label:y", item.c_str());
    p.rollers.emplace_back(parts[0], ComponentIndex(parts[1]));
  }
  p.velocities.clear();
  for (const auto& item : Split(velocity, ',')) {
    if (item.empty()) continue;
    const auto parts = Split(item, ':');
    char* end = nullptr;
    const double value = parts.size() == 3 ? std::strtod(parts[2].c_str(), &end) : 0.0;
    PetscCheck(parts.size() == 3 && ComponentIndex(parts[1]) >= 0 && end && *end == 0, comm, PETSC_ERR_USER_INPUT,
               "-load_velocity: '%s' is not label:x:value or label:y:value", item.c_str());
    p.velocities.push_back({parts[0], ComponentIndex(parts[1]), value});
  }
  p.fixedPoints.clear();
  if (fixSet) {
    PetscCheck(nFix % 2 == 0, comm, PETSC_ERR_USER_INPUT, "-load_fix_points takes x,y pairs, got %" PetscInt_FMT " numbers",
               nFix);
    for (PetscInt i = 0; i < nFix; i += 2) p.fixedPoints.push_back({fix[i], fix[i + 1]});
  }
  PetscCheck(!(scheduleSet && rampSet), comm, PETSC_ERR_USER_INPUT, "give -load_ramp_time or -load_schedule, not both");
  PetscCheck(ramp >= 0, comm, PETSC_ERR_USER_INPUT, "-load_ramp_time must be >= 0, got %g", ramp);
  o.scheduleTime = {ramp};
  o.scheduleFactor = {1.0};
  if (scheduleSet) {
    PetscCheck(nSchedule >= 2 && nSchedule % 2 == 0, comm, PETSC_ERR_USER_INPUT,
               "-load_schedule takes t,factor pairs, got %" PetscInt_FMT " numbers", nSchedule);
    o.scheduleTime.clear(), o.scheduleFactor.clear();
    for (PetscInt i = 0; i < nSchedule; i += 2) {
      PetscCheck(i == 0 ? schedule[i] >= 0 : schedule[i] > schedule[i - 2], comm, PETSC_ERR_USER_INPUT,
                 "-load_schedule: times must start at >= 0 and increase, got %g after %g", schedule[i],
                 i ? schedule[i - 2] : 0.0);
      o.scheduleTime.push_back(schedule[i]);
      o.scheduleFactor.push_back(schedule[i + 1]);
    }
  }
  o.stagedLoading = staged;
  if (o.staged()) {
    if (o.stageMax == 0) o.stageMax = p.confinement;
    PetscCheck(p.confinement > 0, comm, PETSC_ERR_USER_INPUT,
               "-load_staged needs -load_confinement > 0 (the unit the stages scale), got %g", p.confinement);
    PetscCheck(o.stageFirst <= o.stageMax, comm, PETSC_ERR_USER_INPUT,
               "-load_stage_first %g is above -load_stage_max %g", o.stageFirst, o.stageMax);
    PetscCheck(o.stageIncrease > 0, comm, PETSC_ERR_USER_INPUT, "-load_stage_increase must be > 0, got %g",
               o.stageIncrease);
    PetscCheck(o.stageRate >= 0 && o.stageHold >= 0, comm, PETSC_ERR_USER_INPUT,
               "-load_stage_rate and -load_stage_hold must be >= 0, got %g and %g", o.stageRate, o.stageHold);
    PetscCheck(o.stageKineticRatio > 0, comm, PETSC_ERR_USER_INPUT, "-load_stage_kinetic_ratio must be > 0, got %g",
               o.stageKineticRatio);
    PetscCheck(!(scheduleSet || rampSet), comm, PETSC_ERR_USER_INPUT,
               "give -load_staged or -load_ramp_time/-load_schedule, not both");
  }
  PetscCheck(o.stageFirst >= 0, comm, PETSC_ERR_USER_INPUT, "-load_stage_first must be >= 0, got %g", o.stageFirst);
  if (mesh && o.kind != MechKind::None) {
    for (const auto& l : p.labels()) PetscCall(RequireLabel(*mesh, l, "a mechanical load or constraint"));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode FdemOptionsFromOptions(MPI_Comm comm, const MechanicsOptions& mech, FdemOptions& o) {
  const char* dampings[] = {"none", "viscous", "local"};
  const char* tsTypes[] = {"cd", "basicsymplectic"};
  const char* scopes[] = {"all", "bonded"};
  PetscInt scope = o.dampingScope == "all" ? 0 : 1;
  const char* initialStates[] = {"rest", "static_fe"};
  PetscInt initial = o.initialState == "rest" ? 0 : 1;
  PetscInt damping = o.damping == "none" ? 0 : o.damping == "viscous" ? 1 : 2, ts = o.tsType == "cd" ? 0 : 1;
  PetscFunctionBeginUser;
  PetscBool dtOverride = o.dtOverride ? PETSC_TRUE : PETSC_FALSE, stop = o.stop ? PETSC_TRUE : PETSC_FALSE;
  char law[64];
  std::snprintf(law, sizeof law, "%s", o.jointLaw.c_str());
  std::string lawHelp = "Joint law, by its registered name (";
  for (const auto& n : fdem::JointLawNames()) lawHelp += (lawHelp.back() == '(' ? "" : ", ") + n;
  lawHelp += "): elastic never breaks; munjiza-mixed softens and breaks";
  const char* softenings[] = {"exact", "munjiza"};
  PetscInt soft = o.softening == "exact" ? 0 : 1;
  PetscBool contact = o.contact ? PETSC_TRUE : PETSC_FALSE, stopAtOnset = o.stopAtOnset ? PETSC_TRUE : PETSC_FALSE;
  static const char* producedNames[] = {"circle", "transport"};
  PetscBool producedSet = PETSC_FALSE;
  PetscInt produced = o.produced == FdemOptions::Produced::Transport ? 1 : 0;
  PetscOptionsBegin(comm, "fdem_", "Explicit FDEM", "breakout");
  PetscCall(PetscOptionsReal("-pn", "Joint normal penalty p_n [Pa] (stiffness p_n/h)", "", o.pn, &o.pn, nullptr));
  PetscCall(PetscOptionsReal("-pt", "Joint tangential penalty p_t [Pa]", "", o.pt, &o.pt, nullptr));
  PetscCall(PetscOptionsReal("-ft", "Joint tensile strength f_t [Pa] (pre-peak law)", "", o.ft, &o.ft, nullptr));
  PetscCall(PetscOptionsReal("-fracture_radius",
                             "Cells with centroid within this radius get own nodes and joints (< 0: all, 0: none) [m]", "",
                             o.fractureRadius, &o.fractureRadius, nullptr));
  PetscCall(PetscOptionsReal("-zone_growth",
                             "The fracture zone grows: a continuum element joins it when its stress reaches this fraction "
                             "eta of the joints' Mohr-Coulomb envelope (with tension cut-off f_t), and the continuum "
                             "neighbours of damage at the zone's edge join (0: the zone is fixed; docs/prediction.md)",
                             "", o.zoneGrowth, &o.zoneGrowth, nullptr));
  PetscCall(PetscOptionsInt("-zone_growth_relax_steps",
                            "A joint inserted by the zone's growth starts with the rock's traction as offsets; from its "
                            "damage onset they fall linearly to zero over this many steps, so that contact takes over "
                            "a geometric closure when it breaks (0: they stay; docs/prediction.md)",
                            "", o.zoneGrowthRelaxSteps, &o.zoneGrowthRelaxSteps, nullptr));
  PetscCall(PetscOptionsEList("-damping", "Damping for quasi-static runs: none, viscous (report, 2 mu_d D) or local "
                              "non-viscous (Cundall)",
                              "", dampings, 3, dampings[damping], &damping, nullptr));
  PetscCall(PetscOptionsReal("-local_damping", "Local damping coefficient (0..1)", "", o.localDamping, &o.localDamping,
                             nullptr));
  PetscCall(PetscOptionsEList("-damping_scope",
                              "Local damping on all nodes, or only on bonded elements (bonded: an element with a fully "
                              "broken joint moves undamped, so fragments are not held back)",
                              "", scopes, 2, scopes[scope], &scope, nullptr));
  PetscCall(PetscOptionsReal("-damping_ratio", "Viscous: fraction of critical damping at the highest frequency, sets mu_d",
                             "", o.dampingRatio, &o.dampingRatio, nullptr));
  PetscCall(PetscOptionsReal("-safety", "Time step as a fraction of the computed critical step", "", o.safety, &o.safety,
                             nullptr));
  PetscCall(PetscOptionsReal("-dt", "Time step [s] (0: safety x dt_crit); above dt_crit is refused", "", o.dt, &o.dt,
                             nullptr));
  PetscCall(PetscOptionsBool("-dt_override", "Accept a -fdem_dt above the computed critical step", "", dtOverride,
                             &dtOverride, nullptr));
  PetscCall(PetscOptionsEList("-ts", "Time stepper: cd (breakout's TS type, fused loop) or basicsymplectic (PETSc type 1)",
                              "", tsTypes, 2, tsTypes[ts], &ts, nullptr));
  PetscCall(PetscOptionsInt("-max_steps", "Largest number of steps", "", o.maxSteps, &o.maxSteps, nullptr));
  PetscCall(PetscOptionsReal("-max_time", "End time [s] (0: until the stop rule)", "", o.maxTime, &o.maxTime, nullptr));
  PetscCall(PetscOptionsBool("-stop", "Stop at equilibrium once the loads are held", "", stop, &stop, nullptr));
  PetscCall(PetscOptionsReal("-stop_kinetic_ratio", "Stop rule: kinetic / strain energy below this", "",
                             o.stopKineticRatio, &o.stopKineticRatio, nullptr));
  PetscCall(PetscOptionsReal("-stop_residual", "Stop rule: |out-of-balance force| / |external force| below this", "",
                             o.stopResidual, &o.stopResidual, nullptr));
  PetscCall(PetscOptionsInt("-check_every", "Steps between stop-rule checks", "", o.checkEvery, &o.checkEvery, nullptr));
  PetscCall(PetscOptionsReal("-monitor_seconds", "Wall time between monitor lines (0: none; -quiet: none)", "",
                             o.monitorSeconds, &o.monitorSeconds, nullptr));
  PetscCall(PetscOptionsReal("-mass_scaling", "Selective mass scaling to this dt [s] (quasi-static only; 0: off)", "",
                             o.massScaling, &o.massScaling, nullptr));
  PetscCall(PetscOptionsEList("-initial_state",
                              "Start from rest (loads applied by the schedule) or from the static FE equilibrium of the "
                              "full loads (static_fe: P1 on the same mesh, the joints unloaded; the far field needs no "
                              "wave transits to load)",
                              "", initialStates, 2, initialStates[initial], &initial, nullptr));
  PetscCall(PetscOptionsString("-joint_law", lawHelp.c_str(), "", law, law, sizeof law, nullptr));
  PetscCall(PetscOptionsReal("-GI", "Mode I fracture energy G_I [J/m^2]", "", o.GI, &o.GI, nullptr));
  PetscCall(PetscOptionsReal("-GII", "Mode II fracture energy G_II [J/m^2]", "", o.GII, &o.GII, nullptr));
  PetscCall(PetscOptionsReal("-cohesion", "Joint cohesion c [Pa] (shear strength c + sigma_n tan phi)", "", o.cohesion,
                             &o.cohesion, nullptr));
  PetscCall(PetscOptionsReal("-joint_friction", "Joint friction coefficient tan phi (the report's mu)", "",
                             o.jointFriction, &o.jointFriction, nullptr));
  PetscCall(PetscOptionsEList("-softening",
                              "Softening length: exact (softening area = G) or munjiza (3 G / f, Munjiza's codes: 1.159 G)",
                              "", softenings, 2, softenings[soft], &soft, nullptr));
  PetscCall(PetscOptionsBool("-contact", "Contact between fragments once joints break (with a breaking law)", "", contact,
                             &contact, nullptr));
  PetscCall(PetscOptionsReal("-contact_penalty",
                             "Contact penalty p_c [Pa] (0: p_n a/(6h), the joints' closing stiffness, a the altitude "
                             "onto a joint, h the joint's size)",
                             "", o.contactPenalty,
                             &o.contactPenalty, nullptr));
  PetscCall(PetscOptionsReal("-contact_friction", "Coulomb friction of contacts (< 0: -fdem_joint_friction)", "",
                             o.contactFriction, &o.contactFriction, nullptr));
  PetscCall(PetscOptionsReal("-removal_diameter",
                             "Diameter d_r of the removal circle at the hole centre [m]: elements whose centroid enters "
                             "it are removed, the solids production (report 5.2.4; 0: none)",
                             "", o.removalDiameter, &o.removalDiameter, nullptr));
  PetscCall(PetscOptionsEList("-produced",
                              "What counts as produced and is removed: circle (an element whose centroid enters the "
                              "removal circle, -fdem_removal_diameter; report 5.2.4) or transport (a fragment no longer "
                              "held by the rock through unbroken joints, once half of its area is inside the hole: the "
                              "seepage force carried it there; no element size enters)",
                              "", producedNames, 2, producedNames[produced], &produced, &producedSet));
  PetscCall(PetscOptionsReal("-collapse_solids", "Solids production [%] at which the run counts the sample as collapsed",
                             "", o.collapseSolids, &o.collapseSolids, nullptr));
  PetscCall(PetscOptionsBool("-stop_at_onset",
                             "End the run at the onset of solids production, the first removal (for ensembles of the "
                             "onset; needs a definition of produced: -fdem_removal_diameter or -fdem_produced transport)",
                             "", stopAtOnset, &stopAtOnset, nullptr));
  PetscCall(PetscOptionsInt("-perturb_seed",
                            "Ensemble member: > 0 displaces every free node at t = 0 by a random vector from this seed, "
                            "at most -fdem_perturb_size (0: the unperturbed run)",
                            "", o.perturbSeed, &o.perturbSeed, nullptr));
  PetscCall(PetscOptionsReal("-perturb_size", "Ensemble member: the largest displacement at t = 0, as a fraction of the "
                             "shortest element edge", "", o.perturbSize, &o.perturbSize, nullptr));
  PetscOptionsEnd();
  if (mech.quiet) o.monitorSeconds = 0;
  o.stopAtOnset = stopAtOnset;
  o.produced = produced == 1 ? FdemOptions::Produced::Transport : FdemOptions::Produced::Circle;
  o.jointLaw = law;
  o.softening = softenings[soft];
  o.contact = contact;
  PetscCheck(fdem::FindJointLaw(o.jointLaw), comm, PETSC_ERR_USER_INPUT, "-fdem_joint_law %s is not a registered law (%s)",
             o.jointLaw.c_str(), lawHelp.c_str());
  PetscCheck(o.GI > 0 && o.GII > 0, comm, PETSC_ERR_USER_INPUT, "-fdem_GI and -fdem_GII must be > 0, got %g and %g", o.GI,
             o.GII);
  PetscCheck(o.cohesion > 0, comm, PETSC_ERR_USER_INPUT, "-fdem_cohesion must be > 0, got %g", o.cohesion);
  PetscCheck(o.jointFriction >= 0, comm, PETSC_ERR_USER_INPUT, "-fdem_joint_friction must be >= 0, got %g",
             o.jointFriction);
  PetscCheck(o.contactPenalty >= 0, comm, PETSC_ERR_USER_INPUT, "-fdem_contact_penalty must be >= 0, got %g",
             o.contactPenalty);
  PetscCheck(o.removalDiameter >= 0, comm, PETSC_ERR_USER_INPUT, "-fdem_removal_diameter must be >= 0, got %g",
             o.removalDiameter);
  PetscCheck(o.collapseSolids > 0 && o.collapseSolids <= 100, comm, PETSC_ERR_USER_INPUT,
             "-fdem_collapse_solids must lie in (0, 100], got %g", o.collapseSolids);
  PetscCheck(o.produced != FdemOptions::Produced::Transport || o.removalDiameter == 0, comm, PETSC_ERR_USER_INPUT,
             "-fdem_removal_diameter %g is the removal circle, the other definition of produced: -fdem_produced transport "
             "does not use it (set it to 0, or choose -fdem_produced circle)",
             o.removalDiameter);
  PetscCheck(!producedSet || o.produced != FdemOptions::Produced::Circle || o.removalDiameter > 0, comm,
             PETSC_ERR_USER_INPUT,
             "-fdem_produced circle needs the circle: -fdem_removal_diameter is %g (give its diameter, e.g. 16e-3 for the "
             "TWC's 19 mm hole)",
             o.removalDiameter);
  PetscCheck(!o.stopAtOnset || o.removalDiameter > 0 || o.produced == FdemOptions::Produced::Transport, comm,
             PETSC_ERR_USER_INPUT,
             "-fdem_stop_at_onset needs a definition of produced to define the onset: -fdem_removal_diameter is %g and "
             "-fdem_produced is circle (set the circle's diameter, or -fdem_produced transport)",
             o.removalDiameter);
  PetscCheck(o.zoneGrowth >= 0 && o.zoneGrowth < 1, comm, PETSC_ERR_USER_INPUT,
             "-fdem_zone_growth must lie in [0, 1) (a fraction of the failure envelope; 0: a fixed zone), got %g",
             o.zoneGrowth);
  PetscCheck(o.zoneGrowth == 0 || o.jointLaw != "elastic", comm, PETSC_ERR_USER_INPUT,
             "-fdem_zone_growth %g needs a breaking joint law (-fdem_joint_law munjiza-mixed): the elastic law never "
             "fails, so there is nothing to grow towards",
             o.zoneGrowth);
  if (o.zoneGrowth > 0 && o.fractureRadius < 0)  // said, not ignored: the case may set one, the user the other
    PetscCall(PetscPrintf(comm, "fdem: -fdem_zone_growth %g has nothing to grow: -fdem_fracture_radius %g joints the "
                                "whole mesh from the start\n",
                          o.zoneGrowth, o.fractureRadius));
  PetscCheck(o.zoneGrowthRelaxSteps >= 0, comm, PETSC_ERR_USER_INPUT,
             "-fdem_zone_growth_relax_steps must be >= 0, got %" PetscInt_FMT, o.zoneGrowthRelaxSteps);
  PetscCheck(o.perturbSeed >= 0, comm, PETSC_ERR_USER_INPUT, "-fdem_perturb_seed must be >= 0, got %" PetscInt_FMT,
             o.perturbSeed);
  PetscCheck(o.perturbSize > 0 && o.perturbSize < 1e-3, comm, PETSC_ERR_USER_INPUT,
             "-fdem_perturb_size must lie in (0, 1e-3) (a fraction of the shortest edge: a perturbation, not a load), "
             "got %g", o.perturbSize);
  o.dtOverride = dtOverride;
  o.stop = stop;
  o.damping = dampings[damping];
  o.dampingScope = scopes[scope];
  o.initialState = initialStates[initial];
  o.tsType = tsTypes[ts];
  PetscCheck(o.zoneGrowth == 0 || o.tsType == "cd", comm, PETSC_ERR_USER_INPUT,
             "-fdem_zone_growth %g runs with breakout's own time stepper (-fdem_ts cd): the tied copies and the "
             "joints' relaxation are kept by its fused step, not by -fdem_ts %s",
             o.zoneGrowth, o.tsType.c_str());
  PetscCheck(o.pn > 0, comm, PETSC_ERR_USER_INPUT, "-fdem_pn must be > 0, got %g", o.pn);
  PetscCheck(o.pt > 0, comm, PETSC_ERR_USER_INPUT, "-fdem_pt must be > 0, got %g", o.pt);
  PetscCheck(o.ft > 0, comm, PETSC_ERR_USER_INPUT, "-fdem_ft must be > 0, got %g", o.ft);
  PetscCheck(o.safety > 0 && o.safety <= 1, comm, PETSC_ERR_USER_INPUT, "-fdem_safety must lie in (0, 1], got %g",
             o.safety);
  PetscCheck(o.dt >= 0, comm, PETSC_ERR_USER_INPUT, "-fdem_dt must be >= 0, got %g", o.dt);
  PetscCheck(o.localDamping >= 0 && o.localDamping < 1, comm, PETSC_ERR_USER_INPUT,
             "-fdem_local_damping must lie in [0, 1), got %g", o.localDamping);
  PetscCheck(o.dampingRatio >= 0, comm, PETSC_ERR_USER_INPUT, "-fdem_damping_ratio must be >= 0, got %g", o.dampingRatio);
  PetscCheck(o.checkEvery > 0, comm, PETSC_ERR_USER_INPUT, "-fdem_check_every must be > 0");
  PetscCheck(o.massScaling >= 0, comm, PETSC_ERR_USER_INPUT, "-fdem_mass_scaling must be >= 0, got %g", o.massScaling);
  PetscCheck(!mech.stageTransportPause || mech.staged(), comm, PETSC_ERR_USER_INPUT,
             "-load_stage_transport_pause pauses the staged ramp while a fragment travels to the hole: it needs "
             "-load_staged");
  PetscFunctionReturn(0);
}

std::string ReferenceFor(const Mesh& mesh, const MechanicsOptions& o) {
  const auto& p = o.problem;
  // The references are for a circular hole of radius R_w centred at the origin: a user's mesh is
  // compared with them only if its 'well' is that circle (to 1e-3 of R_w, on its vertices).
  if (mesh.geometry.kind == SceneKind::File) {
    double rMin = 1, rMax = 0;
    const double R = mesh.geometry.R_w;
    if (LabelVertexRadii(mesh, "well", rMin, rMax) || rMin > rMax || std::fabs(rMin - R) > 1e-3 * R ||
        std::fabs(rMax - R) > 1e-3 * R)
      return "";
  }
  if (p.outerLoad != ElasticityProblem::OuterLoad::Pressure) return "kirsch";
  if (mesh.geometry.circularOuter() && p.velocities.empty() && p.fixedPoints.empty()) return "poro_cylinder";
  return "";
}

namespace {

analytic::PoroCylinder PoroReference(const ElasticityProblem& p) {
  analytic::PoroCylinder c;
  c.m = p.material;
  c.flow = p.flow;
  c.alpha = p.alpha;
  c.P_mw = p.wellPressure;
  c.S_c = p.confinement;
  c.convention = p.convention;
  return c;
}

analytic::Kirsch KirschReference(const ElasticityProblem& p) {
  analytic::Kirsch k;
  k.m = p.material;
  k.a = p.flow.R_w;
  k.S_x = p.S_x, k.S_y = p.S_y, k.P_i = p.wellPressure;
  return k;
}

// Cell stresses of a displacement given at the vertices (exact for P1).
void StressFromVertexDisplacement(const Mesh& mesh, const analytic::Elastic& m, const std::vector<double>& u,
                                  std::vector<double>& stress) {
  const size_t nc = mesh.cellVertices.size() / 3;
  stress.resize(3 * nc);
  const double G = m.G(), L = m.lambda();
  for (size_t c = 0; c < nc; ++c) {
    const PetscInt* vs = &mesh.cellVertices[3 * c];
    double x[3], y[3];
    for (int k = 0; k < 3; ++k) x[k] = mesh.vertexXY[2 * vs[k]], y[k] = mesh.vertexXY[2 * vs[k] + 1];
    const double t2 = (x[1] - x[0]) * (y[2] - y[0]) - (x[2] - x[0]) * (y[1] - y[0]);
    const double gx[3] = {(y[1] - y[2]) / t2, (y[2] - y[0]) / t2, (y[0] - y[1]) / t2};
    const double gy[3] = {(x[2] - x[1]) / t2, (x[0] - x[2]) / t2, (x[1] - x[0]) / t2};
    double exx = 0, eyy = 0, exy = 0;
    for (int k = 0; k < 3; ++k) {
      const double ux = u[2 * vs[k]], uy = u[2 * vs[k] + 1];
      exx += ux * gx[k], eyy += uy * gy[k], exy += 0.5 * (ux * gy[k] + uy * gx[k]);
    }
    stress[3 * c] = L * (exx + eyy) + 2 * G * exx;
    stress[3 * c + 1] = L * (exx + eyy) + 2 * G * eyy;
    stress[3 * c + 2] = 2 * G * exy;
  }
}

double CellPressure(const Mesh& mesh, const ElasticityProblem& p, size_t c) {
  const PetscInt* vs = &mesh.cellVertices[3 * c];
  if (!p.vertexPressure.empty()) return (p.vertexPressure[vs[0]] + p.vertexPressure[vs[1]] + p.vertexPressure[vs[2]]) / 3;
  if (p.flow.P_o == 0 && p.flow.P_w == 0) return 0.0;
  const double x = (mesh.vertexXY[2 * vs[0]] + mesh.vertexXY[2 * vs[1]] + mesh.vertexXY[2 * vs[2]]) / 3;
  const double y = (mesh.vertexXY[2 * vs[0] + 1] + mesh.vertexXY[2 * vs[1] + 1] + mesh.vertexXY[2 * vs[2] + 1]) / 3;
  return p.flow.pressure(std::hypot(x, y));
}

}  // namespace

std::vector<Field> StressFields(const std::vector<double>& cellStress, const std::vector<double>& cellPressure,
                                double alpha) {
  const size_t nc = cellPressure.size();
  const char* names[] = {"sigma_eff_xx", "sigma_eff_yy", "sigma_eff_xy", "sigma_eff_1", "sigma_eff_2",
                         "sigma_xx", "sigma_yy", "sigma_xy", "sigma_1", "sigma_2", "p_cell"};
  std::vector<Field> fields;
  for (const char* n : names) fields.push_back({n, 1, std::vector<double>(nc)});
  for (size_t c = 0; c < nc; ++c) {
    const double* t = &cellStress[3 * c];
    const double ap = alpha * cellPressure[c];
    const double m = 0.5 * (t[0] + t[1]), R = std::hypot(0.5 * (t[0] - t[1]), t[2]);
    const double v[11] = {t[0], t[1], t[2], m + R, m - R, t[0] - ap, t[1] - ap, t[2], m + R - ap, m - R - ap,
                          cellPressure[c]};
    for (int i = 0; i < 11; ++i) fields[i].values[c] = v[i];
  }
  return fields;
}

// ---------------------------------------------------------------------------------------------
// Static FE.

PetscErrorCode RunStaticFe(const Mesh& mesh, const MechanicsOptions& o, MechanicsResult& r) {
  MPI_Comm comm = PetscObjectComm((PetscObject)mesh.dm);
  PetscFunctionBeginUser;
  PetscCheck(o.problem.velocities.empty() && o.problem.fixedPoints.empty(), comm, PETSC_ERR_USER_INPUT,
             "-load_velocity and -load_fix_points are FDEM loads; the static FE path takes rollers (-load_rollers)");
  StaticElasticity fe;
  const double t0 = WallTime();
  PetscCall(fe.setup(mesh, o.feDegree, o.problem));
  PetscCall(fe.solve());
  const double solveTime = WallTime() - t0;
  PetscCall(fe.vertexDisplacement(r.vertexDisplacement));
  StressFromVertexDisplacement(mesh, o.problem.material, r.vertexDisplacement, r.cellStress);
  r.cellPressure.resize(mesh.cellVertices.size() / 3);
  for (size_t c = 0; c < r.cellPressure.size(); ++c) r.cellPressure[c] = CellPressure(mesh, o.problem, c);
  r.reference = ReferenceFor(mesh, o);
  if (r.reference == "poro_cylinder") PetscCall(fe.errors(PoroReference(o.problem), r.uError, r.hoopError));
  if (r.reference == "kirsch") PetscCall(fe.errors(KirschReference(o.problem), r.uError, r.hoopError));
  r.json.set("method", "fe").set("degree", o.feDegree).set("unknowns", static_cast<long>(fe.globalDofs()))
      .set("solve_s", solveTime);
  PetscCall(PetscPrintf(comm, "mechanics: static FE P%d, %" PetscInt_FMT " unknowns, solved in %.3g s\n", o.feDegree,
                        fe.globalDofs(), solveTime));
  PetscFunctionReturn(0);
}

// ---------------------------------------------------------------------------------------------
// FDEM through TS.

namespace {

// The TS type "breakoutcd": one call of a user step function per time step.
using CdStepFn = PetscErrorCode (*)(TS, void*);
struct TsCentralDifference {
  CdStepFn step = nullptr;
  void* ctx = nullptr;
};

PetscErrorCode TSStep_BreakoutCD(TS ts) {
  auto* cd = static_cast<TsCentralDifference*>(ts->data);
  PetscFunctionBeginUser;
  PetscCheck(cd->step, PetscObjectComm((PetscObject)ts), PETSC_ERR_ORDER, "breakoutcd: no step function set");
  PetscCall(TSPreStage(ts, ts->ptime));
  PetscCall(cd->step(ts, cd->ctx));
  PetscCall(PetscObjectStateIncrease((PetscObject)ts->vec_sol));
  ts->ptime += ts->time_step;
  PetscFunctionReturn(0);
}

PetscErrorCode TSDestroy_BreakoutCD(TS ts) {
  PetscFunctionBeginUser;
  delete static_cast<TsCentralDifference*>(ts->data);
  ts->data = nullptr;
  PetscFunctionReturn(0);
}

PetscErrorCode TSCreate_BreakoutCD(TS ts) {
  PetscFunctionBeginUser;
  ts->data = new TsCentralDifference;
  ts->ops->step = TSStep_BreakoutCD;
  ts->ops->destroy = TSDestroy_BreakoutCD;
  ts->usessnes = PETSC_FALSE;
  ts->default_adapt_type = TSADAPTNONE;
  PetscFunctionReturn(0);
}

PetscErrorCode RegisterCentralDifference() {
  static bool done = false;
  PetscFunctionBeginUser;
  if (!done) PetscCall(TSRegister("breakoutcd", TSCreate_BreakoutCD));
  done = true;
  PetscFunctionReturn(0);
}

struct FdemRunContext {
  fdem::FdemSystem* sys = nullptr;
  const MechanicsOptions* mech = nullptr;
  const FdemOptions* opts = nullptr;
  FdemSeries* series = nullptr;
  const std::vector<double>* elementPressure = nullptr;
  PetscInt lastSnapshot = -1;
  // Fracture, removal and the staged confinement (the TWC procedure).
  bool fracture = false;
  double removalRadius = 0, transit = 0;  // removal circle; P-wave transit time of the domain [s]
  double holeRadius = 0;                  // R_w (the transport definition; 0: no hole)
  bool transport = false;                 // -fdem_produced transport
  fdem::FragmentCensus census;            // the fragments at the last check
  FdemTsRun::Fragments fragments;
  double lambda = 0;                      // the staged load factor (confinement / -load_confinement)
  int stage = 0;
  bool holding = false, stagesDone = false, collapsed = false, stoppedAtOnset = false;
  double stageTarget = 0, rampRate = 0, phaseStart = 0, lastRemoval = -INFINITY, lastCheckTime = 0;
  double onsetConfinement = NAN, onsetTime = NAN, collapseConfinement = NAN;
  double firstBreakLoadFactor = NAN, firstBreakTime = NAN, onsetLoadFactor = NAN;
  double firstDamageLoadFactor = NAN, firstDamageTime = NAN;  // the first joint end past its peak
  double firstDamageRadius = NAN;                               // [m] of the most damaged joint then
  double zoneEdgeLoadFactor = NAN, zoneEdgeTime = NAN, zoneEdgeRadius = NAN;  // damage at the zone's edge
  bool zoneEdgeInterface = false;  // ... first on a joint between the zone and the continuum
  bool unconstrained = false, rotationWarned = false;  // no roller, fixed point or driven label
  std::size_t onsetsAtEdgeLook = 0;                    // damage onsets when the zone's edge was last looked at
  std::string collapseReason;
  PetscInt lastSolidsRow = -1;
  const std::vector<FdemPlaten>* platens = nullptr;
  coupling::FlowCoupling* flow = nullptr;  // two-way flow (-couple_flow darcy, darcy_tight)
  std::vector<double> peakPlatenStress, peakPlatenForce;
  double peakMeanPlatenStress = 0, peakMeanPlatenForce = 0;  // of the platens' mean at one time
  double loadFactor(double t) const { return mech->staged() ? lambda : mech->loadFactor(t); }
  double dt = 0, wallStart = 0, lastMonitor = 0;
  double residualRatio = NAN, kineticRatio = NAN;
  double firstResidual = NAN, firstResidualWall = NAN;
  // -load_stage_transport_pause: when the latest fragment came loose, and how many were loose then.
  double looseSince = -INFINITY;
  std::size_t looseSeen = 0;
  PetscInt steps = 0;
  bool converged = false, stagnated = false;
  double bestResidual = INFINITY;
  PetscInt checksSinceBest = 0;
  // Checkpoint and restart (checkpoint.hpp): where and when to write, the mesh's fingerprint.
  FdemCheckpoint* checkpoint = nullptr;
  double lastCheckpointWall = 0;
  double startTime = 0;  // the simulated time this run started from (a restart's; not archived)
  std::uint64_t meshFingerprint = 0;
  // The run's own state for a checkpoint (its pointers and wall-clock figures are not state).
  template <class Ar>
  void archive(Ar& ar) {
    ar(lastSnapshot, fragments, lambda, stage, holding, stagesDone, collapsed, stoppedAtOnset, stageTarget, rampRate,
       phaseStart, lastRemoval, lastCheckTime, onsetConfinement, onsetTime, collapseConfinement, firstBreakLoadFactor,
       firstBreakTime, onsetLoadFactor, firstDamageLoadFactor, firstDamageTime, firstDamageRadius, zoneEdgeLoadFactor,
       zoneEdgeTime, zoneEdgeRadius, zoneEdgeInterface, rotationWarned, onsetsAtEdgeLook, collapseReason,
       lastSolidsRow, peakPlatenStress, peakPlatenForce, peakMeanPlatenStress, peakMeanPlatenForce, residualRatio,
       kineticRatio, steps, converged, stagnated, bestResidual, checksSinceBest, looseSince, looseSeen);
  }
};

// The signal that asks a run to checkpoint and stop (SIGTERM, SIGUSR1: a batch queue's notice).
volatile std::sig_atomic_t gStopSignal = 0;
extern "C" void OnStopSignal(int signal) { gStopSignal = signal; }

// The FDEM mesh a checkpoint belongs to: its reference positions and triangles.
std::uint64_t MeshFingerprint(const fdem::FdemSystem& sys) {
  const std::uint64_t h = Fnv1a(sys.x0().data(), sys.x0().size() * sizeof(double));
  return Fnv1a(sys.triangles().data(), sys.triangles().size() * sizeof(std::int32_t), h);
}

// The layout of the checkpoint's payload in this build (archive.hpp): the system's and the run
// context's member lists.
std::uint64_t PayloadLayout(fdem::FdemSystem& sys, FdemRunContext& c) {
  ArchiveLayout l;
  PetscInt step = 0;
  double time = 0, dt = 0;
  std::string csv;
  l(step, time, dt, sys, c, csv, csv, csv);
  return Fnv1a(l.layout().data(), l.layout().size());
}

// The checkpoint (checkpoint.hpp): the payload's layout, the TS step, time and dt, the system, the
// run's context and the CSV histories, in this order.
PetscErrorCode WriteFdemCheckpoint(TS ts, FdemRunContext& c) {
  PetscFunctionBeginUser;
  PetscInt step;
  PetscReal t;
  PetscCall(TSGetStepNumber(ts, &step));
  PetscCall(TSGetTime(ts, &t));
  double time = t, dt = c.dt;
  std::string none;
  ArchiveWriter w;
  std::uint64_t layout = PayloadLayout(*c.sys, c);
  w(layout, step, time, dt, *c.sys, c);
  w(c.series ? c.series->csv : none, c.series ? c.series->solidsCsv : none, c.series ? c.series->platensCsv : none);
  PetscCall(WriteCheckpointFile(*c.checkpoint, c.meshFingerprint, w.bytes()));
  ++c.checkpoint->written, c.checkpoint->lastStep = step;
  c.lastCheckpointWall = WallTime();
  PetscFunctionReturn(0);
}

PetscErrorCode StepFailure(TS ts, FdemRunContext& c, std::size_t bad, bool nonFinite) {
  PetscInt step;
  PetscReal t;
  PetscFunctionBeginUser;
  PetscCall(TSGetStepNumber(ts, &step));
  PetscCall(TSGetTime(ts, &t));
  const auto& x0 = c.sys->x0();
  const auto& conn = c.sys->triangles();
  for (int k = 0; k < 3; ++k)  // NaN positions also fail the det F > 0 test: name them as such
    for (int i = 0; i < 2; ++i) nonFinite |= !std::isfinite(c.sys->x()[2 * conn[3 * bad + k] + i]);
  const double cx = (x0[2 * conn[3 * bad]] + x0[2 * conn[3 * bad + 1]] + x0[2 * conn[3 * bad + 2]]) / 3;
  const double cy = (x0[2 * conn[3 * bad] + 1] + x0[2 * conn[3 * bad + 1] + 1] + x0[2 * conn[3 * bad + 2] + 1]) / 3;
  SETERRQ(PETSC_COMM_SELF, PETSC_ERR_NOT_CONVERGED,
          "FDEM step %" PetscInt_FMT " (t = %g s): element %zu at (%g, %g) %s. The step %g s may be above the stable "
          "limit (check -fdem_dt, -fdem_dt_override, the penalties and the loads)",
          step, (double)t, bad, cx, cy, nonFinite ? "has NaN or Inf values" : "inverted (det F <= 0)", c.dt);
}

PetscErrorCode CdStep(TS ts, void* ctx) {
  auto& c = *static_cast<FdemRunContext*>(ctx);
  PetscFunctionBeginUser;
  std::size_t bad = 0;
  bool nonFinite = false;
  c.sys->setTime(ts->ptime);
  if (!c.sys->step(ts->time_step, c.loadFactor(ts->ptime), &bad, &nonFinite))
    PetscCall(StepFailure(ts, c, bad, nonFinite));
  PetscFunctionReturn(0);
}

// TSBASICSYMPLECTIC: dq/dt = v (position), dv/dt = a(q, v_{n-1/2}) (momentum).
PetscErrorCode PositionRhs(TS, PetscReal, Vec V, Vec Xdot, void*) {
  PetscFunctionBeginUser;
  PetscCall(VecCopy(V, Xdot));
  PetscFunctionReturn(0);
}

PetscErrorCode MomentumRhs(TS ts, PetscReal t, Vec X, Vec Vdot, void* ctx) {
  auto& c = *static_cast<FdemRunContext*>(ctx);
  const PetscScalar* x;
  PetscScalar* a;
  PetscFunctionBeginUser;
  PetscCall(VecGetArrayRead(X, &x));
  PetscCall(VecGetArray(Vdot, &a));
  std::size_t bad = 0;
  c.sys->setTime(t);
  // The velocity is read from the state itself (the subvectors share its memory): v_{n-1/2}.
  const bool ok = c.sys->acceleration(x, c.sys->v(), c.loadFactor(t), a, &bad);
  PetscCall(VecRestoreArray(Vdot, &a));
  PetscCall(VecRestoreArrayRead(X, &x));
  if (!ok) PetscCall(StepFailure(ts, c, bad, false));
  PetscFunctionReturn(0);
}

// The energy balance of the run so far (system.hpp, EnergyLedger): the error is
// |initial + external - damping - (kinetic + strain + fracture + friction + removed)| /
// (|external| + |initial|).
struct EnergyBalance {
  double kinetic, strain, external, damping, fracture, friction, removed, error;
};
EnergyBalance Balance(const fdem::FdemSystem& sys) {
  EnergyBalance e;
  e.kinetic = sys.kineticEnergy(), e.strain = sys.strainEnergy();
  e.external = sys.energy().external, e.damping = sys.energy().damping;
  e.fracture = sys.fractureDissipated(), e.friction = sys.fracture().frictionDissipated;
  e.removed = sys.fracture().removedEnergy;
  const double stored = e.kinetic + e.strain + e.fracture + e.friction + e.removed;
  // A run started loaded (-fdem_initial_state static_fe), and the joints inserted as the zone grew.
  const double initial = sys.energy().initial + sys.energy().inserted;
  e.error = std::fabs(initial + e.external - e.damping - stored) /
            std::max(std::fabs(e.external) + std::fabs(initial), 1e-300);
  return e;
}

// One snapshot of the FDEM state into the series: node displacement and velocity, element
// stresses and pressure; a CSV row of the energies.
// `row`: also the CSV row (not for the first frame of a restarted run: the straight run has none there).
PetscErrorCode Snapshot(FdemRunContext& c, PetscInt step, double t, bool row = true) {
  PetscFunctionBeginUser;
  if (!c.series || (step == c.lastSnapshot && row)) PetscFunctionReturn(0);
  if (row) c.lastSnapshot = step;
  fdem::FdemSystem& sys = *c.sys;  // balance() uses its force scratch
  const double lambda = c.loadFactor(t);
  double residual, external;
  sys.balance(lambda, residual, external);
  char line[512];
  const EnergyBalance e = Balance(sys);
  std::snprintf(line, sizeof line, "%" PetscInt_FMT ",%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.3e\n", step, t,
                lambda, e.kinetic, e.strain, external > 0 ? residual / external : residual, e.external, e.damping,
                e.fracture, e.friction, e.removed, e.error);
  if (c.series->csv.empty())
    c.series->csv = "step,t_s,load,kinetic_J,strain_J,out_of_balance,external_work_J,damping_J,fracture_J,friction_J,"
                    "removed_J,energy_balance_error\n";
  if (row) c.series->csv += line;
  if (!c.series->writer.isOpen()) PetscFunctionReturn(0);
  const std::size_t n = sys.nodes();
  std::vector<double> u(2 * n), v(sys.v(), sys.v() + 2 * n);
  for (std::size_t i = 0; i < 2 * n; ++i) u[i] = sys.x()[i] - sys.x0()[i];
  std::vector<double> stress;
  fdem::ElementStresses(sys, stress);
  const std::vector<double> zero(sys.elements(), 0.0);
  std::vector<Field> cells = StressFields(stress, c.elementPressure ? *c.elementPressure : zero, c.mech->problem.alpha);
  if (c.fracture) {
    std::vector<double> damage, broken, mode, removed;
    sys.elementFractureFields(damage, broken, mode, removed);
    cells.push_back({"damage", 1, damage});
    cells.push_back({"broken", 1, broken});
    cells.push_back({"failure_mode", 1, mode});
    cells.push_back({"removed", 1, removed});
  }
  if (c.flow) cells.push_back({"permeability", 1, c.flow->cellPermeability()});
  PetscCall(c.series->writer.write(t, {{"displacement", 2, u}, {"velocity", 2, v}}, cells));
  PetscFunctionReturn(0);
}

// A row of the solids CSV (header written once).
void SolidsRow(FdemRunContext& c, PetscInt step, double t) {
  if (!c.series || step == c.lastSolidsRow) return;
  c.lastSolidsRow = step;
  const fdem::FractureCounters& f = c.sys->fracture();
  if (c.series->solidsCsv.empty())
    c.series->solidsCsv = "t_s,confinement_Pa,removed_elements,removed_area_m2,solids_percent,broken_joints,step,stage,"
                          "kinetic_J,strain_J,fracture_J,friction_J,loose_fragments,loose_area_m2,in_hole_area_m2,"
                          "produced_fragments\n";
  const FdemTsRun::Fragments& g = c.fragments;  // at the last check (fragments.hpp)
  char row[640];
  std::snprintf(row, sizeof row,
                "%.9g,%.9g,%zu,%.9g,%.9g,%zu,%" PetscInt_FMT ",%d,%.6g,%.6g,%.6g,%.6g,%zu,%.9g,%.9g,%zu\n", t,
                c.loadFactor(t) * c.mech->problem.confinement, f.removedElements, f.removedArea,
                100.0 * f.removedArea / f.intactArea, f.brokenJoints, step, c.stage, c.sys->kineticEnergy(),
                c.sys->strainEnergy(), c.sys->fractureDissipated(), f.frictionDissipated, g.loose, g.looseArea,
                g.inHoleArea, g.produced);
  c.series->solidsCsv += row;
}

// Every check: removal into the removal circle (report 5.2.4), onset and collapse, and the staged
// confinement: ramp (paused while E_k/E_s is above the quasi-static ratio), hold until no element
// has been removed for the hold time, raise by the stage increase, up to the last level.
std::string FormatMpa(double pa) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g MPa", pa / 1e6);
  return buf;
}

// The staged confinement's rules (docs/fracture.md): a stage ends after this hold without removal,
double StageHoldTime(const MechanicsOptions& m, double transit) { return m.stageHold > 0 ? m.stageHold : 20 * transit; }
// and the ramp raises the load factor (confinement / -load_confinement) at this rate [1/s].
double StageRampRate(const MechanicsOptions& m, double transit) {
  return (m.stageRate > 0 ? m.stageRate : m.stageIncrease * m.stageMax / (10 * transit)) / m.problem.confinement;
}

// Bounds on the simulated time the staged loading still needs [s]. Ramps: up to the last level at
// the ramp rate (the pauses of the kinetic-energy rule add to them, unbounded in principle: not
// counted). Holds: each at least one hold time, and at most 10 (a stage still producing after 10
// hold times is a collapse, FractureCheck). Stages: known once the onset has set the first level;
// before it, at least the last one and at most those from the present level up.
// `stagesLeft`: the stages after the present one, once they are known (else 0).
void StagedTimeLeft(const FdemRunContext& c, double t, double& least, double& most, int& stagesLeft) {
  const MechanicsOptions& m = *c.mech;
  const double P = m.problem.confinement, hold = StageHoldTime(m, c.transit);
  const double rate = c.rampRate > 0 ? c.rampRate : StageRampRate(m, c.transit), last = m.stageMax / P;
  least = most = 0, stagesLeft = 0;
  if (c.stagesDone || c.collapsed) return;
  const bool onsetKnown = c.rampRate > 0 && (m.stageFirst > 0 || c.stage > 0 || c.stageTarget < m.stageMax * (1 - 1e-12));
  const double ramps = std::max(0.0, last - c.lambda) / rate;
  least = ramps + (c.holding ? std::max(0.0, hold - (t - std::max(c.phaseStart, c.lastRemoval))) : hold);
  most = ramps + (c.holding ? std::max(0.0, 10 * hold - (t - c.phaseStart)) : 10 * hold);
  auto stagesAbove = [&](double level) {
    int n = 0;
    for (; level < last * (1 - 1e-12); level = std::min(level * (1 + m.stageIncrease), last)) ++n;
    return n;
  };
  if (onsetKnown) {
    stagesLeft = stagesAbove(c.stageTarget / P);
    least += stagesLeft * hold, most += stagesLeft * 10 * hold;
  } else {
    most += stagesAbove(std::max(c.lambda, 1e-3 * last)) * 10 * hold;
  }
}

// The fragments (fragments.hpp) at a check: the census, the first in the hole, and with
// -fdem_produced transport the removal of those in it (their elements added to `removed`).
PetscErrorCode FragmentCheck(FdemRunContext& c, double t, std::size_t& removed) {
  PetscFunctionBeginUser;
  fdem::FdemSystem& sys = *c.sys;
  FdemTsRun::Fragments& s = c.fragments;
  sys.fragments(c.census);
  const fdem::FragmentCensus& census = c.census;
  s.loose = s.looseElements = 0, s.looseArea = s.inHoleArea = s.speedMax = 0;
  if (census.count() && std::isnan(s.firstLooseTime)) s.firstLooseTime = t, s.firstLooseLoadFactor = c.loadFactor(t);
  for (std::size_t f = 0; f < census.count(); ++f) {
    const std::size_t elements = census.start[f + 1] - census.start[f];
    const bool inHole = sys.fragmentInHole(census, f, 0.0, 0.0, c.holeRadius);
    if (inHole && std::isnan(s.firstInHoleTime)) {
      s.firstInHoleTime = t, s.firstInHoleLoadFactor = c.loadFactor(t);
      if (!c.transport)  // the transport definition's onset, measured beside the circle's
        PetscCall(PetscPrintf(PETSC_COMM_WORLD,
                              "fdem: a loose fragment (%zu element%s) is inside the hole at t = %.4e s, load factor "
                              "%.4g: the onset by transport (-fdem_produced transport), not removed here\n",
                              elements, elements == 1 ? "" : "s", t, s.firstInHoleLoadFactor));
    }
    if (inHole && c.transport) {
      removed += sys.removeElements(&census.elements[census.start[f]], elements);
      ++s.produced, s.producedElements += elements;
      s.producedElementsMax = std::max(s.producedElementsMax, elements);
      s.producedAreaMax = std::max(s.producedAreaMax, census.area[f]);
      continue;
    }
    ++s.loose, s.looseElements += elements, s.looseArea += census.area[f];
    if (inHole) s.inHoleArea += census.area[f];
    s.speedMax = std::max(s.speedMax, census.speed(f));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode FractureCheck(TS ts, FdemRunContext& c, PetscInt step, double t) {
  PetscFunctionBeginUser;
  fdem::FdemSystem& sys = *c.sys;
  const MechanicsOptions& m = *c.mech;
  const double P = m.problem.confinement, dtCheck = t - c.lastCheckTime;
  c.lastCheckTime = t;
  bool changed = false;
  if (std::isnan(c.firstDamageTime) && sys.jointState().onsets > 0) {
    c.firstDamageTime = t, c.firstDamageLoadFactor = c.loadFactor(t);
    bool inserted = false;
    c.firstDamageRadius = NAN;
    sys.mostDamagedJoint(c.firstDamageRadius, inserted);
    PetscCall(PetscPrintf(PETSC_COMM_WORLD, "fdem: first joint past its peak at t = %.4e s, load factor %.4g, r = %.4g m%s\n",
                          t, c.firstDamageLoadFactor, c.firstDamageRadius,
                          inserted ? " (a joint the zone's growth inserted)" : ""));
  }
  // The zone's growth (zone_growth.hpp), before its edge is looked at: damage there makes the
  // continuum beyond it join.
  if (sys.zoneGrowth().threshold > 0) {
    const std::size_t joined = sys.growZone(c.loadFactor(t));
    if (joined && sys.zoneGrowth().events == 1)
      PetscCall(PetscPrintf(PETSC_COMM_WORLD,
                            "fdem: the fracture zone starts to grow at t = %.4e s, load factor %.4g: %zu continuum "
                            "elements joined (eta >= %g)\n",
                            t, c.loadFactor(t), joined, sys.zoneGrowth().threshold));
  }
  // Damage at the fracture zone's edge: the fixed zone, not the rock, may bound the failure from
  // here on (issue 18). Said once, and kept in summary.json.
  if (std::isnan(c.zoneEdgeTime) && sys.jointState().onsets > c.onsetsAtEdgeLook && !sys.zoneEdgeJoints().empty()) {
    c.onsetsAtEdgeLook = sys.jointState().onsets;  // the edge is looked at again only after a new onset
    double radius = 0;
    bool interface = false;
    if (sys.damagedZoneEdgeJoint(radius, interface) >= 0) {
      c.zoneEdgeTime = t, c.zoneEdgeLoadFactor = c.loadFactor(t), c.zoneEdgeRadius = radius;
      PetscCall(PetscPrintf(PETSC_COMM_WORLD,
                            "fdem: warning: damage reached the fracture zone's edge (%s at r = %.4g m) at t = %.4e s, "
                            "load factor %.4g%s: beyond it the rock cannot break, so the zone may bound the failure "
                            "from here on; a larger -fdem_fracture_radius (or -1, the whole mesh) removes that bound\n",
                            interface ? "an interface joint to the continuum" : "a joint of the zone's last layer",
                            radius, t, c.zoneEdgeLoadFactor,
                            m.problem.confinement > 0
                                ? (" (confinement " + FormatMpa(c.zoneEdgeLoadFactor * m.problem.confinement) + ")").c_str()
                                : ""));
      c.zoneEdgeInterface = interface;
    }
  }
  if (std::isnan(c.firstBreakTime) && sys.fracture().brokenEnds > 0) {
    c.firstBreakTime = t, c.firstBreakLoadFactor = c.loadFactor(t);
    PetscCall(PetscPrintf(PETSC_COMM_WORLD, "fdem: first joint broken at t = %.4e s, load factor %.4g\n", t,
                          c.firstBreakLoadFactor));
  }
  std::size_t removed = 0;
  if (c.removalRadius > 0) removed = sys.removeElementsWithin(0.0, 0.0, c.removalRadius);
  if (sys.fracture().brokenEnds > 0 && c.holeRadius > 0) PetscCall(FragmentCheck(c, t, removed));
  if (removed) {
    c.lastRemoval = t, changed = true;
    if (std::isnan(c.onsetConfinement)) {
      c.onsetConfinement = c.loadFactor(t) * P, c.onsetTime = t, c.onsetLoadFactor = c.loadFactor(t);
      PetscCall(PetscPrintf(PETSC_COMM_WORLD,
                            "fdem: onset of solids production at t = %.4e s, confinement %.4g MPa (load factor %.4g)\n",
                            t, c.onsetConfinement / 1e6, c.onsetLoadFactor));
      if (c.opts->stopAtOnset) {
        c.stoppedAtOnset = true;
        SolidsRow(c, step, t);
        PetscCall(PetscPrintf(PETSC_COMM_WORLD, "fdem: stopping at the onset (-fdem_stop_at_onset)\n"));
        PetscCall(TSSetConvergedReason(ts, TS_CONVERGED_USER));
        PetscFunctionReturn(0);
      }
    }
  }
  const double solids = 100.0 * sys.fracture().removedArea / sys.fracture().intactArea;
  if (!c.collapsed && solids >= c.opts->collapseSolids) c.collapsed = true, c.collapseReason = "solids production";
  if (m.staged() && !c.collapsed && !c.stagesDone) {
    const double hold = StageHoldTime(m, c.transit);
    if (c.rampRate == 0) {  // the first stage: to the first level, or until production starts
      c.rampRate = StageRampRate(m, c.transit);
      c.stageTarget = m.stageFirst > 0 ? m.stageFirst : m.stageMax, c.phaseStart = t;
    }
    // The transport pause: a release (the fragments released so far, produced or loose, grew since
    // the last check, holds included) restarts the clock; the ramp waits while one is loose, for at
    // most a hold time from the latest release.
    const std::size_t released = c.fragments.produced + c.fragments.loose;
    if (released > c.looseSeen) c.looseSince = t;
    c.looseSeen = released;
    if (!c.holding) {
      const double K = sys.kineticEnergy(), W = sys.strainEnergy();
      const bool inTransit = m.stageTransportPause && c.fragments.loose > 0 && t - c.looseSince < hold;
      if ((W == 0 || K <= m.stageKineticRatio * W) && !inTransit)
        c.lambda = std::min(c.stageTarget / P, c.lambda + c.rampRate * dtCheck);
      const bool onsetNow = m.stageFirst == 0 && c.stage == 0 && c.lastRemoval == t;
      if (onsetNow) c.stageTarget = c.lambda * P;  // the lab: ramp until production starts, then hold
      if (onsetNow || c.lambda >= c.stageTarget / P * (1 - 1e-12)) c.holding = true, c.phaseStart = t, changed = true;
    } else if (t - std::max(c.phaseStart, c.lastRemoval) >= hold) {
      if (c.stageTarget >= m.stageMax * (1 - 1e-12)) {
        c.stagesDone = true;
      } else {
        c.stageTarget = std::min(c.stageTarget * (1 + m.stageIncrease), m.stageMax);
        c.holding = false, c.phaseStart = t, ++c.stage, changed = true;
      }
    } else if (t - c.phaseStart > 10 * hold) {
      c.collapsed = true, c.collapseReason = "production does not stop (10 hold times)";
    }
  }
  if (c.collapsed && std::isnan(c.collapseConfinement)) {
    c.collapseConfinement = c.loadFactor(t) * P;
    PetscCall(PetscPrintf(PETSC_COMM_WORLD, "fdem: collapse at t = %.4e s, confinement %.4g MPa (%s; solids %.3g %%)\n", t,
                          c.collapseConfinement / 1e6, c.collapseReason.c_str(), solids));
  }
  if (changed || step % (20 * c.opts->checkEvery) == 0) SolidsRow(c, step, t);
  if (c.collapsed || c.stagesDone) {
    SolidsRow(c, step, t);
    PetscCall(TSSetConvergedReason(ts, TS_CONVERGED_USER));
  }
  PetscFunctionReturn(0);
}

// Every check: the reaction of each driven label, as a compressive stress over its width.
void PlatenRow(FdemRunContext& c, PetscInt step, double t) {
  if (!c.platens || c.platens->empty()) return;
  if (c.peakPlatenStress.empty()) c.peakPlatenStress.assign(c.platens->size(), 0.0);
  if (c.peakPlatenForce.empty()) c.peakPlatenForce.assign(c.platens->size(), 0.0);
  std::string row;
  char buf[256];
  double meanStress = 0, meanForce = 0;
  for (size_t k = 0; k < c.platens->size(); ++k) {
    const FdemPlaten& p = (*c.platens)[k];
    const double reaction = -c.sys->forceOn(p.nodes, p.component);  // what the platen applies [N/m]
    // Compressive positive: the platen pushes against its direction of motion's opposite side.
    const double stress = (p.velocity < 0 ? -reaction : reaction) / p.width;
    c.peakPlatenStress[k] = std::max(c.peakPlatenStress[k], stress);
    c.peakPlatenForce[k] = std::max(c.peakPlatenForce[k], stress * p.width);
    meanStress += stress / c.platens->size(), meanForce += stress * p.width / c.platens->size();
    std::snprintf(buf, sizeof buf, "%.9g,%" PetscInt_FMT ",%s,%.9g,%.9g,%.9g\n", t, step, p.label.c_str(), p.velocity * t,
                  reaction, stress);
    row += buf;
  }
  // The platens' mean at one time: a stress wave (the failure's release) raises one platen while
  // it unloads the other; the mean is the specimen's quasi-static load.
  c.peakMeanPlatenStress = std::max(c.peakMeanPlatenStress, meanStress);
  c.peakMeanPlatenForce = std::max(c.peakMeanPlatenForce, meanForce);
  if (c.series) {
    if (c.series->platensCsv.empty()) c.series->platensCsv = "t_s,step,label,displacement_m,reaction_N_per_m,stress_Pa\n";
    c.series->platensCsv += row;
  }
}

PetscErrorCode PostStepRules(TS ts) {
  FdemRunContext* c;
  PetscInt step;
  PetscReal t;
  PetscFunctionBeginUser;
  PetscCall(TSGetApplicationContext(ts, &c));
  PetscCall(TSGetStepNumber(ts, &step));
  PetscCall(TSGetTime(ts, &t));
  c->steps = step;
  const FdemOptions& o = *c->opts;
  // The platens read the step's forces; a snapshot's balance() overwrites them, so they go first.
  if (step % o.checkEvery == 0) PlatenRow(*c, step, t);
  if (c->series && c->series->every > 0 && step % c->series->every == 0) PetscCall(Snapshot(*c, step, t));
  // A body held by nothing but tractions: say so once it has turned by more than 0.01 rad (ten
  // times the rock's strains at failure), before it turns over.
  if (c->unconstrained && !c->rotationWarned && step % (50 * o.checkEvery) == 0) {
    const double rotation = std::asin(std::clamp(fdem::RigidRotationSine(c->sys->x0().data(), c->sys->x(), c->sys->nodes()), -1.0, 1.0));
    if (std::fabs(rotation) > 1e-2) {
      c->rotationWarned = true;
      PetscCall(PetscPrintf(PETSC_COMM_WORLD,
                            "fdem: warning: the body has turned by %.3g deg at t = %.4e s: nothing holds its rotation "
                            "(no -load_rollers, -load_fix_points or -load_velocity), and under compression a rotation "
                            "grows; constrain it (e.g. rollers on two sides)\n",
                            rotation * 180 / M_PI, (double)t));
    }
  }
  const double now = WallTime();
  const bool monitor = o.monitorSeconds > 0 && now - c->lastMonitor >= o.monitorSeconds;
  if (step % o.checkEvery == 0 && (c->fracture || c->mech->staged())) PetscCall(FractureCheck(ts, *c, step, t));
  if (c->flow) PetscCall(c->flow->afterStep(step));  // the cavity and the cracks, after removal
  const bool check = step % o.checkEvery == 0 && t >= c->mech->scheduleEnd() && !c->mech->staged();
  if (!check && !monitor) PetscFunctionReturn(0);
  // Non-finite values in the viscous path are caught here (the fused step checks every step).
  const double lambda = c->loadFactor(t);
  double residual, external;
  c->sys->balance(lambda, residual, external);
  const double K = c->sys->kineticEnergy(), W = c->sys->strainEnergy();
  PetscCheck(std::isfinite(K) && std::isfinite(residual), PETSC_COMM_SELF, PETSC_ERR_NOT_CONVERGED,
             "FDEM step %" PetscInt_FMT " (t = %g s): the state holds NaN or Inf", step, (double)t);
  c->residualRatio = external > 0 ? residual / external : residual;
  c->kineticRatio = W > 0 ? K / W : (K > 0 ? INFINITY : 0.0);
  if (check && o.stop && c->residualRatio < o.stopResidual && c->kineticRatio < o.stopKineticRatio) {
    c->converged = true;
    PetscCall(TSSetConvergedReason(ts, TS_CONVERGED_USER));
  }
  // Stagnation: at rest (kinetic ratio met) but the out-of-balance force has not dropped by 10 %
  // over the last 200 checks -- the relaxation's floor is above the tolerance. Stop and say so
  // rather than run to the step limit.
  if (check && o.stop && !c->converged) {
    if (c->residualRatio < 0.9 * c->bestResidual) c->bestResidual = c->residualRatio, c->checksSinceBest = 0;
    else if (++c->checksSinceBest >= 200 && c->kineticRatio < o.stopKineticRatio) {
      c->stagnated = true;
      PetscCall(PetscPrintf(PETSC_COMM_WORLD,
                            "fdem: warning: the out-of-balance force stagnates at %.2e, above -fdem_stop_residual %g: "
                            "stopping at step %" PetscInt_FMT "\n",
                            c->residualRatio, o.stopResidual, step));
      PetscCall(TSSetConvergedReason(ts, TS_CONVERGED_USER));
    }
  }
  if (monitor) {
    // ETA: staged loading, the bounds of its rules at the wall time per simulated second so far;
    // else from the decay of the out-of-balance force towards its tolerance (stop rule), or from
    // the time limit.
    std::string eta = "?";
    if (c->mech->staged()) {
      // Event-driven (stages end when production stops): a lower bound from the schedule's rules
      // at the wall time per simulated second measured so far.
      int stagesLeft = 0;
      double least, most;
      StagedTimeLeft(*c, t, least, most, stagesLeft);
      if (o.maxTime > 0) most = std::min(most, o.maxTime - t);
      const double wallPerSecond = (now - c->wallStart) / std::max(static_cast<double>(t) - c->startTime, 1e-300);
      eta = std::to_string(static_cast<long>(wallPerSecond * std::min(least, most) + 0.5)) + ".." +
            std::to_string(static_cast<long>(wallPerSecond * most + 0.5)) + " s";
    } else if (t >= c->mech->scheduleEnd() && o.stop) {
      if (std::isnan(c->firstResidual)) {
        c->firstResidual = c->residualRatio, c->firstResidualWall = now;
      } else if (c->residualRatio < c->firstResidual) {
        const double rate = std::log(c->firstResidual / c->residualRatio) / (now - c->firstResidualWall);
        const double left = std::log(c->residualRatio / o.stopResidual) / rate;
        if (left > 0) eta = std::to_string(static_cast<long>(left + 0.5)) + " s";
      }
    } else if (o.maxTime > 0) {
      eta = std::to_string(static_cast<long>((now - c->wallStart) * (o.maxTime - t) / std::max(t - c->startTime, 1e-300))) + " s";
    }
    char fracture[160] = "";
    if (c->fracture) {
      const fdem::FractureCounters& f = c->sys->fracture();
      std::snprintf(fracture, sizeof fracture, "  broken joints %zu, removed %zu (solids %.3g %%)%s", f.brokenJoints,
                    f.removedElements, 100.0 * f.removedArea / f.intactArea,
                    c->sys->zoneGrowth().threshold > 0
                        ? (", zone " + std::to_string(c->sys->zoneElements()) + " elements").c_str()
                        : "");
    }
    char stage[160] = "";
    if (c->mech->staged()) {
      int stagesLeft = 0;
      double least, most;
      StagedTimeLeft(*c, t, least, most, stagesLeft);
      std::snprintf(stage, sizeof stage, "  stage %d%s, confinement %.4g MPa %s", c->stage + 1,
                    stagesLeft > 0 ? (" of " + std::to_string(c->stage + 1 + stagesLeft)).c_str() : "",
                    lambda * c->mech->problem.confinement / 1e6,
                    c->holding ? "(holding)"
                                : ("(ramping to " +
                                   FormatMpa(c->stageTarget > 0 ? c->stageTarget
                                                                : c->mech->stageFirst > 0 ? c->mech->stageFirst : c->mech->stageMax) +
                                   ")").c_str());
    }
    PetscCall(PetscPrintf(PETSC_COMM_WORLD,
                          "fdem: step %" PetscInt_FMT " t %.4e s load %.3f  E_k %.3e J E_s %.3e J (ratio %.1e)  "
                          "|v|max %.3e m/s  out-of-balance %.2e%s%s  ETA %s\n",
                          step, (double)t, lambda, K, W, c->kineticRatio, c->sys->maxSpeed(), c->residualRatio, stage,
                          fracture, eta.c_str()));
    c->lastMonitor = now;
  }
  PetscFunctionReturn(0);
}

// After every step: the rules (PostStepRules), then the checkpoint when one is due or a signal
// asked for it -- last, so that a restart resumes with every rule of this step applied.
PetscErrorCode PostStep(TS ts) {
  FdemRunContext* c;
  PetscFunctionBeginUser;
  PetscCall(PostStepRules(ts));
  PetscCall(TSGetApplicationContext(ts, &c));
  FdemCheckpoint* ck = c->checkpoint;
  if (!ck) PetscFunctionReturn(0);
  PetscInt step;
  PetscCall(TSGetStepNumber(ts, &step));
  const int signal = gStopSignal;
  const bool due = (ck->every > 0 && step % ck->every == 0) ||
                   (ck->wallSeconds > 0 && WallTime() - c->lastCheckpointWall >= ck->wallSeconds);
  if (due || signal) PetscCall(WriteFdemCheckpoint(ts, *c));
  if (signal) {
    ck->signal = signal;
    PetscReal t;
    PetscCall(TSGetTime(ts, &t));
    PetscCall(PetscPrintf(PETSC_COMM_WORLD,
                          "fdem: %s at step %" PetscInt_FMT " (t = %.4e s): checkpoint written; the run stops here and "
                          "keeps its output (continue it with -restart <its -output_dir>)\n",
                          signal == SIGTERM ? "SIGTERM" : "SIGUSR1", step, (double)t));
    PetscCall(TSSetConvergedReason(ts, TS_CONVERGED_USER));
  }
  PetscFunctionReturn(0);
}

}  // namespace

PetscErrorCode IntegrateFdem(fdem::FdemSystem& sys, const MechanicsOptions& o, const FdemOptions& fo, double dt,
                             FdemTsRun& run, FdemSeries* series, const std::vector<double>* elementPressure,
                             const std::vector<FdemPlaten>* platens, coupling::FlowCoupling* flow, double holeRadius) {
  PetscFunctionBeginUser;
  // A restart (-restart): the system's state first (the TS wraps its array), the rest below.
  FdemCheckpoint* ck = series && !series->checkpoint.path.empty() ? &series->checkpoint : nullptr;
  const std::uint64_t meshFingerprint = MeshFingerprint(sys);
  const bool restart = ck && !ck->payload.empty();
  ArchiveReader restore(restart ? ck->payload.data() : nullptr, restart ? ck->payload.size() : 0);
  PetscInt restartStep = 0;
  double restartTime = 0;
  if (restart) {
    PetscCheck(ck->meshFingerprint == meshFingerprint, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT,
               "-restart %s: the checkpoint belongs to another FDEM mesh than this run builds from the same options "
               "(another gmsh version?)",
               ck->restartDir.c_str());
    // The layout is that of the objects, not of their values: a context not yet set up gives it.
    FdemRunContext probe;
    std::uint64_t layout = 0;
    restore(layout);
    PetscCheck(!restore.failed() && layout == PayloadLayout(sys, probe), PETSC_COMM_SELF, PETSC_ERR_USER_INPUT,
               "-restart %s: the checkpoint was written by a build of breakout whose FDEM state has other members "
               "than this build's (the same version number, other code); continue it with the build that wrote it",
               ck->restartDir.c_str());
    double savedDt = 0;
    restore(restartStep, restartTime, savedDt);
    PetscCheck(!restore.failed() && savedDt == dt, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT,
               "-restart %s: the checkpoint's time step %.17g s differs from this run's %.17g s", ck->restartDir.c_str(),
               savedDt, dt);
    const std::size_t nodes = sys.nodes(), elements = sys.elements();
    restore(sys);
    PetscCheck(!restore.failed() && sys.nodes() == nodes && sys.elements() == elements, PETSC_COMM_SELF,
               PETSC_ERR_FILE_UNEXPECTED, "-restart %s: the checkpoint's state is corrupt", ck->restartDir.c_str());
  }
  // TS on the state vector [x | v] (wraps the system's array, no copy).
  const PetscInt n = static_cast<PetscInt>(2 * sys.nodes());
  Vec U;
  TS ts;
  IS isq, isp;
  PetscCall(VecCreateSeqWithArray(PETSC_COMM_SELF, 1, 2 * n, sys.state(), &U));
  PetscCall(TSCreate(PETSC_COMM_SELF, &ts));
  PetscCall(TSSetOptionsPrefix(ts, "fdem_"));
  FdemRunContext ctx;
  ctx.sys = &sys, ctx.mech = &o, ctx.opts = &fo;
  ctx.dt = dt;
  ctx.series = series;
  ctx.elementPressure = elementPressure;
  ctx.platens = platens;
  ctx.flow = flow;
  ctx.fracture = sys.parameters().jointLaw != "elastic" || fo.removalDiameter > 0 ||
                 fo.produced == FdemOptions::Produced::Transport;  // a definition of produced: solids are counted
  ctx.removalRadius = 0.5 * fo.removalDiameter;
  ctx.holeRadius = holeRadius;
  ctx.transport = fo.produced == FdemOptions::Produced::Transport;
  PetscCheck(!ctx.transport || holeRadius > 0, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT,
             "-fdem_produced transport needs a hole (-mesh_R_w of a scene with one): a fragment is produced once its "
             "area is half inside it");
  PetscCheck(!o.stageTransportPause || holeRadius > 0, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT,
             "-load_stage_transport_pause pauses the staged ramp while a fragment travels to the hole: this scene has no "
             "hole");
  ctx.unconstrained = o.problem.rollers.empty() && o.problem.fixedPoints.empty() && o.problem.velocities.empty();
  {  // the P-wave transit time across the domain: the time scale of the staged loading's rules
    const auto& x0 = sys.x0();
    double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
    for (size_t i = 0; i < x0.size(); ++i) lo[i % 2] = std::min(lo[i % 2], x0[i]), hi[i % 2] = std::max(hi[i % 2], x0[i]);
    const auto& par = sys.parameters();
    ctx.transit = std::hypot(hi[0] - lo[0], hi[1] - lo[1]) / std::sqrt((par.cst.lambda + 2 * par.cst.G) / par.rho);
  }
  if (fo.tsType == "cd") {
    PetscCall(RegisterCentralDifference());
    PetscCall(TSSetType(ts, "breakoutcd"));
    auto* cd = static_cast<TsCentralDifference*>(ts->data);
    cd->step = CdStep;
    cd->ctx = &ctx;
    isq = isp = nullptr;
  } else {
    PetscCall(TSSetType(ts, TSBASICSYMPLECTIC));
    PetscCall(TSBasicSymplecticSetType(ts, TSBASICSYMPLECTICSIEULER));
    PetscCall(ISCreateStride(PETSC_COMM_SELF, n, 0, 1, &isq));
    PetscCall(ISCreateStride(PETSC_COMM_SELF, n, n, 1, &isp));
    PetscCall(TSRHSSplitSetIS(ts, "position", isq));
    PetscCall(TSRHSSplitSetIS(ts, "momentum", isp));
    PetscCall(TSRHSSplitSetRHSFunction(ts, "position", nullptr, PositionRhs, &ctx));
    PetscCall(TSRHSSplitSetRHSFunction(ts, "momentum", nullptr, MomentumRhs, &ctx));
  }
  PetscCall(TSSetApplicationContext(ts, &ctx));
  PetscCall(TSSetSolution(ts, U));
  PetscCall(TSSetTimeStep(ts, dt));
  PetscCall(TSSetMaxSteps(ts, fo.maxSteps));
  PetscCall(TSSetMaxTime(ts, fo.maxTime > 0 ? fo.maxTime : PETSC_MAX_REAL));
  PetscCall(TSSetExactFinalTime(ts, TS_EXACTFINALTIME_STEPOVER));
  PetscCall(TSSetPostStep(ts, PostStep));
  {
    OptionsCapture capture(true);  // the stepper's option names, for the unknown-option check's suggestions
    PetscCall(TSSetFromOptions(ts));
    PetscCall(capture.finish());
  }
  // The stepper has read its options but for those it reads when it runs (-fdem_ts_view); the
  // static FE's (-fdem_initial_state static_fe) may come later.
  PetscCall(CheckOptionsConsumed(PetscObjectComm((PetscObject)ts),
                                 {{"fdem_ts_", false}, {"mech_snes_"}, {"mech_ksp_"}, {"mech_pc_"}, {"mech_mat_"}},
                                 "after the FDEM time stepper read its options"));
  ctx.checkpoint = ck, ctx.meshFingerprint = meshFingerprint;
  if (restart) {
    restore(ctx);
    std::string none[3];
    restore(series ? series->csv : none[0], series ? series->solidsCsv : none[1], series ? series->platensCsv : none[2]);
    PetscCheck(!restore.failed() && restore.left() == 0, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED,
               "-restart %s: the checkpoint's state is corrupt", ck->restartDir.c_str());
    PetscCall(TSSetStepNumber(ts, restartStep));
    PetscCall(TSSetTime(ts, restartTime));
    ck->restartStep = restartStep;
    ctx.startTime = restartTime;
    PetscCall(PetscPrintf(PETSC_COMM_WORLD, "fdem: restarted from %s at step %" PetscInt_FMT ", t = %.6e s\n",
                          ck->restartFile.c_str(), restartStep, restartTime));
  }
  ctx.wallStart = ctx.lastMonitor = ctx.lastCheckpointWall = WallTime();
  PetscCall(Snapshot(ctx, restartStep, restartTime, !restart));  // a restart's first frame: the h5 only
  // SIGTERM and SIGUSR1 (a batch queue's notice) make the run checkpoint and stop with its output.
  struct sigaction onStop = {}, oldTerm = {}, oldUsr1 = {};
  if (ck) {
    gStopSignal = 0;
    onStop.sa_handler = OnStopSignal;
    onStop.sa_flags = SA_RESTART;  // file writes in progress go on
    sigemptyset(&onStop.sa_mask);
    sigaction(SIGTERM, &onStop, &oldTerm);
    sigaction(SIGUSR1, &onStop, &oldUsr1);
    if (oldTerm.sa_handler == SIG_IGN) sigaction(SIGTERM, &oldTerm, nullptr);  // a parent that ignores them meant it
    if (oldUsr1.sa_handler == SIG_IGN) sigaction(SIGUSR1, &oldUsr1, nullptr);
  }
  const PetscErrorCode solved = TSSolve(ts, U);
  if (ck) sigaction(SIGTERM, &oldTerm, nullptr), sigaction(SIGUSR1, &oldUsr1, nullptr);
  PetscCall(solved);
  // The state at the end, for a run to be continued (-checkpoint_every or -checkpoint_wall).
  PetscInt lastStep;
  PetscCall(TSGetStepNumber(ts, &lastStep));
  if (ck && ck->wanted() && ck->lastStep != lastStep) PetscCall(WriteFdemCheckpoint(ts, ctx));
  const double runTime = WallTime() - ctx.wallStart;
  TSConvergedReason reason;
  PetscCall(TSGetStepNumber(ts, &run.steps));
  PetscCall(TSGetSolveTime(ts, &run.time));
  PetscCall(TSGetConvergedReason(ts, &reason));
  run.wall = runTime;
  run.converged = ctx.converged;
  run.stagnated = ctx.stagnated;
  run.reason = TSConvergedReasons[reason];
  run.onsetConfinement = ctx.onsetConfinement, run.onsetTime = ctx.onsetTime;
  run.firstBreakLoadFactor = ctx.firstBreakLoadFactor, run.firstBreakTime = ctx.firstBreakTime;
  run.firstDamageLoadFactor = ctx.firstDamageLoadFactor, run.firstDamageTime = ctx.firstDamageTime;
  run.firstDamageRadius = ctx.firstDamageRadius;
  run.zoneEdgeLoadFactor = ctx.zoneEdgeLoadFactor, run.zoneEdgeTime = ctx.zoneEdgeTime, run.zoneEdgeRadius = ctx.zoneEdgeRadius;
  run.zoneEdgeInterface = ctx.zoneEdgeInterface;
  run.onsetLoadFactor = ctx.onsetLoadFactor;
  run.collapseConfinement = ctx.collapseConfinement, run.collapsed = ctx.collapsed, run.collapseReason = ctx.collapseReason;
  run.stagesDone = ctx.stagesDone, run.stage = ctx.stage, run.stoppedAtOnset = ctx.stoppedAtOnset;
  run.loadFactor = ctx.loadFactor(run.time);
  if (platens)
    for (size_t k = 0; k < platens->size() && k < ctx.peakPlatenStress.size(); ++k)
      run.peakPlatenStress.emplace_back((*platens)[k].label, ctx.peakPlatenStress[k]),
          run.peakPlatenForce.emplace_back((*platens)[k].label, ctx.peakPlatenForce[k]);
  run.peakMeanPlatenStress = ctx.peakMeanPlatenStress, run.peakMeanPlatenForce = ctx.peakMeanPlatenForce;
  run.fragments = ctx.fragments;
  if (ctx.fracture) SolidsRow(ctx, run.steps, run.time);
  PetscCall(Snapshot(ctx, run.steps, run.time));  // the final state
  PetscCall(TSDestroy(&ts));
  PetscCall(VecDestroy(&U));
  PetscCall(ISDestroy(&isq));
  PetscCall(ISDestroy(&isp));

  PetscFunctionReturn(0);
}

// Where the wall broke: the elements with a fully broken joint (or removed), at their reference
// centroids. The azimuth is the axial mean (of 2 theta: a breakout has two opposite lobes, so the
// angle counts mod 180 deg) from +x in (-90, 90]; the spread is the axial circular standard
// deviation, sqrt(-2 ln R)/2 with R the mean resultant length of 2 theta; the depth is the
// largest radius among them minus the hole radius.
struct Breakout {
  std::size_t elements = 0;
  double azimuthDeg = NAN, spreadDeg = NAN, depth = NAN;
};
// The fraction of broken elements (an element with a fully broken joint, or removed) in the ring
// at the hole's wall (fracture-zone elements with a vertex on r = R_w) and in the ring at the
// fracture zone's edge (zone elements with a joint to the continuum). Where the edge's ring breaks
// more than the wall's, the fixed zone, not the rock, shapes the failure (docs/prediction.md).
struct RingFractions {
  double wall = NAN, edge = NAN;
  std::size_t wallElements = 0, edgeElements = 0;
};
RingFractions WallAndZoneEdgeRings(const fdem::FdemSystem& sys, const fdem::FdemMesh& fm, double holeRadius) {
  RingFractions out;
  const std::size_t ne = fm.elements();
  std::vector<std::uint8_t> edge(ne, 0);
  const auto& je = sys.jointElements();  // the zone as it is now (it may have grown)
  for (std::size_t j = 0; 2 * j + 1 < je.size(); ++j) {
    const auto e1 = je[2 * j], e2 = je[2 * j + 1];
    if (sys.inZone(e1) != sys.inZone(e2)) edge[sys.inZone(e1) ? e1 : e2] = 1;
  }
  std::vector<double> damage, broken, mode, removed;
  sys.elementFractureFields(damage, broken, mode, removed);
  std::size_t wallBroken = 0, edgeBroken = 0;
  for (std::size_t e = 0; e < ne; ++e) {
    if (!sys.inZone(e)) continue;
    bool atWall = false;
    for (int k = 0; k < 3; ++k) {
      const std::int32_t n = fm.triangles[3 * e + k];
      atWall |= std::hypot(fm.x0[2 * n], fm.x0[2 * n + 1]) <= holeRadius * (1 + 1e-6);
    }
    const bool isBroken = broken[e] > 0 || removed[e] > 0;
    if (atWall) ++out.wallElements, wallBroken += isBroken;
    if (edge[e]) ++out.edgeElements, edgeBroken += isBroken;
  }
  if (out.wallElements) out.wall = static_cast<double>(wallBroken) / out.wallElements;
  if (out.edgeElements) out.edge = static_cast<double>(edgeBroken) / out.edgeElements;
  return out;
}

Breakout MeasureBreakout(const fdem::FdemSystem& sys, const fdem::FdemMesh& fm, double holeRadius) {
  std::vector<double> damage, broken, mode, removed;
  sys.elementFractureFields(damage, broken, mode, removed);
  Breakout b;
  double c2 = 0, s2 = 0, rMax = 0;
  for (std::size_t e = 0; e < sys.elements(); ++e) {
    if (broken[e] == 0 && removed[e] == 0) continue;
    const std::int32_t* t = &fm.triangles[3 * e];
    const double x = (fm.x0[2 * t[0]] + fm.x0[2 * t[1]] + fm.x0[2 * t[2]]) / 3;
    const double y = (fm.x0[2 * t[0] + 1] + fm.x0[2 * t[1] + 1] + fm.x0[2 * t[2] + 1]) / 3;
    const double th = std::atan2(y, x);
    c2 += std::cos(2 * th), s2 += std::sin(2 * th);
    rMax = std::max(rMax, std::hypot(x, y));
    ++b.elements;
  }
  if (b.elements == 0) return b;
  const double R = std::hypot(c2, s2) / b.elements;
  b.azimuthDeg = 0.5 * std::atan2(s2, c2) * 180 / M_PI;
  b.spreadDeg = R > 0 ? 0.5 * std::sqrt(-2 * std::log(R)) * 180 / M_PI : 90;
  b.depth = rMax - holeRadius;
  return b;
}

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

PetscErrorCode RunFdem(const Mesh& mesh, const MechanicsOptions& o, const FdemOptions& fo, MechanicsResult& r,
                       FdemSeries* series, coupling::FlowCoupling* flow) {
  MPI_Comm comm = PetscObjectComm((PetscObject)mesh.dm);
  PetscFunctionBeginUser;
  const double tSetup = WallTime();
  fdem::FdemMesh fm;
  // A growing zone runs on the whole mesh's topology, the continuum's copies tied (system.hpp).
  PetscCall(fdem::BuildFdemMesh(mesh, fo.fractureRadius, o.problem.labels(), fm, fo.zoneGrowth > 0 && fo.fractureRadius >= 0));
  fdem::FdemParameters par;
  par.cst.G = o.problem.material.G();
  par.cst.lambda = o.problem.material.lambda();
  par.joint = {fo.pn, fo.pt, fo.ft};
  par.rho = o.problem.rho;
  par.damping = fo.damping == "local" ? fdem::Damping::Local : fo.damping == "viscous" ? fdem::Damping::Viscous
                                                                                       : fdem::Damping::None;
  par.localDamping = fo.localDamping;
  par.dampBondedOnly = fo.dampingScope == "bonded";
  par.jointLaw = fo.jointLaw;
  par.fracture.GI = fo.GI, par.fracture.GII = fo.GII, par.fracture.cohesion = fo.cohesion;
  par.fracture.tanPhi = fo.jointFriction;
  par.fracture.softening = fo.softening == "munjiza" ? fdem::FractureMaterial::Softening::Munjiza
                                                     : fdem::FractureMaterial::Softening::Exact;
  par.contact = fo.contact && fo.jointLaw != "elastic";
  // p_c = p_n <a/h> / 6: the hand-over from a joint to contact without a force jump (rules.hpp).
  par.contactParameters.penalty = fo.contactPenalty > 0 ? fo.contactPenalty : fdem::JointMatchedContactPenalty(fm, fo.pn);
  par.contactParameters.friction = fo.contactFriction >= 0 ? fo.contactFriction : fo.jointFriction;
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
  fdem::FdemSystem sys;
  const std::string bad = sys.init(fm, par);
  PetscCheck(bad.empty(), comm, PETSC_ERR_USER_INPUT, "FDEM mesh: %s", bad.c_str());
  sys.setZoneGrowth(fo.zoneGrowth, static_cast<long>(fo.zoneGrowthRelaxSteps));
  sys.trackEnergy(true);
  PetscCall(fdem::ApplyLoads(mesh, fm, o.problem, sys));
  if (o.problem.confinement != 0)  // a piece on the confined outer boundary is rock (fragments.hpp)
    sys.anchorNodes(fm.nodesOf("outer"));
  if (fo.initialState == "static_fe") PetscCall(StartFromStaticFe(mesh, o, fm, sys));
  double perturbation = 0;  // the largest node displacement of an ensemble member [m]
  if (fo.perturbSeed > 0) {
    perturbation = fdem::PerturbNodePositions(sys.x(), sys.nodes(), static_cast<std::uint64_t>(fo.perturbSeed),
                                              fo.perturbSize * mesh.stats.minEdge,  // the mesh's shortest edge
                                              [&](std::size_t dof) { return sys.constrained(dof) || sys.tiedFollower(dof / 2); });
    sys.bookInitialEnergy();  // the perturbation's strain energy (~1e-15 of the loads' work) enters the balance
    PetscCall(PetscPrintf(comm, "fdem: ensemble member %" PetscInt_FMT ": nodes displaced by up to %.3g m (%g of the shortest edge)\n",
                          fo.perturbSeed, perturbation, fo.perturbSize));
  }
  double addedMass = 0;
  if (fo.massScaling > 0) addedMass = fdem::ScaleMassesToTimeStep(sys, fm, fo.pn, fo.pt, fo.massScaling);
  sys.refreshMasses();
  double omega;
  double dtCrit = sys.criticalTimeStep(400, &omega);
  if (par.damping == fdem::Damping::Viscous) {
    sys.setViscousDamping(fo.dampingRatio * 2 * par.cst.G / omega);  // xi = mu_d omega / (2G)
    dtCrit = sys.criticalTimeStep(400, &omega);
  }
  // The contact bound over the elements that may touch (rules.hpp), combined with the elements'.
  const double dtContact = par.contact ? fdem::ContactTimeStepBound(sys, fm) : 0.0;
  dtCrit = fdem::CombinedTimeStep(dtCrit, dtContact);
  double dt = fo.safety * dtCrit;
  if (fo.dt > 0) {
    PetscCheck(fo.dt <= dtCrit || fo.dtOverride, comm, PETSC_ERR_USER_INPUT,
               "-fdem_dt %g s is above the critical time step %g s of this mesh and these penalties (elements and "
               "joints); use at most %g s (safety %g), or -fdem_dt_override to run anyway",
               fo.dt, dtCrit, fo.safety * dtCrit, fo.safety);
    dt = fo.dt;
  }
  char scaling[128] = "";
  if (fo.massScaling > 0)
    std::snprintf(scaling, sizeof scaling, ", mass scaling to dt %g s adds %.3g %% of the mass", fo.massScaling,
                  100 * addedMass);
  const double setupTime = WallTime() - tSetup;
  if (par.contact)
    PetscCall(PetscPrintf(comm, "fdem: joint law %s, contact penalty %g Pa, friction %g (contact alone: dt %.4e s)\n",
                          par.jointLaw.c_str(), par.contactParameters.penalty, par.contactParameters.friction,
                          dtContact));
  PetscCall(PetscPrintf(comm,
                        "fdem: %zu triangles (%zu in the fracture zone), %zu nodes, %zu joints; dt_crit %.4e s "
                        "(omega_max %.4e rad/s), dt %.4e s%s; damping %s%s; TS %s\n",
                        sys.elements(), static_cast<size_t>(std::count(fm.fractureZone.begin(), fm.fractureZone.end(), 1)),
                        sys.nodes(), sys.joints(), dtCrit, omega, dt, fo.dt > dtCrit ? " (ABOVE dt_crit: override)" : "",
                        (fo.damping + (fo.damping == "local" ? " (" + fo.dampingScope + ")" : "")).c_str(), scaling,
                        fo.tsType.c_str()));

  std::vector<double> elementPressure(sys.elements());
  for (size_t e = 0; e < sys.elements(); ++e) elementPressure[e] = CellPressure(mesh, o.problem, e);  // element = cell
  if (series && !series->h5Path.empty())
    PetscCall(series->writer.open(series->h5Path, series->xmfPath, series->h5NameInXmf, fm.x0, fm.triangles));
  std::vector<FdemPlaten> platens;
  for (const auto& v : o.problem.velocities) {
    FdemPlaten p;
    p.label = v.label, p.component = v.component, p.velocity = v.value, p.nodes = fm.nodesOf(v.label);
    double lo = INFINITY, hi = -INFINITY;
    for (std::int32_t n : p.nodes) lo = std::min(lo, fm.x0[2 * n + 1 - v.component]), hi = std::max(hi, fm.x0[2 * n + 1 - v.component]);
    p.width = hi - lo;
    if (p.width > 0) platens.push_back(p);
  }
  if (flow) PetscCall(flow->attach(sys, fm, o.problem, &elementPressure));
  FdemTsRun run;
  PetscCall(IntegrateFdem(sys, o, fo, dt, run, series, &elementPressure, &platens, flow,
                          mesh.geometry.hasHole() ? mesh.geometry.R_w : 0.0));
  if (flow) {
    PetscCall(flow->finish());
    const coupling::CouplingStats& cs = flow->stats();
    PetscCall(PetscPrintf(comm,
                          "coupling: %" PetscInt_FMT " flow re-solves (%" PetscInt_FMT " after cavity growth, %zu cells in "
                          "the cavity), %" PetscInt_FMT " permeability checks; %.3g s in the coupling (%.3g s solving), "
                          "%.3g %% of the run; largest cell k %.4g m^2 (%zu capped); last mass balance %.2e\n",
                          cs.solves, cs.cavityUpdates, cs.cavityCells, cs.checks, cs.seconds, cs.solveSeconds,
                          run.wall > 0 ? 100 * cs.seconds / run.wall : 0.0, cs.kMaxCell, cs.cappedCells, cs.massBalance));
    Json cj;
    cj.set("mode", flow->options().flow)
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
  }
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
  const PetscInt steps = run.steps;
  const double tEnd = run.time, runTime = run.wall;
  double residual, external;
  sys.balance(run.loadFactor, residual, external);
  const double K = sys.kineticEnergy(), W = sys.strainEnergy();
  const PetscInt stepsHere = steps - (series && series->checkpoint.restartStep > 0 ? series->checkpoint.restartStep : 0);
  const double rate = static_cast<double>(stepsHere) * sys.elements() / runTime;  // this run's own steps
  PetscCall(PetscPrintf(comm,
                        "fdem: %s after %" PetscInt_FMT " steps, t = %.4e s, in %.3g s (%.3g triangle-steps/s); "
                        "out-of-balance %.2e, E_k/E_s %.2e\n",
                        run.converged ? "equilibrium" : run.stagnated ? "stagnated" : "stopped", steps, tEnd, runTime,
                        rate, external > 0 ? residual / external : residual, W > 0 ? K / W : 0.0));

  // Results on the DMPlex: vertex displacement (mean over a vertex's nodes), cell stresses.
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
  if (series) PetscCall(series->writer.close());
  r.cellPressure = elementPressure;
  // An elastic reference says nothing about a run that fractures: no errors are reported for it.
  r.reference = par.jointLaw == "elastic" && fo.removalDiameter == 0 ? ReferenceFor(mesh, o) : "";
  if (r.reference == "poro_cylinder") {
    const analytic::PoroCylinder exact = PoroReference(o.problem);
    fdem::FdemErrors(
        sys,
        [&](double x, double y) {
          const double rr = std::hypot(x, y), ur = exact.u_r(rr);
          return std::array<double, 2>{ur * x / rr, ur * y / rr};
        },
        [&](double x, double y) { return exact.effectiveStress(std::hypot(x, y)).tt; }, r.uError, r.hoopError);
  } else if (r.reference == "kirsch") {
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
  if (par.jointLaw != "elastic" || fo.removalDiameter > 0 || fo.produced == FdemOptions::Produced::Transport) {
    const fdem::FractureCounters& f = sys.fracture();
    const double solids = 100.0 * f.removedArea / f.intactArea;
    Json fr;
    fr.set("joint_law", par.jointLaw)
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
        .set("stopped_at_onset", run.stoppedAtOnset);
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
    if (mesh.geometry.R_w > 0 && !IsSolidSpecimen(mesh.geometry.kind)) {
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
    }
    r.json.set("fracture", fr);
    PetscCall(PetscPrintf(comm,
                          "fdem: fracture: %zu joints broken, %zu elements removed, solids %.4g %%; onset %s, collapse "
                          "%s\n",
                          f.brokenJoints, f.removedElements, solids,
                          std::isnan(run.onsetConfinement) ? "none" : (FormatReal(run.onsetConfinement / 1e6) + " MPa").c_str(),
                          std::isnan(run.collapseConfinement) ? "none"
                                                              : (FormatReal(run.collapseConfinement / 1e6) + " MPa").c_str()));
  }
  {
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
  }
  r.json.set("method", "fdem")
      .set("triangles", static_cast<long>(sys.elements()))
      .set("fracture_zone_triangles", static_cast<long>(std::count(fm.fractureZone.begin(), fm.fractureZone.end(), 1)))
      .set("nodes", static_cast<long>(sys.nodes()))
      .set("joints", static_cast<long>(sys.joints()))
      .set("dt_crit_s", dtCrit)
      .set("dt_s", dt)
      .set("omega_max_rad_per_s", omega)
      .set("damping", fo.damping)
      .set("damping_scope", fo.dampingScope)
      .set("initial_state", fo.initialState)
      .set("perturb_seed", static_cast<long>(fo.perturbSeed))
      .set("perturbation_m", perturbation)
      .set("mass_scaling_added_fraction", addedMass)
      .set("ts", fo.tsType)
      .set("steps", static_cast<long>(steps))
      .set("time_s", static_cast<double>(tEnd))
      .set("equilibrium", run.converged)
      .set("stagnated", run.stagnated)
      .set("ts_reason", run.reason)
      .set("out_of_balance", external > 0 ? residual / external : residual)
      .set("kinetic_strain_ratio", W > 0 ? K / W : 0.0)
      .set("setup_s", setupTime)
      .set("run_s", runTime)
      .set("triangle_steps_per_s", rate);
  {  // the state's fingerprint: runs that must agree bit for bit (a restart, a rank count) compare it
    std::uint64_t h = Fnv1a(sys.x(), 4 * sys.nodes() * sizeof(double));
    const fdem::JointState& js = sys.jointState();
    h = Fnv1a(js.damage.data(), js.damage.size() * sizeof(double), h);
    h = Fnv1a(js.broken.data(), js.broken.size(), h);
    char hex[24];
    std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
    r.json.set("state_fingerprint", std::string(hex));
  }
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

}  // namespace breakout
