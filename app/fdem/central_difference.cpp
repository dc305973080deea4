// The TS type "breakoutcd" (central_difference.hpp), through PETSc's private TS interface
// (ops->step), the one place breakout uses it.
#include "app/fdem/central_difference.hpp"

#include <petsc/private/tsimpl.h>

namespace breakout {

namespace {

struct TsCentralDifference {
  CentralDifferenceStep step = nullptr;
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

}  // namespace

PetscErrorCode TSSetCentralDifference(TS ts, CentralDifferenceStep step, void* ctx) {
  PetscFunctionBeginUser;
  PetscCall(RegisterCentralDifference());
  PetscCall(TSSetType(ts, "breakoutcd"));
  auto* cd = static_cast<TsCentralDifference*>(ts->data);
  cd->step = step;
  cd->ctx = ctx;
  PetscFunctionReturn(0);
}

}  // namespace breakout
