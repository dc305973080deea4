// The mechanics of a run: options (-mech_, -load_, -fdem_), the explicit FDEM driven by PETSc TS
// (-mech fdem) and the static FE solve (-mech fe), and what both hand to the output: vertex
// displacements, cell stresses and the errors against an analytic reference.
#pragma once
#include <petscts.h>

#include <memory>
#include <string>
#include <vector>

#include "breakout/checkpoint.hpp"
#include "physics/elasticity/static_fe.hpp"
#include "breakout/mesh.hpp"
#include "breakout/output.hpp"
#include "breakout/util.hpp"
#include "physics/coupling/pore_flow.hpp"
#include "physics/fdem/damping.hpp"
#include "physics/fdem/joint_law.hpp"

namespace breakout {

enum class MechKind { None, Fe, Fdem };

struct MechanicsOptions {
  MechKind kind = MechKind::None;  // -mech none | fe | fdem
  int feDegree = 1;                // -mech_fe_degree
  // -couple_flow thiem | darcy_once | darcy | darcy_tight. The default is the Darcy solve on the
  // run's own mesh; the analytic Thiem field only where it holds (a concentric annulus, or a
  // uniform pressure), see CheckThiemApplies in driver.cpp.
  coupling::PoreFlow flow = coupling::PoreFlow::DarcyOnce;
  bool flowGiven = false;          // -couple_flow was stated
  bool quiet = false;              // -quiet: no progress lines
  ElasticityProblem problem;       // material (-mech_E, -mech_nu, -mech_rho, -mech_alpha), loads (-load_*)
  bool conventionGiven = false;    // -load_convention was stated
  // Load schedule: piecewise linear factor over time, held after the last point.
  std::vector<double> scheduleTime = {0.0}, scheduleFactor = {1.0};
  double loadFactor(double t) const;
  double scheduleEnd() const { return scheduleTime.back(); }
  // Staged loading of the confinement (the TWC procedure, report 4.5.1; FDEM): ramp until the
  // first removal (or to stageFirst), hold until no element has been removed for the hold time,
  // raise by `stageIncrease`, hold, ... up to `stageMax` or collapse (-load_staged, -load_stage_*).
  bool stagedLoading = false;
  double stageFirst = 0;  // [Pa]; 0: ramp until the onset of production
  double stageIncrease = 0.1, stageMax = 0;
  double stageRate = 0, stageHold = 0;  // [Pa/s], [s]; 0: the rules (increase x max per 10 P-wave
                                        // transits of the domain; 20 transits)
  double stageKineticRatio = 1e-3;      // the ramp pauses while E_k/E_s exceeds this (quasi-static rule)
  bool stageTransportPause = false;     // ... and while a loose fragment travels (docs/prediction.md section 9)
  bool staged() const { return stagedLoading; }
  // The default traction convention is total (docs/design.md "Conventions").
  MechanicsOptions() { problem.convention = analytic::TractionConvention::Total; }
};

struct FdemOptions {
  double pn = 2.35e11, pt = 2.35e12, ft = 0.81e6;  // joint penalties [Pa] and tensile strength
  double fractureRadius = -1;  // -fdem_fracture_radius: < 0 all cells, 0 none, > 0 the radius [m]
  double zoneGrowth = 0;       // -fdem_zone_growth: eta at which a continuum element joins the zone (0: fixed)
  PetscInt zoneGrowthRelaxSteps = 200;  // -fdem_zone_growth_relax_steps (0: the inserted offsets stay)
  fdem::Damping damping = fdem::Damping::Local;  // -fdem_damping none | viscous | local
  double localDamping = 0.8;      // Cundall's coefficient
  bool dampBondedOnly = false;    // -fdem_damping_scope all | bonded: local damping on bonded elements only
  double dampingRatio = 0.5;      // viscous: ratio of critical damping at the highest frequency
  double safety = 0.8;            // dt = safety * dt_crit
  double dt = 0;                  // requested step (0: safety * dt_crit)
  bool dtOverride = false;        // accept a dt above dt_crit
  enum class Ts { CentralDifference, BasicSymplectic };
  Ts ts = Ts::CentralDifference;  // -fdem_ts cd (breakout's TS type) | basicsymplectic (PETSc, type 1)
  PetscInt maxSteps = 50000000;
  double maxTime = 0;             // 0: no limit
  double stopKineticRatio = 1e-10, stopResidual = 1e-6;  // the equilibrium stop rule
  bool stop = true;
  PetscInt checkEvery = 50;       // steps between stop-rule checks
  double monitorSeconds = 2.0;    // wall time between monitor lines
  double massScaling = 0;         // target dt [s] for selective mass scaling (0: off)
  enum class InitialState { Rest, StaticFe };
  InitialState initialState = InitialState::Rest;  // -fdem_initial_state rest | static_fe (the static FE equilibrium, loaded)
  // Fracture (physics/fdem/joint_law.hpp) and what follows it: -fdem_joint_law, a registered law
  // ("elastic", "munjiza-mixed"), with the parameters its own options gave (each law reads its own).
  fdem::JointLawChoice jointLaw;
  bool contact = true;               // contact between fragments once joints break
  double contactPenalty = 0;         // 0: p_n a/(6h) (JointMatchedContactPenalty, physics/fdem/rules.hpp)
  double contactFriction = -1;       // < 0: the joints' friction coefficient
  double removalDiameter = 0;        // d_r of the removal circle at the hole centre [m] (0: none)
  // What "produced" means (physics/fdem/fragments.hpp): an element whose centroid enters the
  // removal circle (the report's), or a fragment cut loose from the rock half of whose area the
  // seepage force and its own dynamics carried into the hole (transport).
  enum class Produced { Circle, Transport };
  Produced produced = Produced::Circle;
  double collapseSolids = 20;        // [%] solids production at which the sample counts as collapsed
  bool stopAtOnset = false;          // end the run at the first removal (ensembles of the onset)
  // [%] end the run once the solids produced reach this share of the sample (0: never): the onset
  // read at a produced mass, not at the first fragment, whose size follows the element's.
  double stopAtSolids = 0;
  // Ensemble members (physics/fdem/perturb.hpp): seed 0 is the unperturbed run.
  PetscInt perturbSeed = 0;
  double perturbSize = 1e-9;         // largest node displacement at t = 0 / the shortest edge
  // speed.csv beside solids.csv: the wall time and the contact's work at each of its rows, for
  // the throughput per phase of a scene (bench/scene_bench.py). Off by default: wall times differ
  // from run to run, the other files do not.
  bool speedLog = false;
};

// The -mech_ and -load_ options, read once (before the mesh exists).
PetscErrorCode MechanicsOptionsFromOptions(MPI_Comm comm, MechanicsOptions& opts);
// Once the mesh is read and the pore pressure known (it decides whether 'well' and 'outer' carry
// loads): every label the loads and constraints name exists.
PetscErrorCode RequireMechanicsLabels(const Mesh& mesh, const MechanicsOptions& opts);
// Whether an FDEM run counts fracture and solids: its joint law breaks, or a definition of
// produced (the removal circle, transport) removes elements.
bool CountsFracture(const FdemOptions& fdem);
PetscErrorCode FdemOptionsFromOptions(MPI_Comm comm, const MechanicsOptions& mech, FdemOptions& opts);

// What a mechanics solve hands to the output and to summary.json.
// The analytic solutions a run is compared with (physics/analytic/elasticity.hpp).
enum class Reference { None, PoroCylinder, Kirsch };
inline const char* ReferenceName(Reference r) {  // as summary.json and the log name it
  return r == Reference::PoroCylinder ? "poro_cylinder" : r == Reference::Kirsch ? "kirsch" : "";
}

struct MechanicsResult {
  std::vector<double> vertexDisplacement;  // 2 per local vertex
  std::vector<double> cellStress;          // effective (xx, yy, xy) per local cell
  std::vector<double> cellPressure;        // pore pressure at the centroid
  double uError = NAN, hoopError = NAN;    // relative L2 errors against the analytic reference
  Reference reference = Reference::None;   // which analytic reference applies
  Json json;                               // method-specific figures for summary.json
};

// Cell fields of a stress state for the output, tension-positive: effective (xx, yy, xy and the
// principal values 1 >= 2), total (sigma = sigma_eff - alpha p I, likewise) and the pore pressure.
std::vector<Field> StressFields(const std::vector<double>& cellStress, const std::vector<double>& cellPressure,
                                double alpha);

// The FDEM time series (-output_series_every): a snapshot of the FDEM mesh's own nodes and
// triangles (split nodes in the fracture zone, so openings show) every `every` steps and at the
// end, and a CSV row of the energies and the balance per snapshot.
struct FdemSeries {
  std::string h5Path, xmfPath, h5NameInXmf;  // empty h5Path: the CSV only
  PetscInt every = 0;                        // 0: the first and the final state only
  std::string csv;                           // step,t_s,load,kinetic_J,strain_J,out_of_balance (with header)
  std::string solidsCsv;                     // fracture runs: the solids production over time (see RunFdem)
  std::string platensCsv;                    // driven labels (-load_velocity): force and stress over time
  std::string speedCsv;                      // -fdem_speed_log: wall time and contact work per solids row
  TimeSeriesWriter writer;
  FdemCheckpoint checkpoint;                 // -checkpoint_every, -checkpoint_wall, -restart (empty path: none)
};

// The analytic reference that matches the problem on this mesh, if any: the poroelastic cylinder
// (disc/quarter disc, Thiem or dry) or Kirsch (square or KirschExact outer load).
Reference ReferenceFor(const Mesh& mesh, const MechanicsOptions& opts);

namespace fdem {
class FdemSystem;
}
namespace coupling {
class FlowCoupling;
}
// Steps an assembled FDEM system with PETSc TS (-fdem_ts: breakout's "breakoutcd" type or
// TSBASICSYMPLECTIC) until the stop rule, the step limit or the end time.
struct FdemTsRun {
  PetscInt steps = 0;
  double time = 0, wall = 0;
  bool converged = false, stagnated = false;
  std::string reason;
  // Fracture runs: confinement at the first removal and at collapse (NaN if none), the stage
  // reached, whether the staged loading reached its last level.
  double onsetConfinement = NAN, onsetTime = NAN, collapseConfinement = NAN;
  double firstBreakLoadFactor = NAN, firstBreakTime = NAN;  // the first fully broken joint end
  double firstDamageLoadFactor = NAN, firstDamageTime = NAN;  // the first joint end past its peak
  double firstDamageRadius = NAN;
  // The first damage at the fracture zone's edge (FdemSystem::zoneEdgeJoints): load factor, time,
  // radius of the joint; NaN if the damage never got there.
  double zoneEdgeLoadFactor = NAN, zoneEdgeTime = NAN, zoneEdgeRadius = NAN;
  bool zoneEdgeInterface = false;  // that first damaged edge joint joins the zone to the continuum
  double onsetLoadFactor = NAN;                              // the load factor at the first removal
  bool collapsed = false, stagesDone = false, stoppedAtOnset = false, stoppedAtSolids = false;
  double stopSolidsConfinement = NAN;  // the confinement at which the solids reached -fdem_stop_at_solids
  int stage = 0;
  std::string collapseReason;
  double loadFactor = 1;  // at the end
  // Driven labels (-load_velocity): the largest compressive stress each transmitted [Pa]
  // (reaction over the label's width across the driven direction).
  std::vector<std::pair<std::string, double>> peakPlatenStress, peakPlatenForce;  // and the force [N/m]
  double peakMeanPlatenStress = 0, peakMeanPlatenForce = 0;  // the peak of the platens' mean
  // Fragments (physics/fdem/fragments.hpp), looked for at every check once a joint has broken.
  struct Fragments {
    std::size_t produced = 0, producedElements = 0;  // fragments produced by transport, their elements
    std::size_t producedElementsMax = 0;             // the largest produced fragment's elements
    double producedAreaMax = 0;                      // ... and its area [m^2]
    // The first fragment with half of its area in the hole (the transport onset; with the
    // circle's definition measured beside it): time and load factor (NaN: none).
    double firstInHoleTime = NAN, firstInHoleLoadFactor = NAN;
    // The first fragment cut loose anywhere (detachment, before any transport).
    double firstLooseTime = NAN, firstLooseLoadFactor = NAN;
    // At the end: the fragments still in place, their area, those in the hole (not removed: the
    // circle's definition) and the fastest one's speed [m/s].
    std::size_t loose = 0, looseElements = 0;
    double looseArea = 0, inHoleArea = 0, speedMax = 0;
  } fragments;
};
// With a series, snapshots of the state go to it (pressure: one value per element).
// A driven label whose reaction is recorded (-load_velocity): its nodes and its width across the
// driven component.
struct FdemPlaten {
  std::string label;
  int component = 1;
  double velocity = 0, width = 0;
  std::vector<std::int32_t> nodes;
};
PetscErrorCode IntegrateFdem(fdem::FdemSystem& sys, const MechanicsOptions& mech, const FdemOptions& fdem, double dt,
                             FdemTsRun& run, FdemSeries* series = nullptr,
                             const std::vector<double>* elementPressure = nullptr,
                             const std::vector<FdemPlaten>* platens = nullptr,
                             coupling::FlowCoupling* flow = nullptr, double holeRadius = 0);

PetscErrorCode RunStaticFe(const Mesh& mesh, const MechanicsOptions& opts, MechanicsResult& result);
PetscErrorCode RunFdem(const Mesh& mesh, const MechanicsOptions& opts, const FdemOptions& fdem,
                       MechanicsResult& result, FdemSeries* series = nullptr, coupling::FlowCoupling* flow = nullptr);

}  // namespace breakout
