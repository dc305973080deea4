// The mechanics options (-mech, -load_*, -fdem_*): each registered once with its default and help
// text (docs/options.md), checked on reading; and which analytic reference a run compares with.
#include <cmath>
#include <sstream>

#include "app/mechanics.hpp"
#include "physics/fdem/joint_law.hpp"

namespace breakout {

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

namespace {

// The option values of the -load_ group as given, before they are parsed and checked.
struct LoadInput {
  PetscInt convention = 1, outer = 0;
  PetscBool conventionSet = PETSC_FALSE, staged = PETSC_FALSE;
  char rollers[PETSC_MAX_PATH_LEN] = "", velocity[PETSC_MAX_PATH_LEN] = "";
  PetscReal fix[64] = {0}, schedule[256] = {0}, ramp = 0;
  PetscInt nFix = 64, nSchedule = 256;
  PetscBool fixSet = PETSC_FALSE, scheduleSet = PETSC_FALSE, rampSet = PETSC_FALSE;
};

// -mech and -quiet, the rock (-mech_), the pore pressure the mechanics takes (-couple_flow).
PetscErrorCode ReadModeRockAndFlow(MPI_Comm comm, MechanicsOptions& o) {
  const char* kinds[] = {"none", "fe", "fdem"};
  const char* flows[] = {"thiem", "darcy_once", "darcy", "darcy_tight"};
  PetscInt kind = static_cast<PetscInt>(o.kind), flow = static_cast<PetscInt>(o.flow);  // flows[] in PoreFlow's order
  PetscBool flowSet = o.flowGiven ? PETSC_TRUE : PETSC_FALSE;
  ElasticityProblem& p = o.problem;
  PetscInt degree = o.feDegree;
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
  o.kind = static_cast<MechKind>(kind);
  o.feDegree = static_cast<int>(degree);
  if (flowSet || o.flowGiven) o.flow = static_cast<coupling::PoreFlow>(flow);
  o.flowGiven = flowSet || o.flowGiven;
  PetscFunctionReturn(0);
}

// The -load_ group: boundary loads, kinematic loads, the schedule, the staged confinement.
PetscErrorCode ReadLoads(MPI_Comm comm, MechanicsOptions& o, LoadInput& in) {
  const char* conventions[] = {"total", "effective"};
  const char* outers[] = {"pressure", "kirsch_exact", "far_field"};
  ElasticityProblem& p = o.problem;
  in.convention = p.convention == analytic::TractionConvention::Total ? 0 : 1;
  in.outer = static_cast<PetscInt>(p.outerLoad);
  in.staged = o.stagedLoading ? PETSC_TRUE : PETSC_FALSE;
  PetscInt& convention = in.convention;
  PetscInt& outer = in.outer;
  PetscBool& conventionSet = in.conventionSet;
  PetscBool& staged = in.staged;
  char* rollers = in.rollers;
  char* velocity = in.velocity;
  PetscReal* fix = in.fix;
  PetscReal* schedule = in.schedule;
  PetscReal& ramp = in.ramp;
  PetscInt &nFix = in.nFix, &nSchedule = in.nSchedule;
  PetscBool &fixSet = in.fixSet, &scheduleSet = in.scheduleSet, &rampSet = in.rampSet;
  PetscFunctionBeginUser;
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
                               rollers, rollers, sizeof in.rollers, nullptr));
  PetscCall(PetscOptionsString("-velocity", "Driven components (FDEM), label:component:value [m/s], e.g. top:y:-0.01",
                               "", velocity, velocity, sizeof in.velocity, nullptr));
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
  o.conventionGiven = conventionSet;
  p.convention = convention == 0 ? analytic::TractionConvention::Total : analytic::TractionConvention::Effective;
  p.outerLoad = static_cast<ElasticityProblem::OuterLoad>(outer);
  o.stagedLoading = staged;
  PetscFunctionReturn(0);
}

// label:component lists, the fixed points and the schedule, from their option strings and arrays.
PetscErrorCode ParseLoads(MPI_Comm comm, MechanicsOptions& o, const LoadInput& in) {
  ElasticityProblem& p = o.problem;
  const char* rollers = in.rollers;
  const char* velocity = in.velocity;
  const PetscReal* fix = in.fix;
  const PetscReal* schedule = in.schedule;
  const PetscInt nFix = in.nFix, nSchedule = in.nSchedule;
  const PetscBool fixSet = in.fixSet, scheduleSet = in.scheduleSet, rampSet = in.rampSet;
  const PetscReal ramp = in.ramp;
  PetscFunctionBeginUser;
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
  PetscFunctionReturn(0);
}

}  // namespace

PetscErrorCode MechanicsOptionsFromOptions(MPI_Comm comm, MechanicsOptions& o) {
  ElasticityProblem& p = o.problem;
  LoadInput in;
  PetscFunctionBeginUser;
  PetscCall(ReadModeRockAndFlow(comm, o));
  PetscCall(ReadLoads(comm, o, in));
  PetscCheck(p.material.E > 0, comm, PETSC_ERR_USER_INPUT, "-mech_E must be > 0, got %g", p.material.E);
  PetscCheck(p.material.nu > -1 && p.material.nu < 0.5, comm, PETSC_ERR_USER_INPUT,
             "-mech_nu must lie in (-1, 0.5), got %g", p.material.nu);
  PetscCheck(p.rho > 0, comm, PETSC_ERR_USER_INPUT, "-mech_rho must be > 0, got %g", p.rho);
  PetscCheck(p.alpha >= 0 && p.alpha <= 1, comm, PETSC_ERR_USER_INPUT, "-mech_alpha must lie in [0, 1], got %g", p.alpha);
  PetscCheck(o.feDegree == 1 || o.feDegree == 2, comm, PETSC_ERR_USER_INPUT, "-mech_fe_degree must be 1 or 2, got %d",
             o.feDegree);
  PetscCall(ParseLoads(comm, o, in));
  const PetscBool scheduleSet = in.scheduleSet, rampSet = in.rampSet;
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
  PetscFunctionReturn(0);
}

PetscErrorCode RequireMechanicsLabels(const Mesh& mesh, const MechanicsOptions& o) {
  PetscFunctionBeginUser;
  if (o.kind != MechKind::None)
    for (const auto& l : o.problem.labels()) PetscCall(RequireLabel(mesh, l, "a mechanical load or constraint"));
  PetscFunctionReturn(0);
}

namespace {

// The -fdem_ options in groups, each a function inside FdemOptionsFromOptions' one
// PetscOptionsBegin block (PETSc's macros reach the block's items through PetscOptionsObject, as
// in its own XXXSetFromOptions_Private functions), in the order -help lists them.

PetscErrorCode ReadJointPenalties(PetscOptionItems* PetscOptionsObject, FdemOptions& o) {
  PetscFunctionBeginUser;
  PetscCall(PetscOptionsReal("-pn", "Joint normal penalty p_n [Pa] (stiffness p_n/h)", "", o.pn, &o.pn, nullptr));
  PetscCall(PetscOptionsReal("-pt", "Joint tangential penalty p_t [Pa]", "", o.pt, &o.pt, nullptr));
  PetscCall(PetscOptionsReal("-ft", "Joint tensile strength f_t [Pa] (pre-peak law)", "", o.ft, &o.ft, nullptr));
  PetscFunctionReturn(0);
}

PetscErrorCode ReadFractureZone(PetscOptionItems* PetscOptionsObject, FdemOptions& o) {
  PetscFunctionBeginUser;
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
  PetscFunctionReturn(0);
}

PetscErrorCode ReadDampingAndStep(PetscOptionItems* PetscOptionsObject, FdemOptions& o) {
  const char* dampings[] = {"none", "viscous", "local"};
  const char* tsTypes[] = {"cd", "basicsymplectic"};
  const char* scopes[] = {"all", "bonded"};
  PetscInt scope = o.dampBondedOnly ? 1 : 0;
  PetscInt damping = static_cast<PetscInt>(o.damping), ts = static_cast<PetscInt>(o.ts);
  PetscBool dtOverride = o.dtOverride ? PETSC_TRUE : PETSC_FALSE;
  PetscFunctionBeginUser;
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
  o.dtOverride = dtOverride;
  o.damping = static_cast<fdem::Damping>(damping);
  o.dampBondedOnly = scope == 1;
  o.ts = static_cast<FdemOptions::Ts>(ts);
  PetscFunctionReturn(0);
}

PetscErrorCode ReadStopAndStart(PetscOptionItems* PetscOptionsObject, FdemOptions& o) {
  const char* initialStates[] = {"rest", "static_fe"};
  PetscInt initial = static_cast<PetscInt>(o.initialState);  // the names in the enum's order
  PetscBool stop = o.stop ? PETSC_TRUE : PETSC_FALSE;
  PetscFunctionBeginUser;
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
  o.stop = stop;
  o.initialState = static_cast<FdemOptions::InitialState>(initial);
  PetscFunctionReturn(0);
}

// The joint law by its registered name, and every registered law's own options (each law names
// them, physics/fdem/laws/): all are read, so -help lists them and a bad value is refused whatever
// the law; the run takes its law's, and an option set for another law is said to do nothing.
std::string JointLawHelp() {
  std::string lawHelp = "Joint law, by its registered name (", what;
  for (const auto& l : fdem::JointLawRegistry()) {
    lawHelp += (lawHelp.back() == '(' ? "" : ", ") + l.name;
    what += (what.empty() ? "" : "; ") + l.help;
  }
  return lawHelp + "): " + what;
}

// A law's options as PETSc options in the current PetscOptionsBegin block (prefix fdem_).
class PetscParameterReader : public fdem::ParameterVisitor {
 public:
  explicit PetscParameterReader(PetscOptionItems* items) : PetscOptionsObject(items) {}
  void real(const char* option, const char* help, double& value) override {
    PetscBool set = PETSC_FALSE;
    if (!err) err = PetscOptionsReal(option, help, "", value, &value, &set);
    if (set) setOptions.push_back(option);
  }
  void choice(const char* option, const char* help, const char* const* names, int count, int& value) override {
    PetscInt v = value;
    PetscBool set = PETSC_FALSE;
    if (!err) err = PetscOptionsEList(option, help, "", names, count, names[value], &v, &set);
    value = static_cast<int>(v);
    if (set) setOptions.push_back(option);
  }
  PetscOptionItems* PetscOptionsObject;  // (the name the PetscOptions* macros expect)
  PetscErrorCode err = 0;
  std::vector<std::string> setOptions;  // the options the database gave
};

PetscErrorCode ReadJointLaw(PetscOptionItems* PetscOptionsObject, FdemOptions& o) {
  char law[64];
  std::snprintf(law, sizeof law, "%s", o.jointLaw.name.c_str());
  const std::string lawHelp = JointLawHelp();
  PetscFunctionBeginUser;
  PetscCall(PetscOptionsString("-joint_law", lawHelp.c_str(), "", law, law, sizeof law, nullptr));
  o.jointLaw.name = law;
  o.jointLaw.parameters = nullptr;
  MPI_Comm comm = PetscOptionsObject->comm;
  for (const auto& entry : fdem::JointLawRegistry()) {
    std::shared_ptr<void> parameters = entry.defaults();
    PetscParameterReader reader(PetscOptionsObject);
    entry.visit(parameters.get(), reader);
    PetscCall(reader.err);
    const std::string bad = entry.check(parameters.get());
    PetscCheck(bad.empty(), comm, PETSC_ERR_USER_INPUT, "%s", bad.c_str());
    if (entry.name == o.jointLaw.name) {
      o.jointLaw.parameters = parameters, o.jointLaw.parametersType = entry.parametersType;
    } else {
      for (const auto& opt : reader.setOptions)
        PetscCall(PetscPrintf(comm, "fdem: warning: -fdem_%s is an option of the joint law %s; this run's "
                                    "-fdem_joint_law is %s, on which it has no effect\n",
                              opt.c_str() + 1, entry.name.c_str(), o.jointLaw.name.c_str()));
    }
  }
  PetscFunctionReturn(0);
}

// Contact, what counts as produced, the ensemble's perturbation, the speed log. producedSet: the
// run named -fdem_produced.
PetscErrorCode ReadContactAndProduction(PetscOptionItems* PetscOptionsObject, FdemOptions& o, PetscBool& producedSet) {
  PetscBool contact = o.contact ? PETSC_TRUE : PETSC_FALSE, stopAtOnset = o.stopAtOnset ? PETSC_TRUE : PETSC_FALSE;
  PetscBool speedLog = o.speedLog ? PETSC_TRUE : PETSC_FALSE;
  static const char* producedNames[] = {"circle", "transport"};
  PetscInt produced = o.produced == FdemOptions::Produced::Transport ? 1 : 0;
  PetscFunctionBeginUser;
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
  PetscCall(PetscOptionsReal("-stop_at_solids",
                             "End the run once the solids produced reach this share of the sample [%] (0: never): the "
                             "onset read at a produced mass rather than at the first fragment, whose size follows the "
                             "element's (summary: stop_solids_confinement_Pa)",
                             "", o.stopAtSolids, &o.stopAtSolids, nullptr));
  PetscCall(PetscOptionsInt("-perturb_seed",
                            "Ensemble member: > 0 displaces every free node at t = 0 by a random vector from this seed, "
                            "at most -fdem_perturb_size (0: the unperturbed run)",
                            "", o.perturbSeed, &o.perturbSeed, nullptr));
  PetscCall(PetscOptionsReal("-perturb_size", "Ensemble member: the largest displacement at t = 0, as a fraction of the "
                             "shortest element edge", "", o.perturbSize, &o.perturbSize, nullptr));
  PetscCall(PetscOptionsBool("-speed_log",
                             "Write speed.csv beside solids.csv: at each of its rows the wall time since the integration "
                             "started, the broken joints and the contact's pairs, touching pairs and searches (the "
                             "throughput per phase of a scene: bench/scene_bench.py)",
                             "", speedLog, &speedLog, nullptr));
  o.contact = contact;
  o.stopAtOnset = stopAtOnset;
  o.speedLog = speedLog;
  o.produced = produced == 1 ? FdemOptions::Produced::Transport : FdemOptions::Produced::Circle;
  PetscFunctionReturn(0);
}

// The values and their combinations, each message naming the option and its value.
PetscErrorCode CheckFdemOptions(MPI_Comm comm, const MechanicsOptions& mech, const FdemOptions& o, bool producedSet) {
  const char* tsTypes[] = {"cd", "basicsymplectic"};
  PetscFunctionBeginUser;
  PetscCheck(fdem::FindJointLaw(o.jointLaw.name), comm, PETSC_ERR_USER_INPUT,
             "-fdem_joint_law %s is not a registered law (%s)", o.jointLaw.name.c_str(), JointLawHelp().c_str());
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
  PetscCheck(o.stopAtSolids >= 0 && o.stopAtSolids <= 100, comm, PETSC_ERR_USER_INPUT,
             "-fdem_stop_at_solids must lie in [0, 100] (a share of the sample [%%]; 0: never), got %g", o.stopAtSolids);
  PetscCheck(o.stopAtSolids == 0 || o.removalDiameter > 0 || o.produced == FdemOptions::Produced::Transport, comm,
             PETSC_ERR_USER_INPUT,
             "-fdem_stop_at_solids %g needs a definition of produced: -fdem_removal_diameter is %g and -fdem_produced is "
             "circle (set the circle's diameter, or -fdem_produced transport)",
             o.stopAtSolids, o.removalDiameter);
  PetscCheck(o.zoneGrowth >= 0 && o.zoneGrowth < 1, comm, PETSC_ERR_USER_INPUT,
             "-fdem_zone_growth must lie in [0, 1) (a fraction of the failure envelope; 0: a fixed zone), got %g",
             o.zoneGrowth);
  PetscCheck(o.zoneGrowth == 0 || !fdem::JointLawBreaks(o.jointLaw.name) || fdem::FindJointLaw(o.jointLaw.name)->strength,
             comm, PETSC_ERR_USER_INPUT,
             "-fdem_zone_growth %g needs a joint law with a strength to approach; -fdem_joint_law %s has none",
             o.zoneGrowth, o.jointLaw.name.c_str());
  PetscCheck(o.zoneGrowth == 0 || fdem::JointLawBreaks(o.jointLaw.name), comm, PETSC_ERR_USER_INPUT,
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
  PetscCheck(o.zoneGrowth == 0 || o.ts == FdemOptions::Ts::CentralDifference, comm, PETSC_ERR_USER_INPUT,
             "-fdem_zone_growth %g runs with breakout's own time stepper (-fdem_ts cd): the tied copies and the "
             "joints' relaxation are kept by its fused step, not by -fdem_ts %s",
             o.zoneGrowth, tsTypes[static_cast<int>(o.ts)]);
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
  PetscCheck(!o.speedLog || CountsFracture(o), comm, PETSC_ERR_USER_INPUT,
             "-fdem_speed_log writes a row per row of solids.csv, which only a run that counts fracture writes (a "
             "breaking -fdem_joint_law, not %s, or a definition of produced)",
             o.jointLaw.name.c_str());
  PetscFunctionReturn(0);
}

}  // namespace

PetscErrorCode FdemOptionsFromOptions(MPI_Comm comm, const MechanicsOptions& mech, FdemOptions& o) {
  PetscBool producedSet = PETSC_FALSE;
  PetscFunctionBeginUser;
  PetscOptionsBegin(comm, "fdem_", "Explicit FDEM", "breakout");
  PetscCall(ReadJointPenalties(PetscOptionsObject, o));
  PetscCall(ReadFractureZone(PetscOptionsObject, o));
  PetscCall(ReadDampingAndStep(PetscOptionsObject, o));
  PetscCall(ReadStopAndStart(PetscOptionsObject, o));
  PetscCall(ReadJointLaw(PetscOptionsObject, o));
  PetscCall(ReadContactAndProduction(PetscOptionsObject, o, producedSet));
  PetscOptionsEnd();
  if (mech.quiet) o.monitorSeconds = 0;
  PetscCall(CheckFdemOptions(comm, mech, o, producedSet));
  PetscFunctionReturn(0);
}

bool CountsFracture(const FdemOptions& fo) {
  return fdem::JointLawBreaks(fo.jointLaw.name) || fo.removalDiameter > 0 || fo.produced == FdemOptions::Produced::Transport;
}

Reference ReferenceFor(const Mesh& mesh, const MechanicsOptions& o) {
  const auto& p = o.problem;
  // The references are for a circular hole of radius R_w centred at the origin: a user's mesh is
  // compared with them only if its 'well' is that circle (to 1e-3 of R_w, on its vertices).
  if (mesh.geometry.kind == SceneKind::File) {
    double rMin = 1, rMax = 0;
    const double R = mesh.geometry.R_w;
    if (LabelVertexRadii(mesh, "well", rMin, rMax) || rMin > rMax || std::fabs(rMin - R) > 1e-3 * R ||
        std::fabs(rMax - R) > 1e-3 * R)
      return Reference::None;
  }
  if (p.outerLoad != ElasticityProblem::OuterLoad::Pressure) return Reference::Kirsch;
  if (mesh.geometry.circularOuter() && p.velocities.empty() && p.fixedPoints.empty()) return Reference::PoroCylinder;
  return Reference::None;
}

}  // namespace breakout
