// Hard cases for the Darcy solve: a 1e6 permeability contrast between two layers, a thin
// high-permeability channel, a log-normal field with sigma_lnk = 3. Each must converge with
// MUMPS and with CG + AMG (GAMG and hypre BoomerAMG, iterations printed); with the direct
// solver the mass balance closes to 1e-10, and P1 obeys the discrete maximum principle
// (P_w <= p <= P_o within 1e-9 of the range).
#include <algorithm>

#include "support.hpp"

using namespace breakout;
using namespace breakout::test;

namespace {

struct Result {
  std::vector<double> p;
  DarcyFluxes flux;
  DarcySolveInfo info;
};

Result Solve(const Mesh& mesh, const PermeabilityField& k, const std::vector<std::pair<std::string, std::string>>& solver) {
  SolverOptions scoped(solver);
  DarcyOptions o;
  DarcySolver darcy;
  Result r;
  EXPECT_EQ(darcy.setup(mesh, o, k), 0);
  EXPECT_EQ(darcy.solve(), 0);
  EXPECT_EQ(darcy.computeFluxes(r.flux), 0);
  EXPECT_EQ(darcy.vertexPressure(r.p), 0);
  r.info = darcy.info();
  return r;
}

void Check(const char* name, const PermeabilityOptions& po) {
  MeshOptions mo = Annulus(0.05, 0);
  mo.h_outer = 0.12;
  auto mesh = MakeMesh(PETSC_COMM_WORLD, mo, "hard");
  ASSERT_TRUE(mesh);
  const auto k = MakePermeability(*mesh, po);
  double kmin = *std::min_element(k.scalar.begin(), k.scalar.end());
  double kmax = *std::max_element(k.scalar.begin(), k.scalar.end());
  const DarcyOptions defaults;
  const double range = defaults.P_o - defaults.P_w;

  const Result direct = Solve(*mesh, k, {});
  EXPECT_GT(direct.info.reason, 0);
  EXPECT_LT(direct.flux.massBalance, 1e-10) << name;
  const double pmin = *std::min_element(direct.p.begin(), direct.p.end());
  const double pmax = *std::max_element(direct.p.begin(), direct.p.end());
  EXPECT_GE(pmin, defaults.P_w - 1e-9 * range) << name << ": discrete maximum principle (minimum)";
  EXPECT_LE(pmax, defaults.P_o + 1e-9 * range) << name << ": discrete maximum principle (maximum)";
  PetscPrintf(PETSC_COMM_WORLD,
              "%s: %" PetscInt_FMT " cells, k %.3g..%.3g (contrast %.3g); MUMPS: Q_well %.6g, mass balance %.2e, "
              "p range [%.3e, %.6e] Pa\n",
              name, mesh->globalCells, kmin, kmax, kmax / kmin, direct.flux.intoWell, direct.flux.massBalance, pmin, pmax);

  // breakout's P1 assembly (the default here) against PETSc's generic FE assembly.
  const Result fem = Solve(*mesh, k, {{"-darcy_assembly", "fem"}});
  double femDiff = 0;
  for (size_t i = 0; i < fem.p.size(); ++i) femDiff = std::max(femDiff, std::fabs(fem.p[i] - direct.p[i]));
  EXPECT_LT(femDiff / range, 1e-10) << name << ": P1 kernel against PetscFE assembly";
  EXPECT_NEAR(fem.flux.intoWell / direct.flux.intoWell, 1.0, 1e-10);

  for (const char* pc : {"gamg", "hypre"}) {
    const Result it = Solve(*mesh, k, {{"-darcy_ksp_type", "cg"}, {"-darcy_pc_type", pc}, {"-darcy_ksp_rtol", "1e-12"}});
    EXPECT_GT(it.info.reason, 0) << name << " with CG + " << pc;
    double diff = 0;
    for (size_t i = 0; i < it.p.size(); ++i) diff = std::max(diff, std::fabs(it.p[i] - direct.p[i]));
    EXPECT_LT(diff / range, 1e-6) << name << " with CG + " << pc << " against MUMPS";
    PetscPrintf(PETSC_COMM_WORLD, "%s: CG + %s: %" PetscInt_FMT " iterations (%s), max |p - p_MUMPS| / dP = %.2e, "
                "mass balance %.2e\n",
                name, pc, it.info.iterations, KSPConvergedReasons[it.info.reason], diff / range, it.flux.massBalance);
  }
}

}  // namespace

TEST(DarcyHardCases, TwoLayersWithContrast1e6) {
  PermeabilityOptions po;
  po.kind = PermeabilityKind::Layers;
  po.layerBounds = {0.0};
  po.layerValues = {1e-16, 1e-10};
  Check("two layers", po);
}

TEST(DarcyHardCases, ThinHighPermeabilityChannel) {
  PermeabilityOptions po;
  po.kind = PermeabilityKind::Layers;
  po.layerAngleDeg = 30;  // a channel 0.1 m wide through the well, inclined at 30 degrees
  po.layerBounds = {-0.05, 0.05};
  po.layerValues = {1e-15, 1e-11, 1e-15};
  Check("channel", po);
}

TEST(DarcyHardCases, LogNormalSigma3) {
  PermeabilityOptions po;
  po.kind = PermeabilityKind::LogNormal;
  po.k = 1e-13;
  po.sigmaLnK = 3.0;
  po.correlationLength = 0.3;
  po.seed = 7;
  Check("log-normal sigma 3", po);
}
