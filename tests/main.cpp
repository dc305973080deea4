// GoogleTest main with PETSc (and MPI) initialised once per process.
#include <gtest/gtest.h>
#include <petscsys.h>

#include <cstdio>

#include "breakout/util.hpp"
#include "support.hpp"

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  breakout::QuietHwlocGlProbe();
  if (PetscInitialize(&argc, &argv, nullptr, nullptr)) return 1;
  int rank = 0;
  MPI_Comm_rank(PETSC_COMM_WORLD, &rank);
  if (rank != 0) {  // one report, from rank 0
    auto& listeners = ::testing::UnitTest::GetInstance()->listeners();
    delete listeners.Release(listeners.default_result_printer());
  }
  const int result = RUN_ALL_TESTS();
  // Leave nothing behind in /tmp unless a failure needs it looked at.
  const std::string& dir = breakout::test::TempDirSlot();
  int worst = result;  // every rank is done with the folder, and a failure on any rank keeps it
  MPI_Allreduce(&result, &worst, 1, MPI_INT, MPI_MAX, PETSC_COMM_WORLD);
  if (rank == 0 && !dir.empty()) {
    if (worst == 0)
      breakout::RemoveTree(dir);
    else
      std::fprintf(stderr, "test files kept in %s\n", dir.c_str());
  }
  PetscFinalize();
  return result;
}
