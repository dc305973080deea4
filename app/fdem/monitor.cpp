// The FDEM run's progress line (-fdem_monitor_seconds; docs/fdem.md "What a run writes"): the
// step, time and load, the energies, the largest speed, the out-of-balance force, the stage and
// the fracture, and the ETA. Called by the post-step rules (integrate.cpp).
#include <petscsys.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "app/fdem/procedures.hpp"
#include "app/fdem/run_context.hpp"
#include "app/mechanics.hpp"
#include "physics/fdem/system.hpp"

namespace breakout {

// The progress line (-fdem_monitor_seconds): the step, time and load, the energies, the largest
// speed, the out-of-balance force, the stage and the fracture, and the ETA.
PetscErrorCode Monitor(FdemRunContext& c, PetscInt step, double t, double now, double lambda, double K, double W) {
  const FdemOptions& o = *c.opts;
  PetscFunctionBeginUser;
  // ETA: staged loading, the bounds of its rules at the wall time per simulated second so far;
  // else from the decay of the out-of-balance force towards its tolerance (stop rule), or from
  // the time limit.
  std::string eta = "?";
  if (c.mech->staged()) {
    // Event-driven (stages end when production stops): a lower bound from the schedule's rules
    // at the wall time per simulated second measured so far.
    int stagesLeft = 0;
    double least, most;
    c.staged.timeLeft(t, c.collapsed, least, most, stagesLeft);
    if (o.maxTime > 0) most = std::min(most, o.maxTime - t);
    const double wallPerSecond = (now - c.wallStart) / std::max(static_cast<double>(t) - c.startTime, 1e-300);
    eta = std::to_string(static_cast<long>(wallPerSecond * std::min(least, most) + 0.5)) + ".." +
          std::to_string(static_cast<long>(wallPerSecond * most + 0.5)) + " s";
  } else if (t >= c.mech->scheduleEnd() && o.stop) {
    if (std::isnan(c.firstResidual)) {
      c.firstResidual = c.residualRatio, c.firstResidualWall = now;
    } else if (c.residualRatio < c.firstResidual) {
      const double rate = std::log(c.firstResidual / c.residualRatio) / (now - c.firstResidualWall);
      const double left = std::log(c.residualRatio / o.stopResidual) / rate;
      if (left > 0) eta = std::to_string(static_cast<long>(left + 0.5)) + " s";
    }
  } else if (o.maxTime > 0) {
    eta = std::to_string(static_cast<long>((now - c.wallStart) * (o.maxTime - t) / std::max(t - c.startTime, 1e-300))) + " s";
  }
  char fracture[160] = "";
  if (c.fracture) {
    const fdem::FractureCounters& f = c.sys->fracture();
    std::snprintf(fracture, sizeof fracture, "  broken joints %zu, removed %zu (solids %.3g %%)%s", f.brokenJoints,
                  f.removedElements, 100.0 * f.removedArea / f.intactArea,
                  c.sys->zoneGrowth().threshold > 0
                      ? (", zone " + std::to_string(c.sys->zoneElements()) + " elements").c_str()
                      : "");
  }
  char stage[160] = "";
  if (c.mech->staged()) {
    int stagesLeft = 0;
    double least, most;
    c.staged.timeLeft(t, c.collapsed, least, most, stagesLeft);
    std::snprintf(stage, sizeof stage, "  stage %d%s, confinement %.4g MPa %s", c.staged.stage + 1,
                  stagesLeft > 0 ? (" of " + std::to_string(c.staged.stage + 1 + stagesLeft)).c_str() : "",
                  lambda * c.mech->problem.confinement / 1e6,
                  c.staged.holding ? "(holding)"
                              : ("(ramping to " +
                                 FormatMpa(c.staged.target > 0 ? c.staged.target
                                                              : c.mech->stageFirst > 0 ? c.mech->stageFirst : c.mech->stageMax) +
                                 ")").c_str());
  }
  PetscCall(PetscPrintf(PETSC_COMM_WORLD,
                        "fdem: step %" PetscInt_FMT " t %.4e s load %.3f  E_k %.3e J E_s %.3e J (ratio %.1e)  "
                        "|v|max %.3e m/s  out-of-balance %.2e%s%s  ETA %s\n",
                        step, (double)t, lambda, K, W, c.kineticRatio, c.sys->maxSpeed(), c.residualRatio, stage,
                        fracture, eta.c_str()));
  c.lastMonitor = now;
  PetscFunctionReturn(0);
}

}  // namespace breakout
