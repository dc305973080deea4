// Two-way staggered hydro-mechanics (issue 5): the Darcy solve follows the cavity and the
// cracks of an FDEM run.
//
// The mechanics steps explicitly (TS); after a step (the TS post-step hook of IntegrateFdem) the
// coupling looks at what the flow depends on:
//  * the cavity: an element removed since the last solve, or a fragment loose inside the hole
//    (a piece cut loose from the rock with half of its area within R_w: physics/fdem/fragments.hpp),
//    puts the vertices and edges of its cell
//    into the 'well' label (p = P_w there: the hole's fluid fills it), the Darcy problem is
//    rebuilt on the new boundary, and the well pressure acts on the new wall faces under the
//    traction convention (loads.hpp, WellSkeletonPressure);
//  * the permeability, every -couple_interval steps: the rock's tensor plus the opened joints'
//    (fracture_permeability.hpp); a re-solve when some cell's largest eigenvalue moved by more
//    than -couple_k_change (relative) since the last solve. The matrix keeps its structure (COO
//    preallocation) and is refilled; the factorization is redone.
// After a solve the seepage force -alpha grad p of every element is recomputed (loads.hpp).
//
// Modes (-couple_flow): thiem (the report's analytic field), darcy_once (one solve, one-way),
// darcy (two-way, the thresholds above), darcy_tight (the permeability evaluated after every
// step, a re-solve whenever it or the cavity changed at all: the tightly coupled reference). In
// an explicit scheme the positions at t_{n+1} follow from the forces at t_n, so the flow solve at
// x_n is the only iterate within a step: iterating the stagger to convergence in one step means
// one solve at x_n per step.
#pragma once
#include <petscsys.h>

#include <cstdint>
#include <string>
#include <vector>

#include "physics/darcy/darcy.hpp"
#include "physics/elasticity/static_fe.hpp"
#include "breakout/mesh.hpp"
#include "physics/darcy/permeability.hpp"
#include "physics/coupling/fracture_permeability.hpp"
#include "physics/coupling/pore_flow.hpp"
#include "physics/fdem/model.hpp"
#include "physics/fdem/system.hpp"

namespace breakout::coupling {

struct CouplingOptions {
  PoreFlow flow = PoreFlow::Thiem;        // -couple_flow (registered with the mechanics options)
  FractureKLaw kLaw = FractureKLaw::Cubic;  // -couple_k_law cubic | damage | none
  double kMax = 0;                        // -couple_k_max [m^2]; 0: 1e6 x the largest rock value
  double kChange = 0.1;                   // -couple_k_change: relative change that triggers a re-solve
  PetscInt interval = 50;                 // -couple_interval: steps between permeability checks
  double damageBeta = 6.907755278982137;  // -couple_k_damage_beta: ln(1000), k x 1000 when broken
  bool cavity = true;                     // -couple_cavity: removed cells join the well boundary
  bool twoWay() const { return flow == PoreFlow::Darcy || flow == PoreFlow::DarcyTight; }
  bool tight() const { return flow == PoreFlow::DarcyTight; }
};
// Reads the -couple_ options besides -couple_flow (copied in by the caller).
PetscErrorCode CouplingOptionsFromOptions(MPI_Comm comm, CouplingOptions& o);
const char* FractureKLawName(FractureKLaw law);

struct CouplingStats {
  PetscInt solves = 0;            // flow solves after the first
  PetscInt cavityUpdates = 0;     // boundary rebuilds
  PetscInt checks = 0;            // permeability evaluations
  double seconds = 0;             // all the coupling's time (checks, rebuilds, solves, forces)
  double solveSeconds = 0;        // of which in SNESSolve
  std::size_t cappedCells = 0;    // at the last evaluation
  double kMaxCell = 0;            // largest eigenvalue over the cells at the last evaluation
  std::size_t cavityCells = 0;    // cells in the cavity (removed, and fragments loose in the hole)
  double massBalance = 0;         // of the last solve (finish())
};

class FlowCoupling {
 public:
  // The flow problem, already solved once (the driver's darcy_once solve): its solver, the rock's
  // permeability (the matrix the fracture adds to).
  PetscErrorCode setup(const Mesh& mesh, DarcySolver& darcy, const PermeabilityField& rock, const CouplingOptions& o);
  // The mechanics it feeds: the system, its mesh, the loads' problem (with the first solve's
  // vertexPressure) and the per-element pressure the output shows (updated in place).
  PetscErrorCode attach(fdem::FdemSystem& sys, const fdem::FdemMesh& fm, const ElasticityProblem& p,
                        std::vector<double>* elementPressure);
  // After step `step`: the cavity (always), the permeability (every interval; every step when
  // tight), a solve if either changed beyond its threshold.
  PetscErrorCode afterStep(PetscInt step);
  // Re-solves now with the current cavity and permeability (the tests' entry point too).
  PetscErrorCode resolveNow();
  // At the end of the run: the mass balance of the last solve into stats().
  PetscErrorCode finish();

  const CouplingStats& stats() const { return stats_; }
  const CouplingOptions& options() const { return opts_; }
  // The scalar permeability per cell at the last evaluation (largest eigenvalue), for the output.
  std::vector<double> cellPermeability() const;
  const std::vector<double>& vertexPressure() const { return problem_.vertexPressure; }

 private:
  PetscErrorCode evaluatePermeability(std::vector<double>& tensor);
  PetscErrorCode growCavity();  // label, rebuild, wall tractions
  PetscErrorCode solveAndForce();
  void findLooseInHole();     // fills loose_ (the permeability checks)
  bool anyNewLooseInHole();   // findLooseInHole, then: is a loose cell not in the cavity yet?
  std::size_t removedSeen_ = 0;
  fdem::FragmentCensus census_;                // the fragments at the last look (findLooseInHole)
  std::vector<std::uint8_t> loose_;            // per element: in a fragment loose in the hole
  const Mesh* mesh_ = nullptr;
  DarcySolver* darcy_ = nullptr;
  CouplingOptions opts_;
  std::vector<double> rock_, used_, current_, cellArea_;  // tensors (3 per cell), areas
  fdem::FdemSystem* sys_ = nullptr;
  const fdem::FdemMesh* fm_ = nullptr;
  ElasticityProblem problem_;
  std::vector<double>* elementPressure_ = nullptr;
  std::vector<double> baseExternal_;  // the boundary loads before any removal
  std::vector<std::uint8_t> inCavity_, cavityMask_;  // per cell
  CouplingStats stats_;
};

}  // namespace breakout::coupling
