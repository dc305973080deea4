// The partitioned FDEM step (physics/fdem/partition.hpp) on the benchmark grid: run it under
// mpiexec -n 1, 2, ... (bench/fdem_scaling.py runs the rank counts back to back and prints the
// efficiencies). Prints one CSV line per case: the wall time per step (the slowest rank, best of
// five), triangle-steps per second over all ranks, the ghost exchange's share of the step, the
// ghosts and the halo per rank, and the bytes each rank sends and receives per step.
// Usage: fdem_scaling TRIANGLES [bonded|fracture|both]
//        fdem_scaling twc [H [STEPS]]   (the TWC mesh at size H at the hole, default 1.5e-3 m: RunTwc)
//   bonded:   elastic joints, all intact, local damping;
//   fracture: the munjiza-mixed law with 10 % of the joints broken, contact over every element
//             (the halo reaches DefaultContactReach), local damping: fdem_bench's fracture table.
#include <mpi.h>
#include <petscsys.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "grid_mesh.hpp"
#include "physics/analytic/elasticity.hpp"
#include "breakout/mesh.hpp"
#include "physics/fdem/laws/munjiza_mixed.hpp"
#include "physics/fdem/loads.hpp"
#include "physics/fdem/rules.hpp"
#include "physics/fdem/partition.hpp"
#include "physics/fdem/system.hpp"

using namespace breakout;
using namespace breakout::bench;

namespace {

// Per rank and step: the nodes received (its ghosts) and sent (the degree of its roots: a node goes
// once to every rank that holds it as a ghost), x and v each.
PetscErrorCode ExchangeCounts(const fdem::FdemPartition& part, long& received, long& sent) {
  PetscFunctionBeginUser;
  const PetscInt* degree = nullptr;
  PetscCall(PetscSFComputeDegreeBegin(part.ghosts, &degree));
  PetscCall(PetscSFComputeDegreeEnd(part.ghosts, &degree));
  sent = 0;  // (roots: the owned nodes' x, and their v a local node count further on: count x's)
  for (std::size_t i = 0; i < part.ownedNodes; ++i) sent += degree[i];
  received = static_cast<long>(part.ghostNodes());
  PetscFunctionReturn(0);
}

// `steps` steps from step `first` (the time set when `timed`), with the wall time (the slowest
// rank) and the exchange's share of it (the slowest rank's). StepPartition's two parts, timed
// apart (its halo check is not made here: the benchmarks' nodes barely move).
PetscErrorCode TimedSteps(fdem::FdemPartition& part, fdem::FdemSystem& sys, double dt, long first, long steps, bool timed,
                          double& wall, double& exchange) {
  PetscFunctionBeginUser;
  exchange = 0;
  PetscCallMPI(MPI_Barrier(part.comm));
  const double t0 = MPI_Wtime();
  for (long s = first; s < first + steps; ++s) {
    std::size_t bad;
    bool nonFinite;
    if (timed) sys.setTime(s * dt);
    sys.step(dt, 1.0, &bad, &nonFinite);
    const double e0 = MPI_Wtime();
    PetscCall(fdem::ExchangeGhosts(part, sys.state()));
    exchange += MPI_Wtime() - e0;
  }
  wall = MPI_Wtime() - t0;
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &wall, 1, MPI_DOUBLE, MPI_MAX, part.comm));
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &exchange, 1, MPI_DOUBLE, MPI_MAX, part.comm));
  PetscFunctionReturn(0);
}

PetscErrorCode RunCase(const fdem::FdemMesh& fm, bool fracture) {
  PetscFunctionBeginUser;
  int rank, size;
  MPI_Comm comm = PETSC_COMM_WORLD;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscCallMPI(MPI_Comm_size(comm, &size));
  const analytic::Elastic e;
  fdem::FdemParameters par;
  par.cst = {e.G(), e.lambda(), 0.0};
  par.joint = {2.35e11, 2.35e12, 0.81e6};  // report 3.5 penalties, Table 3.2.3.1 f_t
  par.damping = fdem::Damping::Local;
  if (fracture) {  // as fdem_bench's fracture table
    par.jointLaw = fdem::JointLawChoice::Of<fdem::MunjizaMixedLaw>({});
    par.contact = true;
    par.contactParameters.penalty = par.joint.pn * 0.707 / 6;  // p_n a/(6h) for these right triangles
    par.contactParameters.friction = 0.39;
    par.contactBuffer = fdem::WholeMeshContactBuffer(fm, par);
  }
  std::vector<int> owner;
  PetscCall(fdem::PartitionElements(comm, fm, owner));
  fdem::FdemPartition part;
  PetscCall(fdem::BuildPartition(comm, fm, owner, part, fracture ? fdem::DefaultContactReach(fm, par.contactBuffer) : 0.0));
  fdem::FdemSystem sys;
  const std::string error = sys.init(part.local, par);
  PetscCheck(error.empty(), comm, PETSC_ERR_ARG_WRONG, "%s", error.c_str());
  PetscCall(fdem::AttachPartition(part, sys));
  if (fracture)  // every tenth joint of the global numbering broken, as fdem_bench's fracture table
    for (std::size_t j = 0; j < part.globalJoint.size(); ++j)
      if (part.globalJoint[j] % 10 == 0) sys.breakJoint(j);
  for (std::size_t l = 0; l < part.local.nodes(); ++l)  // fdem_bench's velocity field, by global node
    for (int k = 0; k < 2; ++k) sys.v()[2 * l + k] = 1e-4 * std::sin(0.1 * (2 * part.globalNode[l] + k));
  double dt = 0.5 * sys.criticalTimeStep(50);  // (of the part: the smallest over the ranks)
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &dt, 1, MPI_DOUBLE, MPI_MIN, comm));
  const long steps = std::max(100L, 20000000L / static_cast<long>(fm.elements()));
  bool ok;
  for (int w = 0; w < 3; ++w) PetscCall(fdem::StepPartition(part, sys, dt, 1.0, &ok));  // (the contact list built)
  double best = INFINITY, exchangeAtBest = 0;
  for (int rep = 0; rep < 5; ++rep) {
    double wall, exchange;
    PetscCall(TimedSteps(part, sys, dt, 0, steps, false, wall, exchange));
    if (wall < best) best = wall, exchangeAtBest = exchange;
  }
  long received, sent;  // 2 x 2 doubles (x, v) per node and step
  PetscCall(ExchangeCounts(part, received, sent));
  long mine[4] = {received, sent, static_cast<long>(part.haloElements()),
                  static_cast<long>(part.local.joints.size() - part.ownedJoints)};
  long most[4];
  PetscCallMPI(MPI_Allreduce(mine, most, 4, MPI_LONG, MPI_MAX, comm));
  double finite = 1;  // the state stayed finite (a check that the run did the work)
  for (std::size_t i = 0; i < 4 * part.local.nodes(); ++i) finite *= std::isfinite(sys.state()[i]) ? 1 : 0;
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &finite, 1, MPI_DOUBLE, MPI_MIN, comm));
  PetscCall(PetscPrintf(comm, "%d,%s,%zu,%zu,%ld,%.4e,%.4g,%.3f,%ld,%ld,%.3f,%ld,%ld,%s\n", size,
                        fracture ? "fracture" : "bonded", fm.elements(), fm.joints.size(), steps, best / steps,
                        static_cast<double>(fm.elements()) * steps / best, exchangeAtBest / best, most[0], most[2],
                        static_cast<double>(most[2]) / (static_cast<double>(fm.elements()) / size), 32 * most[0],
                        32 * most[1], finite == 1 ? "finite" : "NON-FINITE"));
  PetscFunctionReturn(0);
}

// The TWC of cases/twc on one mesh: the disc at mesh size h at the hole (6 mm outside, h out to
// 27 mm), a fixed 25 mm fracture zone (the partition does not grow the zone yet), the case's
// rock, joints and contact, local damping on the bonded elements, the report's effective
// confinement of 8 MPa with the Thiem pore pressure, applied at once: the joints at the wall are
// damaged and break in the transient. The runs on any number of ranks take the same steps bit
// for bit (partition.hpp), so their times compare the same work: `steps` steps after 200 taken
// to start the transient, once (not best of five: the state moves on).
PetscErrorCode RunTwc(double h, long steps) {
  PetscFunctionBeginUser;
  MPI_Comm comm = PETSC_COMM_WORLD;
  int rank, size;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscCallMPI(MPI_Comm_size(comm, &size));
  MeshOptions mo;
  mo.kind = SceneKind::Disc;
  mo.R_w = 9.5e-3, mo.R_o = 47.5e-3, mo.h_well = h, mo.h_outer = 6e-3, mo.h_radius = 27e-3;
  Mesh mesh;
  const std::string path = "/tmp/fdem-scaling-twc-" + std::to_string(rank) + ".msh";  // (one file per rank)
  PetscCall(CreateMesh(PETSC_COMM_SELF, mo, path, mesh));
  fdem::FdemMesh fm;
  PetscCall(fdem::BuildFdemMesh(mesh, 25e-3, {"well", "outer"}, fm));
  const analytic::Elastic e;  // E 4.7 GPa, nu 0.26 (Table 3.2.3.1)
  fdem::FdemParameters par;
  par.cst = {e.G(), e.lambda(), 0.0};
  par.rho = 2580;
  par.joint = {2.35e11, 2.35e12, 0.81e6};
  par.jointLaw = fdem::JointLawChoice::Of<fdem::MunjizaMixedLaw>({});  // the TWC rock's defaults
  par.damping = fdem::Damping::Local;
  par.dampBondedOnly = true;
  par.contact = true;
  par.contactParameters.penalty = fdem::JointMatchedContactPenalty(fm, par.joint.pn);
  par.contactParameters.friction = 0.39;
  par.contactBuffer = fdem::WholeMeshContactBuffer(fm, par);
  ElasticityProblem problem;
  problem.flow.R_w = 9.5e-3, problem.flow.R_o = 47.5e-3, problem.flow.P_w = 0, problem.flow.P_o = 0.12e6;
  problem.confinement = 8e6;
  problem.convention = analytic::TractionConvention::Effective;
  fdem::FdemSystem whole;  // the loads and the time step, computed alike on every rank
  PetscCheck(whole.init(fm, par).empty(), comm, PETSC_ERR_ARG_WRONG, "init");
  PetscCall(fdem::ApplyLoads(mesh, fm, problem, whole));
  const double dt = 0.5 * whole.criticalTimeStep(200);
  std::vector<int> owner;
  PetscCall(fdem::PartitionElements(comm, fm, owner));
  fdem::FdemPartition part;
  PetscCall(fdem::BuildPartition(comm, fm, owner, part, fdem::DefaultContactReach(fm, par.contactBuffer)));
  fdem::FdemSystem sys;
  PetscCheck(sys.init(part.local, par).empty(), comm, PETSC_ERR_ARG_WRONG, "init");
  for (std::size_t l = 0; l < part.local.nodes(); ++l)
    for (int k = 0; k < 2; ++k) {
      sys.externalForce()[2 * l + k] = whole.externalForce()[2 * part.globalNode[l] + k];
      sys.constantForce()[2 * l + k] = whole.constantForce()[2 * part.globalNode[l] + k];
    }
  PetscCall(fdem::AttachPartition(part, sys));
  bool ok;
  for (long s = 1; s <= 200; ++s) {
    sys.setTime(s * dt);
    PetscCall(fdem::StepPartition(part, sys, dt, 1.0, &ok));
  }
  double wall, exchange;
  PetscCall(TimedSteps(part, sys, dt, 201, steps, true, wall, exchange));
  long received, sent, broken = 0;
  PetscCall(ExchangeCounts(part, received, sent));
  long mine[3] = {received, static_cast<long>(part.haloElements()), sent};
  for (std::size_t j = 0; j < part.globalJoint.size(); ++j) broken += part.ownsJoint[j] && sys.jointState().broken[j] == 3;
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &broken, 1, MPI_LONG, MPI_SUM, comm));
  long most[3];
  PetscCallMPI(MPI_Allreduce(mine, most, 3, MPI_LONG, MPI_MAX, comm));
  PetscCall(PetscPrintf(comm, "# twc h %g m: %zu elements (%zu in the zone), %zu joints, dt %.3g s; %ld joints broken at the end\n", h,
                        fm.elements(), static_cast<std::size_t>(std::count(fm.fractureZone.begin(), fm.fractureZone.end(), 1)),
                        fm.joints.size(), dt, broken));
  PetscCall(PetscPrintf(comm, "%d,twc,%zu,%zu,%ld,%.4e,%.4g,%.3f,%ld,%ld,%.3f,%ld,%ld,finite\n", size, fm.elements(), fm.joints.size(),
                        steps, wall / steps, static_cast<double>(fm.elements()) * steps / wall, exchange / wall, most[0],
                        most[1], static_cast<double>(most[1]) / (static_cast<double>(fm.elements()) / size), 32 * most[0],
                        32 * most[2]));
  PetscCall(DMDestroy(&mesh.dm));
  PetscFunctionReturn(0);
}

}  // namespace

int main(int argc, char** argv) {
  PetscCall(PetscInitialize(&argc, &argv, nullptr, nullptr));
  if (argc > 1 && std::string(argv[1]) == "twc") {
    PetscCall(PetscPrintf(PETSC_COMM_WORLD,
                          "ranks,case,triangles,joints,steps,wall_s_per_step,tri_steps_per_s,exchange_share,ghosts_per_rank,"
                          "halo_elements_per_rank,halo_share,bytes_received_per_step_per_rank,bytes_sent_per_step_per_rank,"
                          "state\n"));
    const double h = argc > 2 ? std::atof(argv[2]) : 1.5e-3;
    const long steps = argc > 3 ? std::atol(argv[3]) : 20000;
    PetscCheck(h > 0 && h < 9.5e-3 && steps > 0, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE,
               "fdem_scaling twc H STEPS: H %s must be a mesh size in (0, 9.5e-3) m and STEPS %s a positive count",
               argc > 2 ? argv[2] : "(default)", argc > 3 ? argv[3] : "(default)");
    PetscCall(RunTwc(h, steps));
    PetscCall(PetscFinalize());
    return 0;
  }
  const long triangles = argc > 1 ? std::atol(argv[1]) : 100000;
  PetscCheck(triangles >= 8, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE,
             "fdem_scaling TRIANGLES: %s is not a count of at least 8 triangles (or 'twc')", argc > 1 ? argv[1] : "");
  const std::string which = argc > 2 ? argv[2] : "both";
  PetscCheck(which == "bonded" || which == "fracture" || which == "both", PETSC_COMM_WORLD, PETSC_ERR_ARG_WRONG,
             "fdem_scaling TRIANGLES CASE: CASE %s is not bonded, fracture or both", which.c_str());
  const int n = static_cast<int>(std::lround(std::sqrt(triangles / 2.0)));
  const double h = 0.01;
  const fdem::FdemMesh fm = GridFdemMesh(Build(n, h), n, h);
  // What every rank holds of the whole mesh (the partition is cut from it on every rank): the
  // memory a distributed build from the DMPlex would save.
  const double wholeMeshBytes = 8.0 * fm.x0.size() + 4.0 * (fm.triangles.size() + fm.nodeVertex.size() + fm.jointElements.size()) +
                                sizeof(fdem::Joint) * fm.joints.size() + fm.fractureZone.size();
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "# the whole FdemMesh on every rank: %.0f B per triangle\n", wholeMeshBytes / fm.elements()));
  PetscCall(PetscPrintf(PETSC_COMM_WORLD,
                        "ranks,case,triangles,joints,steps,wall_s_per_step,tri_steps_per_s,exchange_share,ghosts_per_rank,"
                        "halo_elements_per_rank,halo_share,bytes_received_per_step_per_rank,bytes_sent_per_step_per_rank,"
                        "state\n"));
  if (which != "fracture") PetscCall(RunCase(fm, false));
  if (which != "bonded") PetscCall(RunCase(fm, true));
  PetscCall(PetscFinalize());
  return 0;
}
