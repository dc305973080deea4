// Run under mpiexec -n 2: the distributed Darcy solve gives the serial solution, vertex by vertex
// (matched through the mesh file's numbering), to the solver tolerance.
#include "support.hpp"

using namespace breakout;
using namespace breakout::test;

namespace {

struct Solution {
  std::vector<double> p;  // by natural vertex index (rank 0)
  double intoWell = 0;
};

Solution SolveOn(MPI_Comm comm, const char* name, const std::vector<std::pair<std::string, std::string>>& solver) {
  Solution s;
  MeshOptions mo = Annulus(0.1, 0);
  mo.h_outer = 0.3;
  auto mesh = MakeMesh(comm, mo, name);
  EXPECT_TRUE(mesh);
  if (!mesh) return s;
  PermeabilityOptions po;
  po.kind = PermeabilityKind::LogNormal;
  po.sigmaLnK = 1.5;
  po.correlationLength = 0.5;
  const auto k = MakePermeability(*mesh, po);
  SolverOptions scoped(solver);
  DarcyOptions o;
  DarcySolver darcy;
  EXPECT_EQ(darcy.setup(*mesh, o, k), 0);
  EXPECT_EQ(darcy.solve(), 0);
  DarcyFluxes f;
  EXPECT_EQ(darcy.computeFluxes(f), 0);
  s.intoWell = f.intoWell;
  std::vector<double> local;
  EXPECT_EQ(darcy.vertexPressure(local), 0);
  // Gather (natural index, p) on rank 0.
  int size, rank;
  MPI_Comm_size(comm, &size);
  MPI_Comm_rank(comm, &rank);
  std::vector<double> rec;
  for (size_t v = 0; v < local.size(); ++v) rec.insert(rec.end(), {static_cast<double>(mesh->naturalVertex[v]), local[v]});
  int n = static_cast<int>(rec.size());
  std::vector<int> counts(size), displs(size, 0);
  MPI_Gather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, comm);
  for (int r = 1; r < size; ++r) displs[r] = displs[r - 1] + counts[r - 1];
  std::vector<double> all(rank == 0 ? displs[size - 1] + counts[size - 1] : 0);
  MPI_Gatherv(rec.data(), n, MPI_DOUBLE, all.data(), counts.data(), displs.data(), MPI_DOUBLE, 0, comm);
  if (rank == 0) {
    s.p.assign(mesh->globalVertices, NAN);
    for (size_t i = 0; i < all.size(); i += 2) s.p[static_cast<size_t>(all[i])] = all[i + 1];
  }
  PetscInt cStart, cEnd;
  DMPlexGetHeightStratum(mesh->dm, 0, &cStart, &cEnd);
  EXPECT_GT(cEnd - cStart, 0) << "every rank owns part of the mesh";
  return s;
}

void Compare(const std::vector<std::pair<std::string, std::string>>& solver, double tol,
             const std::vector<std::pair<std::string, std::string>>& serialSolver = {}) {
  int rank, size;
  MPI_Comm_rank(PETSC_COMM_WORLD, &rank);
  MPI_Comm_size(PETSC_COMM_WORLD, &size);
  ASSERT_EQ(size, 2) << "run with mpiexec -n 2";
  const Solution parallel = SolveOn(PETSC_COMM_WORLD, "mpi-parallel", solver);
  if (rank != 0) return;
  const Solution serial = SolveOn(PETSC_COMM_SELF, "mpi-serial", serialSolver.empty() ? solver : serialSolver);
  ASSERT_EQ(parallel.p.size(), serial.p.size());
  double diff = 0;
  for (size_t i = 0; i < serial.p.size(); ++i) {
    ASSERT_FALSE(std::isnan(parallel.p[i])) << "vertex " << i << " missing from the distributed mesh";
    diff = std::max(diff, std::fabs(parallel.p[i] - serial.p[i]));
  }
  const double range = 1e6;
  std::printf("2 ranks vs 1 (%s): max |p_2 - p_1| / dP = %.2e, Q_well %.10g vs %.10g\n",
              solver.empty() ? "MUMPS" : (solver[0].first + " " + solver[0].second).c_str(), diff / range, parallel.intoWell, serial.intoWell);
  EXPECT_LT(diff / range, tol);
  EXPECT_NEAR(parallel.intoWell / serial.intoWell, 1.0, tol * 10);
}

}  // namespace

TEST(TwoRanks, DirectSolverGivesTheSerialSolution) { Compare({}, 1e-11); }

TEST(TwoRanks, CgGamgGivesTheSerialSolutionToTolerance) {
  Compare({{"-darcy_ksp_type", "cg"}, {"-darcy_pc_type", "gamg"}, {"-darcy_ksp_rtol", "1e-12"}}, 1e-8);
}

TEST(TwoRanks, P1AssemblyOnTwoRanksMatchesPetscFeAssemblyOnOne) {
  Compare({{"-darcy_assembly", "p1"}}, 1e-11, {{"-darcy_assembly", "fem"}});
}
