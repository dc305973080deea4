// breakout's own PETSc log events (they appear in -log_view under the stages of the driver).
#pragma once
#include <petscsys.h>

namespace breakout {

struct LogEvents {
  PetscLogEvent gmsh, meshLoad, permeability, darcyAssemble, darcyFluxes, writeFields, writeProfile;
};

// Registered once per process, on first use.
const LogEvents& Events();

}  // namespace breakout
