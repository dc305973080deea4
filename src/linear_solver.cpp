#include "breakout/linear_solver.hpp"

#include <petscdmplex.h>

#include <cstring>

#include "breakout/options_check.hpp"

namespace breakout {

PetscErrorCode CreateLinearSnes(DM dm, const char* prefix, SNES* snes) {
  KSP ksp;
  PC pc;
  PetscFunctionBeginUser;
  PetscCall(SNESCreate(PetscObjectComm((PetscObject)dm), snes));
  PetscCall(SNESSetOptionsPrefix(*snes, prefix));
  PetscCall(SNESSetDM(*snes, dm));
  PetscCall(DMPlexSetSNESLocalFEM(dm, nullptr, nullptr, nullptr));
  PetscCall(SNESSetType(*snes, SNESKSPONLY));
  PetscCall(SNESGetKSP(*snes, &ksp));
  PetscCall(KSPSetType(ksp, KSPPREONLY));
  PetscCall(KSPGetPC(ksp, &pc));
  PetscCall(PCSetType(pc, PCLU));
  PetscCall(PCFactorSetMatSolverType(pc, MATSOLVERMUMPS));
  PetscCall(KSPSetTolerances(ksp, 1e-10, 1e-50, PETSC_DEFAULT, 10000));
  {
    OptionsCapture capture(true);  // the solver's option names, for the unknown-option check's suggestions
    PetscCall(SNESSetFromOptions(*snes));
    PetscCall(capture.finish());
  }
  KSPType kspType;
  PCType pcType;
  PetscCall(KSPGetType(ksp, &kspType));
  PetscCall(PCGetType(pc, &pcType));
  const bool direct = !std::strcmp(pcType, PCLU) || !std::strcmp(pcType, PCCHOLESKY);
  if (!std::strcmp(kspType, KSPPREONLY) && !direct) PetscCall(KSPSetType(ksp, KSPCG));
  PetscFunctionReturn(0);
}

PetscErrorCode RelativeL2Error(DM dm, DM dmFree, ExactFunction exact, void* ctx, Vec solution, double& relError,
                               double& normExact) {
  PetscFunctionBeginUser;
  ExactFunction funcs[1] = {exact};
  void* ctxs[1] = {ctx};
  PetscReal err, norm;
  PetscCall(DMComputeL2Diff(dm, 0.0, funcs, ctxs, solution, &err));
  Vec zero;
  PetscCall(DMGetGlobalVector(dmFree, &zero));
  PetscCall(VecZeroEntries(zero));
  PetscCall(DMComputeL2Diff(dmFree, 0.0, funcs, ctxs, zero, &norm));
  PetscCall(DMRestoreGlobalVector(dmFree, &zero));
  normExact = norm;
  relError = norm > 0 ? err / norm : err;
  PetscFunctionReturn(0);
}

}  // namespace breakout
