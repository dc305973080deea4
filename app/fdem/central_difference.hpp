// The TS type "breakoutcd": PETSc TS with one call of a user step function per time step, so that
// the FDEM's fused central-difference loop (forces, damping, update over the contiguous state;
// FdemSystem::step) runs as one TS step, with TS's time loop, post-step hooks and monitors
// around it. docs/fdem.md measures it against TSBASICSYMPLECTIC.
#pragma once
#include <petscts.h>

namespace breakout {

using CentralDifferenceStep = PetscErrorCode (*)(TS ts, void* ctx);

// Sets ts to the type "breakoutcd" (registered on first use), stepping with step(ts, ctx).
PetscErrorCode TSSetCentralDifference(TS ts, CentralDifferenceStep step, void* ctx);

}  // namespace breakout
