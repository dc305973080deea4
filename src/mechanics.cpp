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
#include <cstring>
#include <sstream>

#include "breakout/logging.hpp"
#include "physics/fdem/loads.hpp"
#include "physics/fdem/model.hpp"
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
  std::vector<std::string> l = {"well", "outer"};
  for (const auto& r : rollers) l.push_back(r.first);
  for (const auto& v : velocities) l.push_back(v.label);
  return l;
}

PetscErrorCode MechanicsOptionsFromOptions(MPI_Comm comm, const Mesh* mesh, MechanicsOptions& o) {
  const char* kinds[] = {"none", "fe", "fdem"};
  const char* flows[] = {"thiem", "darcy_once"};
  const char* conventions[] = {"total", "effective"};
  const char* outers[] = {"pressure", "kirsch_exact", "far_field"};
  PetscInt kind = static_cast<PetscInt>(o.kind), flow = o.flow == "thiem" ? 0 : 1;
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
  PetscOptionsEnd();
  PetscOptionsBegin(comm, "mech_", "Rock (both mechanics paths)", "breakout");
  PetscCall(PetscOptionsReal("-E", "Young's modulus [Pa]", "", p.material.E, &p.material.E, nullptr));
  PetscCall(PetscOptionsReal("-nu", "Poisson's ratio (plane strain)", "", p.material.nu, &p.material.nu, nullptr));
  PetscCall(PetscOptionsReal("-rho", "Density [kg/m^3]", "", p.rho, &p.rho, nullptr));
  PetscCall(PetscOptionsReal("-alpha", "Biot coefficient", "", p.alpha, &p.alpha, nullptr));
  PetscCall(PetscOptionsInt("-fe_degree", "Degree of the static FE displacement (1 or 2)", "", degree, &degree, nullptr));
  PetscOptionsEnd();
  PetscOptionsBegin(comm, "couple_", "Hydro-mechanical coupling", "breakout");
  PetscCall(PetscOptionsEList("-flow", "Pore pressure of the mechanics: the analytic Thiem field, or one Darcy solve",
                              "", flows, 2, flows[flow], &flow, nullptr));
  PetscOptionsEnd();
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
  PetscOptionsEnd();
  o.kind = static_cast<MechKind>(kind);
  o.feDegree = static_cast<int>(degree);
  o.flow = flows[flow];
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
  if (mesh && o.kind != MechKind::None) {
    for (const auto& l : p.labels()) PetscCall(RequireLabel(*mesh, l, "a mechanical load or constraint"));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode FdemOptionsFromOptions(MPI_Comm comm, const MechanicsOptions&, FdemOptions& o) {
  const char* dampings[] = {"none", "viscous", "local"};
  const char* tsTypes[] = {"cd", "basicsymplectic"};
  PetscInt damping = o.damping == "none" ? 0 : o.damping == "viscous" ? 1 : 2, ts = o.tsType == "cd" ? 0 : 1;
  PetscFunctionBeginUser;
  PetscBool dtOverride = o.dtOverride ? PETSC_TRUE : PETSC_FALSE, stop = o.stop ? PETSC_TRUE : PETSC_FALSE;
  PetscOptionsBegin(comm, "fdem_", "Explicit FDEM", "breakout");
  PetscCall(PetscOptionsReal("-pn", "Joint normal penalty p_n [Pa] (stiffness p_n/h)", "", o.pn, &o.pn, nullptr));
  PetscCall(PetscOptionsReal("-pt", "Joint tangential penalty p_t [Pa]", "", o.pt, &o.pt, nullptr));
  PetscCall(PetscOptionsReal("-ft", "Joint tensile strength f_t [Pa] (pre-peak law)", "", o.ft, &o.ft, nullptr));
  PetscCall(PetscOptionsReal("-fracture_radius",
                             "Cells with centroid within this radius get own nodes and joints (< 0: all, 0: none) [m]", "",
                             o.fractureRadius, &o.fractureRadius, nullptr));
  PetscCall(PetscOptionsEList("-damping", "Damping for quasi-static runs: none, viscous (report, 2 mu_d D) or local "
                              "non-viscous (Cundall)",
                              "", dampings, 3, dampings[damping], &damping, nullptr));
  PetscCall(PetscOptionsReal("-local_damping", "Local damping coefficient (0..1)", "", o.localDamping, &o.localDamping,
                             nullptr));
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
  PetscCall(PetscOptionsReal("-monitor_seconds", "Wall time between monitor lines (0: none)", "", o.monitorSeconds,
                             &o.monitorSeconds, nullptr));
  PetscCall(PetscOptionsReal("-mass_scaling", "Selective mass scaling to this dt [s] (quasi-static only; 0: off)", "",
                             o.massScaling, &o.massScaling, nullptr));
  PetscOptionsEnd();
  o.dtOverride = dtOverride;
  o.stop = stop;
  o.damping = dampings[damping];
  o.tsType = tsTypes[ts];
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
  PetscFunctionReturn(0);
}

std::string ReferenceFor(const Mesh& mesh, const MechanicsOptions& o) {
  const auto& p = o.problem;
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
  fdem::FdemSystem* sys;
  const MechanicsOptions* mech;
  const FdemOptions* opts;
  FdemSeries* series = nullptr;
  const std::vector<double>* elementPressure = nullptr;
  PetscInt lastSnapshot = -1;
  double dt = 0, wallStart = 0, lastMonitor = 0;
  double residualRatio = NAN, kineticRatio = NAN;
  double firstResidual = NAN, firstResidualWall = NAN;
  PetscInt steps = 0;
  bool converged = false, stagnated = false;
  double bestResidual = INFINITY;
  PetscInt checksSinceBest = 0;
};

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
  if (!c.sys->step(ts->time_step, c.mech->loadFactor(ts->ptime), &bad, &nonFinite))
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
  const bool ok = c.sys->acceleration(x, c.sys->v(), c.mech->loadFactor(t), a, &bad);
  PetscCall(VecRestoreArray(Vdot, &a));
  PetscCall(VecRestoreArrayRead(X, &x));
  if (!ok) PetscCall(StepFailure(ts, c, bad, false));
  PetscFunctionReturn(0);
}

// One snapshot of the FDEM state into the series: node displacement and velocity, element
// stresses and pressure; a CSV row of the energies.
PetscErrorCode Snapshot(FdemRunContext& c, PetscInt step, double t) {
  PetscFunctionBeginUser;
  if (!c.series || step == c.lastSnapshot) PetscFunctionReturn(0);
  c.lastSnapshot = step;
  fdem::FdemSystem& sys = *c.sys;  // balance() uses its force scratch
  const double lambda = c.mech->loadFactor(t);
  double residual, external;
  sys.balance(lambda, residual, external);
  char row[256];
  std::snprintf(row, sizeof row, "%" PetscInt_FMT ",%.9g,%.9g,%.9g,%.9g,%.9g\n", step, t, lambda, sys.kineticEnergy(),
                sys.strainEnergy(), external > 0 ? residual / external : residual);
  if (c.series->csv.empty()) c.series->csv = "step,t_s,load,kinetic_J,strain_J,out_of_balance\n";
  c.series->csv += row;
  if (!c.series->writer.isOpen()) PetscFunctionReturn(0);
  const std::size_t n = sys.nodes();
  std::vector<double> u(2 * n), v(sys.v(), sys.v() + 2 * n);
  for (std::size_t i = 0; i < 2 * n; ++i) u[i] = sys.x()[i] - sys.x0()[i];
  std::vector<double> stress;
  fdem::ElementStresses(sys, stress);
  const std::vector<double> zero(sys.elements(), 0.0);
  std::vector<Field> cells = StressFields(stress, c.elementPressure ? *c.elementPressure : zero, c.mech->problem.alpha);
  PetscCall(c.series->writer.write(t, {{"displacement", 2, u}, {"velocity", 2, v}}, cells));
  PetscFunctionReturn(0);
}

PetscErrorCode PostStep(TS ts) {
  FdemRunContext* c;
  PetscInt step;
  PetscReal t;
  PetscFunctionBeginUser;
  PetscCall(TSGetApplicationContext(ts, &c));
  PetscCall(TSGetStepNumber(ts, &step));
  PetscCall(TSGetTime(ts, &t));
  c->steps = step;
  const FdemOptions& o = *c->opts;
  if (c->series && c->series->every > 0 && step % c->series->every == 0) PetscCall(Snapshot(*c, step, t));
  const double now = WallTime();
  const bool monitor = o.monitorSeconds > 0 && now - c->lastMonitor >= o.monitorSeconds;
  const bool check = step % o.checkEvery == 0 && t >= c->mech->scheduleEnd();
  if (!check && !monitor) PetscFunctionReturn(0);
  // Non-finite values in the viscous path are caught here (the fused step checks every step).
  const double lambda = c->mech->loadFactor(t);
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
    // ETA: from the decay of the out-of-balance force towards its tolerance (stop rule), or
    // from the step and time limits.
    std::string eta = "?";
    if (t >= c->mech->scheduleEnd() && o.stop) {
      if (std::isnan(c->firstResidual)) {
        c->firstResidual = c->residualRatio, c->firstResidualWall = now;
      } else if (c->residualRatio < c->firstResidual) {
        const double rate = std::log(c->firstResidual / c->residualRatio) / (now - c->firstResidualWall);
        const double left = std::log(c->residualRatio / o.stopResidual) / rate;
        if (left > 0) eta = std::to_string(static_cast<long>(left + 0.5)) + " s";
      }
    } else if (o.maxTime > 0) {
      eta = std::to_string(static_cast<long>((now - c->wallStart) * (o.maxTime - t) / std::max(t, 1e-300))) + " s";
    }
    PetscCall(PetscPrintf(PETSC_COMM_WORLD,
                          "fdem: step %" PetscInt_FMT " t %.4e s load %.3f  E_k %.3e J E_s %.3e J (ratio %.1e)  "
                          "|v|max %.3e m/s  out-of-balance %.2e  ETA %s\n",
                          step, (double)t, lambda, K, W, c->kineticRatio, c->sys->maxSpeed(), c->residualRatio,
                          eta.c_str()));
    c->lastMonitor = now;
  }
  PetscFunctionReturn(0);
}

// Selective mass scaling: node masses raised where the local stiffness (a Gershgorin bound from
// element and joint stiffness estimates) would need a step below the target.
void ScaleMasses(fdem::FdemSystem& sys, const fdem::FdemMesh& fm, const FdemOptions& o, double targetDt,
                 double& addedMassFraction) {
  const auto& par = sys.parameters();
  const double Mmod = par.cst.lambda + 2 * par.cst.G;
  std::vector<double> k(sys.nodes(), 0.0);
  for (size_t e = 0; e < sys.elements(); ++e) {
    const std::int32_t* t = &fm.triangles[3 * e];
    double perimeter2 = 0;
    for (int i = 0; i < 3; ++i) {
      const double dx = fm.x0[2 * t[(i + 1) % 3]] - fm.x0[2 * t[i]], dy = fm.x0[2 * t[(i + 1) % 3] + 1] - fm.x0[2 * t[i] + 1];
      perimeter2 += dx * dx + dy * dy;
    }
    // Row sum bound of a CST stiffness: M sum|edge|^2 / (4 A) per node, times 2 for the coupling.
    const double ke = Mmod * perimeter2 / (2 * sys.references()[e].area0);
    for (int i = 0; i < 3; ++i) k[t[i]] += ke;
  }
  for (const auto& j : fm.joints) {
    const double L = std::hypot(fm.x0[2 * j.b1] - fm.x0[2 * j.a1], fm.x0[2 * j.b1 + 1] - fm.x0[2 * j.a1 + 1]);
    const double kj = 2 * std::max(o.pn, o.pt) * L / (2 * j.h);
    for (std::int32_t n : {j.a1, j.b1, j.a2, j.b2}) k[n] += kj;
  }
  double added = 0, total = 0;
  auto& m = sys.masses();
  for (size_t n = 0; n < sys.nodes(); ++n) {
    total += m[n];
    const double need = k[n] * targetDt * targetDt / 4;  // omega^2 <= k/m, dt <= 2/omega
    if (need > m[n]) added += need - m[n], m[n] = need;
  }
  addedMassFraction = added / total;
}

}  // namespace

PetscErrorCode IntegrateFdem(fdem::FdemSystem& sys, const MechanicsOptions& o, const FdemOptions& fo, double dt,
                             FdemTsRun& run, FdemSeries* series, const std::vector<double>* elementPressure) {
  PetscFunctionBeginUser;
  // TS on the state vector [x | v] (wraps the system's array, no copy).
  const PetscInt n = static_cast<PetscInt>(2 * sys.nodes());
  Vec U;
  TS ts;
  IS isq, isp;
  PetscCall(VecCreateSeqWithArray(PETSC_COMM_SELF, 1, 2 * n, sys.state(), &U));
  PetscCall(TSCreate(PETSC_COMM_SELF, &ts));
  PetscCall(TSSetOptionsPrefix(ts, "fdem_"));
  FdemRunContext ctx{&sys, &o, &fo};
  ctx.dt = dt;
  ctx.series = series;
  ctx.elementPressure = elementPressure;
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
  PetscCall(TSSetFromOptions(ts));
  ctx.wallStart = ctx.lastMonitor = WallTime();
  PetscCall(Snapshot(ctx, 0, 0.0));
  PetscCall(TSSolve(ts, U));
  const double runTime = WallTime() - ctx.wallStart;
  TSConvergedReason reason;
  PetscCall(TSGetStepNumber(ts, &run.steps));
  PetscCall(TSGetSolveTime(ts, &run.time));
  PetscCall(TSGetConvergedReason(ts, &reason));
  run.wall = runTime;
  run.converged = ctx.converged;
  run.stagnated = ctx.stagnated;
  run.reason = TSConvergedReasons[reason];
  PetscCall(Snapshot(ctx, run.steps, run.time));  // the final state
  PetscCall(TSDestroy(&ts));
  PetscCall(VecDestroy(&U));
  PetscCall(ISDestroy(&isq));
  PetscCall(ISDestroy(&isp));

  PetscFunctionReturn(0);
}

PetscErrorCode RunFdem(const Mesh& mesh, const MechanicsOptions& o, const FdemOptions& fo, MechanicsResult& r,
                       FdemSeries* series) {
  MPI_Comm comm = PetscObjectComm((PetscObject)mesh.dm);
  PetscFunctionBeginUser;
  const double tSetup = WallTime();
  fdem::FdemMesh fm;
  PetscCall(fdem::BuildFdemMesh(mesh, fo.fractureRadius, o.problem.labels(), fm));
  fdem::FdemParameters par;
  par.cst.G = o.problem.material.G();
  par.cst.lambda = o.problem.material.lambda();
  par.joint = {fo.pn, fo.pt, fo.ft};
  par.rho = o.problem.rho;
  par.damping = fo.damping == "local" ? fdem::Damping::Local : fo.damping == "viscous" ? fdem::Damping::Viscous
                                                                                       : fdem::Damping::None;
  par.localDamping = fo.localDamping;
  fdem::FdemSystem sys;
  const std::string bad = sys.init(fm, par);
  PetscCheck(bad.empty(), comm, PETSC_ERR_USER_INPUT, "FDEM mesh: %s", bad.c_str());
  PetscCall(fdem::ApplyLoads(mesh, fm, o.problem, sys));
  double addedMass = 0;
  if (fo.massScaling > 0) ScaleMasses(sys, fm, fo, fo.massScaling, addedMass);
  sys.refreshMasses();
  double omega;
  double dtCrit = sys.criticalTimeStep(400, &omega);
  if (par.damping == fdem::Damping::Viscous) {
    sys.setViscousDamping(fo.dampingRatio * 2 * par.cst.G / omega);  // xi = mu_d omega / (2G)
    dtCrit = sys.criticalTimeStep(400, &omega);
  }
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
  PetscCall(PetscPrintf(comm,
                        "fdem: %zu triangles (%zu in the fracture zone), %zu nodes, %zu joints; dt_crit %.4e s "
                        "(omega_max %.4e rad/s), dt %.4e s%s; damping %s%s; TS %s\n",
                        sys.elements(), static_cast<size_t>(std::count(fm.fractureZone.begin(), fm.fractureZone.end(), 1)),
                        sys.nodes(), sys.joints(), dtCrit, omega, dt, fo.dt > dtCrit ? " (ABOVE dt_crit: override)" : "",
                        fo.damping.c_str(), scaling,
                        fo.tsType.c_str()));

  std::vector<double> elementPressure(sys.elements());
  for (size_t e = 0; e < sys.elements(); ++e) elementPressure[e] = CellPressure(mesh, o.problem, e);  // element = cell
  if (series && !series->h5Path.empty())
    PetscCall(series->writer.open(series->h5Path, series->xmfPath, series->h5NameInXmf, fm.x0, fm.triangles));
  FdemTsRun run;
  PetscCall(IntegrateFdem(sys, o, fo, dt, run, series, &elementPressure));
  const PetscInt steps = run.steps;
  const double tEnd = run.time, runTime = run.wall;
  double residual, external;
  sys.balance(o.loadFactor(tEnd), residual, external);
  const double K = sys.kineticEnergy(), W = sys.strainEnergy();
  const double rate = static_cast<double>(steps) * sys.elements() / runTime;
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
  r.reference = ReferenceFor(mesh, o);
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
  r.json.set("method", "fdem")
      .set("triangles", static_cast<long>(sys.elements()))
      .set("fracture_zone_triangles", static_cast<long>(std::count(fm.fractureZone.begin(), fm.fractureZone.end(), 1)))
      .set("nodes", static_cast<long>(sys.nodes()))
      .set("joints", static_cast<long>(sys.joints()))
      .set("dt_crit_s", dtCrit)
      .set("dt_s", dt)
      .set("omega_max_rad_per_s", omega)
      .set("damping", fo.damping)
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
  PetscFunctionReturn(0);
}

}  // namespace breakout
