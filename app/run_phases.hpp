// The phases of one run and what each hands to the next (RunBreakout, app/driver.cpp):
//   ReadRunOptions -> CheckRunOptions -> PlanRun -> MeshPhase -> FlowPhase -> MechanicsPhase
//   -> WriteRunFiles -> WriteSummary -> commit of the output folder.
// The options are all read and checked before anything is computed or written; the output goes
// to a staging folder (OutputStage) that becomes -output_dir only once everything is written.
#pragma once
#include <petscsys.h>

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "app/driver.hpp"
#include "app/mechanics.hpp"
#include "breakout/checkpoint.hpp"
#include "physics/darcy/darcy.hpp"
#include "breakout/mesh.hpp"
#include "breakout/options_check.hpp"
#include "breakout/output_stage.hpp"
#include "physics/darcy/permeability.hpp"
#include "breakout/util.hpp"
#include "physics/analytic/thiem.hpp"
#include "physics/coupling/flow_coupling.hpp"

namespace breakout {

// Every option group of a run, read in one pass (each group registers its options once, with
// PetscOptionsBegin and its prefix).
struct RunOptions {
  OutputOptions out;
  DarcyOptions darcy;
  MeshOptions mesh;
  PermeabilityOptions perm;
  MechanicsOptions mech;
  FdemOptions fdem;
  FdemCheckpoint checkpoint;
  coupling::CouplingOptions couple;
};
PetscErrorCode ReadRunOptions(MPI_Comm comm, const std::string& optionsFile, RunOptions& o);

// What the options make of the run, decided once after they are read.
struct RunPlan {
  bool mech = false;             // a mechanics run (-mech fe or fdem)
  bool uniformPressure = false;  // P_w = P_o and no inflow: the pore pressure is uniform
  bool darcyMechanics = false;   // the mechanics takes the Darcy solve's pressure, not Thiem's
  bool runDarcy = false;         // a Darcy problem is set up and solved
  // Options of PETSc objects created later (their readers run then): not yet "unused".
  std::vector<PendingOptions> pending;
};

// The PETSc log stages of the run's phases (-log_view), and the wall times for summary.json.
struct RunClock {
  PetscLogStage mesh, setup, solve, mech, output;
  StageClock stages;
  double start = 0;
};

// What the flow phase leaves for the mechanics and the output.
struct FlowState {
  PermeabilityField k;
  double kMin = 0, kMax = 0;  // over all ranks
  DarcySolver darcy;
  DarcyFluxes flux;
  std::vector<double> pv, vel;  // vertex pressure, cell velocity (Darcy only)
  double pMin = 0, pMax = 0;
  analytic::Thiem thiem;        // the scene's analytic field (the mechanics' pressure under thiem)
  double assembly = 0, linear = 0;  // Darcy: Jacobian + residual evaluation, linear solve [s]
  bool thiemScene = false;      // the Thiem reference applies: its errors are in thiemJson
  Json thiemJson;
};

// What the mechanics phase leaves for the output.
struct MechanicsOutcome {
  MechanicsResult result;
  std::vector<std::string> seriesFiles;  // files the FDEM run wrote into the staging folder
  double wallHoop = NAN, wallHoopExact = NAN;
};

// app/run_checks.cpp: the checks across option groups (each names the options and their values).
PetscErrorCode CheckRunOptions(MPI_Comm comm, int size, const RunOptions& o);
RunPlan PlanRun(const RunOptions& o);
PetscErrorCode CheckThiemApplies(const Mesh& mesh, bool stated);

// app/driver.cpp: the computing phases.
PetscErrorCode MeshPhase(MPI_Comm comm, RunOptions& o, RunPlan& plan, const OutputStage& stage, RunClock& clock,
                         Mesh& mesh);
PetscErrorCode FlowPhase(MPI_Comm comm, const Mesh& mesh, const RunOptions& o, RunPlan& plan, RunClock& clock,
                         FlowState& flow);
PetscErrorCode MechanicsPhase(MPI_Comm comm, const Mesh& mesh, RunOptions& o, const RunPlan& plan,
                              const OutputStage& stage, RunClock& clock, FlowState& flow, MechanicsOutcome& mech);

// app/run_output.cpp: the files of the output folder.
struct RunFiles {
  std::vector<std::string> written = {"summary.json", "options.yaml"};
  std::vector<std::pair<std::string, std::string>> inputCopies;  // option, the copy's final path
};
// Hoop stress at the hole wall on the ray at `angle` (NaN on ranks without that wall edge).
double WallHoopStress(const Mesh& mesh, const std::vector<double>& u, const analytic::Elastic& m, double wellEffective,
                      double angle);
PetscErrorCode WriteRunFiles(MPI_Comm comm, const Mesh& mesh, const RunOptions& o, const RunPlan& plan,
                             FlowState& flow, const MechanicsOutcome& mech, const OutputStage& stage,
                             RunFiles& files);
PetscErrorCode WriteSummary(MPI_Comm comm, const Mesh& mesh, const RunOptions& o, const RunPlan& plan,
                            const FlowState& flow, const MechanicsOutcome& mech, const RunClock& clock,
                            const OutputStage& stage, const RunFiles& files);

}  // namespace breakout
