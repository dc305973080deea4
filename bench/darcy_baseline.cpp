// Baseline for the Darcy benchmark: a minimal PETSc program that solves the same P1 problem on the
// same mesh with PETSc's generic FE assembly (DMCreateMatrix, DMPlexSNESComputeJacobianFEM,
// DMPlexSNESComputeResidualFEM) and the same solver, then re-solves with the changed permeability
// written by darcy_bench. Prints the same CSV line as darcy_bench, with impl "baseline".
// Usage: darcy_baseline -mesh FILE.msh -kfile FILE.h5 -solver mumps|gamg|hypre -level L
#include <hdf5.h>
#include <petscdmplex.h>
#include <petscds.h>
#include <petscksp.h>
#include <petscsnes.h>
#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <vector>

#include "physics/analytic/thiem.hpp"
#include "physics/darcy/kernels.hpp"

namespace {

double Now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

PetscErrorCode Constant(PetscInt, PetscReal, const PetscReal[], PetscInt, PetscScalar* u, void* ctx) {
  u[0] = *static_cast<double*>(ctx);
  return 0;
}

PetscErrorCode SetK(DM dmAux, Vec aux, const std::vector<double>& k) {
  PetscInt cStart, cEnd;
  PetscSection s;
  PetscScalar* a;
  PetscFunctionBeginUser;
  PetscCall(DMPlexGetHeightStratum(dmAux, 0, &cStart, &cEnd));
  PetscCall(DMGetLocalSection(dmAux, &s));
  PetscCall(VecGetArray(aux, &a));
  for (PetscInt c = cStart; c < cEnd; ++c) {
    PetscInt off;
    PetscCall(PetscSectionGetOffset(s, c, &off));
    a[off] = a[off + 1] = k[c - cStart];
    a[off + 2] = 0;
  }
  PetscCall(VecRestoreArray(aux, &a));
  PetscFunctionReturn(0);
}

// One Newton step of the linear problem (what SNESKSPONLY does): x <- x - J^{-1} F(x).
PetscErrorCode Solve(DM dm, KSP ksp, Mat J, Vec x, double& assembly, double& solve) {
  Vec xl, F, dx;
  PetscFunctionBeginUser;
  const double t0 = Now();
  PetscCall(DMGetLocalVector(dm, &xl));
  PetscCall(DMGlobalToLocal(dm, x, INSERT_VALUES, xl));
  PetscCall(DMPlexInsertBoundaryValues(dm, PETSC_TRUE, xl, 0.0, nullptr, nullptr, nullptr));
  PetscCall(DMGetGlobalVector(dm, &F));
  PetscCall(DMGetGlobalVector(dm, &dx));
  Vec Fl;
  PetscCall(DMGetLocalVector(dm, &Fl));
  PetscCall(VecZeroEntries(Fl));
  PetscCall(DMPlexSNESComputeResidualFEM(dm, xl, Fl, nullptr));
  PetscCall(VecZeroEntries(F));
  PetscCall(DMLocalToGlobal(dm, Fl, ADD_VALUES, F));
  PetscCall(DMPlexSNESComputeJacobianFEM(dm, xl, J, J, nullptr));
  const double t1 = Now();
  PetscCall(KSPSetOperators(ksp, J, J));
  PetscCall(KSPSolve(ksp, F, dx));
  PetscCall(VecAXPY(x, -1.0, dx));
  solve = Now() - t1;
  assembly = t1 - t0;
  PetscCall(DMRestoreLocalVector(dm, &Fl));
  PetscCall(DMRestoreGlobalVector(dm, &dx));
  PetscCall(DMRestoreGlobalVector(dm, &F));
  PetscCall(DMRestoreLocalVector(dm, &xl));
  PetscFunctionReturn(0);
}

}  // namespace

int main(int argc, char** argv) {
  PetscCall(PetscInitialize(&argc, &argv, nullptr, nullptr));
  char mesh[PETSC_MAX_PATH_LEN], kfile[PETSC_MAX_PATH_LEN], solver[64] = "mumps";
  PetscInt level = 0;
  PetscCall(PetscOptionsGetString(nullptr, nullptr, "-mesh", mesh, sizeof mesh, nullptr));
  PetscCall(PetscOptionsGetString(nullptr, nullptr, "-kfile", kfile, sizeof kfile, nullptr));
  PetscCall(PetscOptionsGetString(nullptr, nullptr, "-solver", solver, sizeof solver, nullptr));
  PetscCall(PetscOptionsGetInt(nullptr, nullptr, "-level", &level, nullptr));

  double t0 = Now();
  DM dm, dmAux;
  PetscCall(PetscOptionsSetValue(nullptr, "-dm_plex_gmsh_use_regions", "true"));
  PetscCall(DMPlexCreateGmshFromFile(PETSC_COMM_WORLD, mesh, PETSC_TRUE, &dm));
  for (const char* name : {"well", "outer"}) {
    DMLabel l;
    PetscCall(DMGetLabel(dm, name, &l));
    PetscCall(DMPlexLabelComplete(dm, l));
  }
  const double meshSeconds = Now() - t0;
  DM dmFree;  // the same field without Dirichlet conditions: for the norm of the exact solution
  PetscCall(DMClone(dm, &dmFree));

  PetscFE fe, feAux;
  PetscCall(PetscFECreateLagrange(PETSC_COMM_WORLD, 2, 1, PETSC_TRUE, 1, 2, &fe));
  PetscCall(DMSetField(dm, 0, nullptr, (PetscObject)fe));
  PetscCall(DMCreateDS(dm));
  PetscDS ds;
  PetscCall(DMGetDS(dm, &ds));
  PetscCall(PetscDSSetResidual(ds, 0, nullptr, breakout::darcy::f1_p));
  PetscCall(PetscDSSetJacobian(ds, 0, 0, nullptr, nullptr, nullptr, breakout::darcy::g3_pp));
  PetscScalar constants[2] = {1e-3, 0};
  PetscCall(PetscDSSetConstants(ds, 2, constants));
  double Pw = 0, Po = 1e6;
  for (int i = 0; i < 2; ++i) {
    const char* name = i ? "outer" : "well";
    DMLabel l;
    IS is;
    const PetscInt* v;
    PetscInt n;
    PetscCall(DMGetLabel(dm, name, &l));
    PetscCall(DMLabelGetValueIS(l, &is));
    PetscCall(ISGetLocalSize(is, &n));
    PetscCall(ISGetIndices(is, &v));
    PetscCall(DMAddBoundary(dm, DM_BC_ESSENTIAL, name, l, n, v, 0, 0, nullptr, (void (*)(void))Constant, nullptr,
                            i ? &Po : &Pw, nullptr));
    PetscCall(ISRestoreIndices(is, &v));
    PetscCall(ISDestroy(&is));
  }
  PetscCall(DMClone(dm, &dmAux));
  PetscCall(PetscFECreateLagrange(PETSC_COMM_WORLD, 2, 3, PETSC_TRUE, 0, 2, &feAux));
  PetscCall(PetscFECopyQuadrature(fe, feAux));
  PetscCall(DMSetField(dmAux, 0, nullptr, (PetscObject)feAux));
  PetscCall(DMCreateDS(dmAux));
  Vec aux;
  PetscCall(DMCreateLocalVector(dmAux, &aux));
  PetscInt cStart, cEnd;
  PetscCall(DMPlexGetHeightStratum(dm, 0, &cStart, &cEnd));
  std::vector<double> k(cEnd - cStart, 1e-13);
  PetscCall(SetK(dmAux, aux, k));
  PetscCall(DMSetAuxiliaryVec(dm, nullptr, 0, 0, aux));

  t0 = Now();
  Mat J;
  PetscCall(DMCreateMatrix(dm, &J));
  const double matrixSeconds = Now() - t0;

  KSP ksp;
  PC pc;
  PetscCall(KSPCreate(PETSC_COMM_WORLD, &ksp));
  PetscCall(KSPGetPC(ksp, &pc));
  if (!std::strcmp(solver, "mumps")) {
    PetscCall(KSPSetType(ksp, KSPPREONLY));
    PetscCall(PCSetType(pc, PCLU));
    PetscCall(PCFactorSetMatSolverType(pc, MATSOLVERMUMPS));
  } else {
    PetscCall(KSPSetType(ksp, KSPCG));
    PetscCall(PCSetType(pc, solver));
  }
  PetscCall(KSPSetTolerances(ksp, 1e-8, 1e-50, PETSC_DEFAULT, 10000));
  PetscCall(KSPSetFromOptions(ksp));

  Vec x;
  PetscCall(DMCreateGlobalVector(dm, &x));
  PetscCall(VecSet(x, 0.5e6));
  double assembly, solve;
  PetscCall(Solve(dm, ksp, J, x, assembly, solve));
  breakout::analytic::Thiem thiem;
  PetscErrorCode (*funcs[1])(PetscInt, PetscReal, const PetscReal[], PetscInt, PetscScalar*, void*) = {
      breakout::analytic::Thiem::Pressure};
  void* ctxs[1] = {&thiem};
  PetscReal err;
  PetscCall(DMComputeL2Diff(dm, 0.0, funcs, ctxs, x, &err));
  {
    PetscCall(DMSetField(dmFree, 0, nullptr, (PetscObject)fe));
    PetscCall(DMCreateDS(dmFree));
    Vec zero;
    PetscReal norm;
    PetscCall(DMCreateGlobalVector(dmFree, &zero));
    PetscCall(VecZeroEntries(zero));
    PetscCall(DMComputeL2Diff(dmFree, 0.0, funcs, ctxs, zero, &norm));
    PetscCall(VecDestroy(&zero));
    err /= norm;  // relative, as darcy_bench reports it
  }
  PetscInt iterations;

  // Re-solve with the changed permeability (serial: file order = DMPlex cell order).
  hid_t f = H5Fopen(kfile, H5F_ACC_RDONLY, H5P_DEFAULT);
  hid_t d = H5Dopen2(f, "/cell_fields/permeability", H5P_DEFAULT);
  PetscCall(H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, k.data()) < 0);
  H5Dclose(d);
  H5Fclose(f);
  PetscCall(SetK(dmAux, aux, k));
  t0 = Now();
  double a2, s2;
  PetscCall(Solve(dm, ksp, J, x, a2, s2));
  const double resolve = Now() - t0;
  PetscCall(KSPGetIterationNumber(ksp, &iterations));
  PetscInt n;
  PetscCall(VecGetSize(x, &n));
  rusage u;
  getrusage(RUSAGE_SELF, &u);
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "baseline,%s,%" PetscInt_FMT ",%" PetscInt_FMT ",%" PetscInt_FMT
                        ",%.4g,%.4g,%.4g,%.4g,%.4g,%.4e,%" PetscInt_FMT ",%.1f\n",
                        solver, level, cEnd - cStart, n, meshSeconds, matrixSeconds, assembly, solve, resolve, err,
                        iterations, 1024.0 * u.ru_maxrss / n));
  PetscCall(KSPDestroy(&ksp));
  PetscCall(MatDestroy(&J));
  PetscCall(VecDestroy(&x));
  PetscCall(VecDestroy(&aux));
  PetscCall(PetscFEDestroy(&fe));
  PetscCall(PetscFEDestroy(&feAux));
  PetscCall(DMDestroy(&dmAux));
  PetscCall(DMDestroy(&dmFree));
  PetscCall(DMDestroy(&dm));
  PetscCall(PetscFinalize());
  return 0;
}
