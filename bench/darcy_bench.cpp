// Darcy benchmark, breakout's path: P1 on the Thiem annulus (R_w 0.5 m, R_o 3 m) at one mesh
// level, for MUMPS, CG+GAMG and CG+hypre. Prints one CSV line per solver:
//   impl,solver,level,cells,unknowns,mesh_s,matrix_s,assembly_s,solve_s,resolve_s,l2_error,iterations,rss_bytes_per_unknown
// "resolve" is the re-solve after the permeability changed (assembly + solve, the matrix and its
// structure kept), the operation the coupled runs repeat. Also writes the mesh and the changed
// permeability (HDF5) so that bench/darcy_baseline solves exactly the same problems.
// Usage: darcy_bench -bench_level L [-bench_h0 0.17] [-bench_dir DIR]
#include <sys/resource.h>

#include <cstdio>

#include "physics/darcy/darcy.hpp"
#include "breakout/output.hpp"
#include "breakout/util.hpp"
#include "physics/analytic/thiem.hpp"

using namespace breakout;

namespace {

double EventSeconds(const char* name) {
  PetscLogEvent id;
  PetscEventPerfInfo info;
  PetscLogEventGetId(name, &id);
  PetscLogEventGetPerfInfo(PETSC_DETERMINE, id, &info);
  return info.time;
}

double PeakRssBytes() {
  rusage u;
  getrusage(RUSAGE_SELF, &u);
  return 1024.0 * static_cast<double>(u.ru_maxrss);
}

}  // namespace

int main(int argc, char** argv) {
  PetscCall(PetscInitialize(&argc, &argv, nullptr, nullptr));
  PetscCall(PetscLogDefaultBegin());
  PetscInt level = 0;
  PetscReal h0 = 0.17;
  char dir[PETSC_MAX_PATH_LEN] = "bench/out";
  PetscOptionsBegin(PETSC_COMM_WORLD, "bench_", "Darcy benchmark", "");
  PetscCall(PetscOptionsInt("-level", "Uniform refinements of the base mesh", "", level, &level, nullptr));
  PetscCall(PetscOptionsReal("-h0", "Element size of the base mesh [m]", "", h0, &h0, nullptr));
  PetscCall(PetscOptionsString("-dir", "Folder for the mesh and permeability files", "", dir, dir, sizeof dir, nullptr));
  PetscOptionsEnd();
  MakeDirs(dir);
  char h0name[32];
  std::snprintf(h0name, sizeof h0name, "%g", h0);
  const std::string tag = std::string(dir) + "/level" + std::to_string(level) + "-h" + h0name;

  double t0 = WallTime();
  MeshOptions mo;
  mo.h_well = mo.h_outer = h0;
  mo.refine = static_cast<int>(level);
  Mesh mesh;
  PetscCall(CreateMesh(PETSC_COMM_WORLD, mo, tag + ".msh", mesh));
  const double meshSeconds = WallTime() - t0;

  analytic::Thiem thiem;
  PermeabilityOptions po;
  po.k = thiem.k;
  PermeabilityField k, changed;
  PetscCall(BuildPermeability(mesh, po, k));
  // The changed field: a log-normal perturbation (sigma 1), as after damage.
  po.kind = PermeabilityKind::LogNormal;
  po.sigmaLnK = 1.0;
  po.correlationLength = 0.3;
  PetscCall(BuildPermeability(mesh, po, changed));
  PetscCall(WriteHdf5Xdmf(mesh, {}, {{"permeability", 1, changed.scalar}}, tag + "-k.h5", tag + "-k.xmf", "k.h5"));

  const std::vector<std::pair<std::string, std::vector<const char*>>> solvers = {
      {"mumps", {"-darcy_ksp_type", "preonly", "-darcy_pc_type", "lu", "-darcy_pc_factor_mat_solver_type", "mumps"}},
      {"gamg", {"-darcy_ksp_type", "cg", "-darcy_pc_type", "gamg"}},
      {"hypre", {"-darcy_ksp_type", "cg", "-darcy_pc_type", "hypre"}}};
  for (const auto& [name, opts] : solvers) {
    for (size_t i = 0; i < opts.size(); i += 2) PetscCall(PetscOptionsSetValue(nullptr, opts[i], opts[i + 1]));
    PetscCall(PetscOptionsSetValue(nullptr, "-darcy_ksp_rtol", "1e-8"));
    DarcySolver darcy;
    DarcyOptions o;
    PetscCall(darcy.setup(mesh, o, k));
    const double j0 = EventSeconds("SNESJacobianEval") + EventSeconds("SNESFunctionEval"), s0 = EventSeconds("KSPSolve");
    PetscCall(darcy.solve());
    const double assembly = EventSeconds("SNESJacobianEval") + EventSeconds("SNESFunctionEval") - j0;
    const double solve = EventSeconds("KSPSolve") - s0;
    double rel, norm;
    PetscCall(darcy.l2Error(analytic::Thiem::Pressure, &thiem, rel, norm));
    // Re-solve after k changed: assembly + solve (+ preconditioner set-up), timed as a whole.
    PetscCall(darcy.setPermeability(changed));
    t0 = WallTime();
    PetscCall(darcy.solve());
    const double resolve = WallTime() - t0;
    PetscCall(PetscPrintf(PETSC_COMM_WORLD, "breakout,%s,%" PetscInt_FMT ",%" PetscInt_FMT ",%" PetscInt_FMT
                          ",%.4g,%.4g,%.4g,%.4g,%.4g,%.4e,%" PetscInt_FMT ",%.1f\n",
                          name.c_str(), level, mesh.globalCells, darcy.globalDofs(), meshSeconds,
                          darcy.matrixCreationSeconds(), assembly, solve, resolve, rel, darcy.info().iterations,
                          PeakRssBytes() / darcy.globalDofs()));
    for (size_t i = 0; i < opts.size(); i += 2) PetscCall(PetscOptionsClearValue(nullptr, opts[i]));
  }
  PetscCall(PetscFinalize());
  return 0;
}
