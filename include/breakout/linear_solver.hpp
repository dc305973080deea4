// The SNES that every linear FE problem of breakout uses: one Newton step (SNESKSPONLY) on a
// DMPlex with PETSc's FE callbacks, MUMPS LU by default, any KSP/PC by options under `prefix`.
#pragma once
#include <petscsnes.h>

namespace breakout {

// An iterative preconditioner chosen without a Krylov method gets CG (the operators are SPD).
PetscErrorCode CreateLinearSnes(DM dm, const char* prefix, SNES* snes);

// ||u_h - u|| / ||u|| in L2 for a field with Dirichlet conditions on `dm`; `dmFree` carries the
// same field without them, where a zero vector measures ||u|| (on `dm` the boundary values would
// be inserted into it).
using ExactFunction = PetscErrorCode (*)(PetscInt, PetscReal, const PetscReal[], PetscInt, PetscScalar*, void*);
PetscErrorCode RelativeL2Error(DM dm, DM dmFree, ExactFunction exact, void* ctx, Vec solution, double& relError,
                               double& normExact);

}  // namespace breakout
