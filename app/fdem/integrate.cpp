// The FDEM's time integration through PETSc TS (IntegrateFdem): the state [x | v] wrapped in a
// Vec, stepped by the TS type "breakoutcd" (central_difference.hpp) or TSBASICSYMPLECTIC, and a
// post-step hook that applies the run's rules after every step -- the failure's milestones,
// removal, the staged confinement and the platens (procedures.hpp), the two-way coupling, the stop
// rule, the monitor -- and then writes a checkpoint when one is due (docs/checkpoint.md).
//   * "cd": breakout's own TS type, one fused loop per step over the contiguous state (forces,
//     damping, update) -- the default, see docs/fdem.md for the measurement; or
//   * "basicsymplectic": PETSc's TSBASICSYMPLECTIC type "1" (symplectic Euler = central
//     differences) with the position/momentum split, each half a separate right-hand side.
// Both give the same steps.
#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstring>

#include "app/fdem/central_difference.hpp"
#include "app/fdem/procedures.hpp"
#include "app/fdem/run_context.hpp"
#include "app/mechanics.hpp"
#include "breakout/archive.hpp"
#include "breakout/checkpoint.hpp"
#include "breakout/options_check.hpp"
#include "physics/coupling/flow_coupling.hpp"
#include "physics/fdem/loads.hpp"
#include "physics/fdem/rigid_motion.hpp"
#include "physics/fdem/system.hpp"

namespace breakout {

namespace {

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
  PetscReal t, dt;
  PetscFunctionBeginUser;
  PetscCall(TSGetTime(ts, &t));
  PetscCall(TSGetTimeStep(ts, &dt));
  std::size_t bad = 0;
  bool nonFinite = false;
  c.sys->setTime(t);
  if (!c.sys->step(dt, c.loadFactor(t), &bad, &nonFinite)) PetscCall(StepFailure(ts, c, bad, nonFinite));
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




// A row of solids.csv at this step (one per step).
void SolidsRow(FdemRunContext& c, PetscInt step, double t) {
  if (!c.series || step == c.lastSolidsRow) return;
  c.lastSolidsRow = step;
  AppendSolidsRow(c.series->solidsCsv, *c.sys, c.fragments, t, c.loadFactor(t) * c.mech->problem.confinement, step,
                  c.staged.stage);
  if (c.opts->speedLog) AppendSpeedRow(c.series->speedCsv, *c.sys, step, t, WallTime() - c.wallStart);
}

// Every check: the failure's milestones (first joint past its peak, the zone's growth, damage at
// its edge, first broken joint), removal (the report's circle, 5.2.4, or transport), the onset and
// collapse, and the staged confinement (procedures.hpp).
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
  if (sys.fracture().brokenEnds > 0 && c.holeRadius > 0) PetscCall(CensusFragments(sys, c.census, c.fragments, t, c.loadFactor(t), c.holeRadius, c.transport, removed));
  if (removed) {
    c.staged.lastRemoval = t, changed = true;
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
  if (m.staged() && !c.collapsed && !c.staged.done) {
    const bool ramping = c.staged.ramping();  // the energies are read while ramping only
    const double K = ramping ? sys.kineticEnergy() : 0, W = ramping ? sys.strainEnergy() : 0;
    bool collapse = false;
    changed |= c.staged.check(t, dtCheck, c.fragments.produced + c.fragments.loose, c.fragments.loose, K, W, collapse);
    if (collapse) c.collapsed = true, c.collapseReason = "production does not stop (10 hold times)";
  }
  if (c.collapsed && std::isnan(c.collapseConfinement)) {
    c.collapseConfinement = c.loadFactor(t) * P;
    PetscCall(PetscPrintf(PETSC_COMM_WORLD, "fdem: collapse at t = %.4e s, confinement %.4g MPa (%s; solids %.3g %%)\n", t,
                          c.collapseConfinement / 1e6, c.collapseReason.c_str(), solids));
  }
  // After the stage's check, so that the confinement is the one solids.csv gives on this row.
  if (!c.collapsed && c.opts->stopAtSolids > 0 && solids >= c.opts->stopAtSolids) {
    c.stoppedAtSolids = true, c.stopSolidsConfinement = c.loadFactor(t) * P;
    SolidsRow(c, step, t);
    PetscCall(PetscPrintf(PETSC_COMM_WORLD,
                          "fdem: solids %.4g %% reached -fdem_stop_at_solids %g at confinement %.4g MPa: stopping\n",
                          solids, c.opts->stopAtSolids, c.stopSolidsConfinement / 1e6));
    PetscCall(TSSetConvergedReason(ts, TS_CONVERGED_USER));
    PetscFunctionReturn(0);
  }
  if (changed || step % (20 * c.opts->checkEvery) == 0) SolidsRow(c, step, t);
  if (c.collapsed || c.staged.done) {
    SolidsRow(c, step, t);
    PetscCall(TSSetConvergedReason(ts, TS_CONVERGED_USER));
  }
  PetscFunctionReturn(0);
}


// A body held by nothing but tractions: say so once it has turned by more than 0.01 rad (ten
// times the rock's strains at failure), before it turns over.
PetscErrorCode WarnOfRotation(FdemRunContext& c, PetscInt step, double t) {
  PetscFunctionBeginUser;
  if (c.unconstrained && !c.rotationWarned && step % (50 * c.opts->checkEvery) == 0) {
    const double rotation = std::asin(std::clamp(fdem::RigidRotationSine(c.sys->x0().data(), c.sys->x(), c.sys->nodes()), -1.0, 1.0));
    if (std::fabs(rotation) > 1e-2) {
      c.rotationWarned = true;
      PetscCall(PetscPrintf(PETSC_COMM_WORLD,
                            "fdem: warning: the body has turned by %.3g deg at t = %.4e s: nothing holds its rotation "
                            "(no -load_rollers, -load_fix_points or -load_velocity), and under compression a rotation "
                            "grows; constrain it (e.g. rollers on two sides)\n",
                            rotation * 180 / M_PI, (double)t));
    }
  }
  PetscFunctionReturn(0);
}

// After every step: the platens, the time series, the rotation warning, the fracture check
// (every -fdem_check_every steps), the two-way coupling, the stop rule and the monitor.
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
  if (step % o.checkEvery == 0) c->platens.measure(c->sys->lastForces(), step, t, c->series ? &c->series->platensCsv : nullptr);
  if (c->series && c->series->every > 0 && step % c->series->every == 0) PetscCall(Snapshot(*c, step, t));
  PetscCall(WarnOfRotation(*c, step, t));
  const double now = WallTime();
  const bool monitor = o.monitorSeconds > 0 && now - c->lastMonitor >= o.monitorSeconds;
  if (step % o.checkEvery == 0 && (c->fracture || c->mech->staged())) PetscCall(FractureCheck(ts, *c, step, t));
  if (c->flow) PetscCall(c->flow->afterStep(step));  // the cavity and the cracks, after removal
  // The stop rule's check (the out-of-balance force and E_k/E_s: a force evaluation and the
  // energies) only where a stop rule reads it; with -fdem_stop false only the monitor does, and
  // the check's due steps keep only the test for non-finite values, on E_k (a non-finite position
  // makes the next step's velocities so).
  const bool due = step % o.checkEvery == 0 && t >= c->mech->scheduleEnd() && !c->mech->staged();
  const bool check = o.stop && due;
  if (due && !check && !monitor)
    PetscCheck(std::isfinite(c->sys->kineticEnergy()), PETSC_COMM_SELF, PETSC_ERR_NOT_CONVERGED,
               "FDEM step %" PetscInt_FMT " (t = %g s): the state holds NaN or Inf", step, (double)t);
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
  if (monitor) PetscCall(Monitor(*c, step, t, now, lambda, K, W));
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

// The run's context: the system, options and procedures the post-step rules use, what counts as
// produced, and the P-wave transit time across the domain, the staged loading's time scale.
PetscErrorCode SetUpContext(fdem::FdemSystem& sys, const MechanicsOptions& o, const FdemOptions& fo, double dt,
                            FdemSeries* series, const std::vector<double>* elementPressure,
                            const std::vector<FdemPlaten>* platens, coupling::FlowCoupling* flow, double holeRadius,
                            FdemRunContext& ctx) {
  PetscFunctionBeginUser;
  ctx.sys = &sys, ctx.mech = &o, ctx.opts = &fo;
  ctx.dt = dt;
  ctx.series = series;
  ctx.elementPressure = elementPressure;
  ctx.platens.platens = platens;
  ctx.flow = flow;
  ctx.fracture = CountsFracture(fo);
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
  if (o.staged()) ctx.staged.rules = StagedLoadingRules::From(o, ctx.transit);
  PetscFunctionReturn(0);
}

// The TS on the state vector U = [x | v]: "breakoutcd" (one fused step) or TSBASICSYMPLECTIC with
// the position/momentum split; the step, limits and the post-step hook; then its options
// (-fdem_ts_*), which must all have been read.
PetscErrorCode SetUpTs(TS ts, Vec U, const FdemOptions& fo, double dt, FdemRunContext& ctx, IS& isq, IS& isp) {
  const PetscInt n = static_cast<PetscInt>(2 * ctx.sys->nodes());
  PetscFunctionBeginUser;
  if (fo.ts == FdemOptions::Ts::CentralDifference) {
    PetscCall(TSSetCentralDifference(ts, CdStep, &ctx));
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
  PetscFunctionReturn(0);
}

// What the run reports (FdemTsRun) from its context at the end.
PetscErrorCode RunOutcome(TS ts, const FdemRunContext& ctx, const std::vector<FdemPlaten>* platens, double runTime,
                          FdemTsRun& run) {
  PetscFunctionBeginUser;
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
  run.stagesDone = ctx.staged.done, run.stage = ctx.staged.stage, run.stoppedAtOnset = ctx.stoppedAtOnset;
  run.stoppedAtSolids = ctx.stoppedAtSolids, run.stopSolidsConfinement = ctx.stopSolidsConfinement;
  run.loadFactor = ctx.loadFactor(run.time);
  if (platens)
    for (size_t k = 0; k < platens->size() && k < ctx.platens.peakStress.size(); ++k)
      run.peakPlatenStress.emplace_back((*platens)[k].label, ctx.platens.peakStress[k]),
          run.peakPlatenForce.emplace_back((*platens)[k].label, ctx.platens.peakForce[k]);
  run.peakMeanPlatenStress = ctx.platens.peakMeanStress, run.peakMeanPlatenForce = ctx.platens.peakMeanForce;
  run.fragments = ctx.fragments;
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
  PetscCall(SetUpContext(sys, o, fo, dt, series, elementPressure, platens, flow, holeRadius, ctx));
  PetscCall(SetUpTs(ts, U, fo, dt, ctx, isq, isp));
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
  PetscCall(RunOutcome(ts, ctx, platens, runTime, run));
  if (ctx.fracture) SolidsRow(ctx, run.steps, run.time);
  PetscCall(Snapshot(ctx, run.steps, run.time));  // the final state
  PetscCall(TSDestroy(&ts));
  PetscCall(VecDestroy(&U));
  PetscCall(ISDestroy(&isq));
  PetscCall(ISDestroy(&isp));

  PetscFunctionReturn(0);
}

}  // namespace breakout
