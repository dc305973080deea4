// Shared helpers for breakout's GoogleTest suites: a PETSc-aware main, temporary folders,
// meshes and Darcy solves built from option structs (no options database needed).
#pragma once
#include <gtest/gtest.h>
#include <petscsys.h>
#include <unistd.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "physics/darcy/darcy.hpp"
#include "breakout/mesh.hpp"
#include "physics/darcy/permeability.hpp"
#include "breakout/util.hpp"

namespace breakout::test {

// PETSc calls inside a test: a non-zero error code fails the test where it happened.
#define ASSERT_PETSC(call) ASSERT_EQ((call), 0) << #call

// The folder this test process writes its meshes and runs into, created on first use;
// tests/main.cpp removes it when every test passed (kept, and named, when one failed).
inline std::string& TempDirSlot() {
  static std::string dir;
  return dir;
}

inline std::string TempDir() {
  std::string& dir = TempDirSlot();
  if (dir.empty()) {
    int rank = 0;
    MPI_Comm_rank(PETSC_COMM_WORLD, &rank);
    long pid = rank == 0 ? static_cast<long>(getpid()) : 0;
    MPI_Bcast(&pid, 1, MPI_LONG, 0, PETSC_COMM_WORLD);
    dir = "/tmp/breakout-test-" + std::to_string(pid);
    if (rank == 0) MakeDirs(dir);
    MPI_Barrier(PETSC_COMM_WORLD);
  }
  return dir;
}

// An annulus R_w = 0.5, R_o = 3 (report 3.5) with element size h (uniform), refined `refine` times.
inline MeshOptions Annulus(double h, int refine, int order = 1) {
  MeshOptions o;
  o.kind = SceneKind::Disc;
  o.R_w = 0.5;
  o.R_o = 3.0;
  o.h_well = h;
  o.h_outer = h;
  o.refine = refine;
  o.order = order;
  return o;
}

inline std::unique_ptr<Mesh> MakeMesh(MPI_Comm comm, const MeshOptions& o, const std::string& name) {
  auto mesh = std::make_unique<Mesh>();
  int rank = 0;
  MPI_Comm_rank(comm, &rank);
  const std::string path = TempDir() + "/" + name + "-r" + std::to_string(rank) + ".msh";
  if (CreateMesh(comm, o, path, *mesh) != 0) return nullptr;
  return mesh;
}

inline PermeabilityField MakePermeability(const Mesh& mesh, const PermeabilityOptions& o) {
  PermeabilityField k;
  EXPECT_EQ(BuildPermeability(mesh, o, k), 0);
  return k;
}

// Sets PETSc options for the Darcy solver (prefix darcy_) for the duration of a scope.
class SolverOptions {
 public:
  explicit SolverOptions(const std::vector<std::pair<std::string, std::string>>& opts) : opts_(opts) {
    for (const auto& [k, v] : opts_) PetscOptionsSetValue(nullptr, k.c_str(), v.empty() ? nullptr : v.c_str());
  }
  ~SolverOptions() {
    for (const auto& kv : opts_) PetscOptionsClearValue(nullptr, kv.first.c_str());
  }

 private:
  std::vector<std::pair<std::string, std::string>> opts_;
};

inline double Order(double coarseError, double fineError) { return std::log2(coarseError / fineError); }

}  // namespace breakout::test
