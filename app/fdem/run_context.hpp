// The state of an FDEM run between its steps: what the post-step rules read and write
// (integrate.cpp), the procedures' state (procedures.hpp), and what a checkpoint keeps of it.
#pragma once
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "app/fdem/procedures.hpp"
#include "app/mechanics.hpp"
#include "physics/coupling/flow_coupling.hpp"
#include "physics/fdem/fragments.hpp"
#include "physics/fdem/system.hpp"

namespace breakout {

struct FdemRunContext {
  fdem::FdemSystem* sys = nullptr;
  const MechanicsOptions* mech = nullptr;
  const FdemOptions* opts = nullptr;
  FdemSeries* series = nullptr;
  const std::vector<double>* elementPressure = nullptr;
  PetscInt lastSnapshot = -1;
  // Fracture, removal and the staged confinement (the TWC procedure).
  bool fracture = false;
  double removalRadius = 0, transit = 0;  // removal circle; P-wave transit time of the domain [s]
  double holeRadius = 0;                  // R_w (the transport definition; 0: no hole)
  bool transport = false;                 // -fdem_produced transport
  fdem::FragmentCensus census;            // the fragments at the last check
  FdemTsRun::Fragments fragments;
  StagedLoading staged;                   // -load_staged: the confinement's stages (procedures.hpp)
  bool collapsed = false, stoppedAtOnset = false;
  // -fdem_stop_at_solids: set only on the step that ends the run, so not in the checkpoint.
  bool stoppedAtSolids = false;
  double stopSolidsConfinement = NAN;
  double lastCheckTime = 0;
  double onsetConfinement = NAN, onsetTime = NAN, collapseConfinement = NAN;
  double firstBreakLoadFactor = NAN, firstBreakTime = NAN, onsetLoadFactor = NAN;
  double firstDamageLoadFactor = NAN, firstDamageTime = NAN;  // the first joint end past its peak
  double firstDamageRadius = NAN;                               // [m] of the most damaged joint then
  double zoneEdgeLoadFactor = NAN, zoneEdgeTime = NAN, zoneEdgeRadius = NAN;  // damage at the zone's edge
  bool zoneEdgeInterface = false;  // ... first on a joint between the zone and the continuum
  bool unconstrained = false, rotationWarned = false;  // no roller, fixed point or driven label
  std::size_t onsetsAtEdgeLook = 0;                    // damage onsets when the zone's edge was last looked at
  std::string collapseReason;
  PetscInt lastSolidsRow = -1;
  PlatenMeter platens;                    // -load_velocity: the platens' reactions
  coupling::FlowCoupling* flow = nullptr;  // two-way flow (-couple_flow darcy, darcy_tight)
  double loadFactor(double t) const { return mech->staged() ? staged.lambda : mech->loadFactor(t); }
  double dt = 0, wallStart = 0, lastMonitor = 0;
  double residualRatio = NAN, kineticRatio = NAN;
  double firstResidual = NAN, firstResidualWall = NAN;
  PetscInt steps = 0;
  bool converged = false, stagnated = false;
  double bestResidual = INFINITY;
  PetscInt checksSinceBest = 0;
  // Checkpoint and restart (checkpoint.hpp): where and when to write, the mesh's fingerprint.
  FdemCheckpoint* checkpoint = nullptr;
  double lastCheckpointWall = 0;
  double startTime = 0;  // the simulated time this run started from (a restart's; not archived)
  std::uint64_t meshFingerprint = 0;
  // The run's own state for a checkpoint (its pointers and wall-clock figures are not state).
  template <class Ar>
  void archive(Ar& ar) {
    ar(lastSnapshot, fragments, staged, collapsed, stoppedAtOnset, lastCheckTime, onsetConfinement, onsetTime,
       collapseConfinement, firstBreakLoadFactor, firstBreakTime, onsetLoadFactor, firstDamageLoadFactor,
       firstDamageTime, firstDamageRadius, zoneEdgeLoadFactor, zoneEdgeTime, zoneEdgeRadius, zoneEdgeInterface,
       rotationWarned, onsetsAtEdgeLook, collapseReason, lastSolidsRow, platens, residualRatio, kineticRatio, steps,
       converged, stagnated, bestResidual, checksSinceBest);
  }
};

// The progress line of a step (app/fdem/monitor.cpp): `now` the wall time, lambda the load factor,
// K and W the kinetic and strain energies.
PetscErrorCode Monitor(FdemRunContext& c, PetscInt step, double t, double now, double lambda, double K, double W);

}  // namespace breakout
