// The partitioned FDEM step (physics/fdem/partition.hpp) on the benchmark grid: run it under
// mpiexec -n 1, 2, ... (bench/fdem_scaling.py runs the rank counts back to back and prints the
// efficiencies). Prints one CSV line per case: the wall time per step (the slowest rank, best of
// five), triangle-steps per second over all ranks, the ghost exchange's share of the step, the
// ghosts and the halo per rank, and the bytes each rank sends and receives per step.
// Usage: fdem_scaling TRIANGLES [bonded|fracture|both]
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
#include "physics/fdem/laws/munjiza_mixed.hpp"
#include "physics/fdem/partition.hpp"
#include "physics/fdem/system.hpp"

using namespace breakout;
using namespace breakout::bench;

namespace {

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
  fdem::AttachPartition(part, sys);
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
    double exchange = 0;
    PetscCallMPI(MPI_Barrier(comm));
    const double t0 = MPI_Wtime();
    for (long s = 0; s < steps; ++s) {
      std::size_t bad;
      bool nonFinite;
      sys.step(dt, 1.0, &bad, &nonFinite);  // (StepPartition's two parts, timed apart)
      const double e0 = MPI_Wtime();
      PetscCall(fdem::ExchangeGhosts(part, sys.state()));
      exchange += MPI_Wtime() - e0;
    }
    double wall = MPI_Wtime() - t0;
    PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &wall, 1, MPI_DOUBLE, MPI_MAX, comm));
    PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &exchange, 1, MPI_DOUBLE, MPI_MAX, comm));
    if (wall < best) best = wall, exchangeAtBest = exchange;
  }
  // Per rank: ghosts received; nodes sent (the degree of its roots: a node goes once to every
  // rank that holds it as a ghost); 2 x 2 doubles (x, v) per node and step.
  const PetscInt* degree = nullptr;
  PetscCall(PetscSFComputeDegreeBegin(part.ghosts, &degree));
  PetscCall(PetscSFComputeDegreeEnd(part.ghosts, &degree));
  long sent = 0;
  for (std::size_t i = 0; i < part.ownedNodes; ++i) sent += degree[i];
  long mine[4] = {static_cast<long>(part.ghostNodes()), sent, static_cast<long>(part.haloElements()),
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

}  // namespace

int main(int argc, char** argv) {
  PetscCall(PetscInitialize(&argc, &argv, nullptr, nullptr));
  const long triangles = argc > 1 ? std::atol(argv[1]) : 100000;
  const std::string which = argc > 2 ? argv[2] : "both";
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
