// The SNES that every linear FE problem of breakout uses: one Newton step (SNESKSPONLY) on a
// DMPlex with PETSc's FE callbacks, MUMPS LU by default, any KSP/PC by options under `prefix`.
#pragma once
#include <petscsnes.h>

namespace breakout {

// An iterative preconditioner chosen without a Krylov method gets CG (the operators are SPD).
PetscErrorCode CreateLinearSnes(DM dm, const char* prefix, SNES* snes);

}  // namespace breakout
