// Thiem verification (report 1.2.1): the Darcy solve on the annulus against the exact radial
// solution, on uniform refinements of one gmsh mesh (gmsh splits each triangle in four and puts
// the new boundary nodes on the circles).
//
// Expected orders for a smooth solution: ||p - p_h||_L2 = O(h^(q+1)) for degree q, i.e. 2 (P1)
// and 3 (P2, with curved isoparametric cells; straight cells would stall near 2 because the
// P2 mid-edge nodes would sit off the circle). The consistent flux converges at least as fast.
#include <cstdio>

#include "physics/analytic/thiem.hpp"
#include "support.hpp"

using namespace breakout;
using namespace breakout::test;

namespace {

struct Level {
  PetscInt cells;
  PetscInt dofs;
  double l2, flowError, seconds;
};

// Every vertex of 'well' and 'outer' lies on its circle.
double MaxBoundaryDeviation(const Mesh& mesh) {
  double worst = 0;
  PetscInt vStart, vEnd;
  DMPlexGetDepthStratum(mesh.dm, 0, &vStart, &vEnd);
  const char* names[2] = {"well", "outer"};
  const double radius[2] = {mesh.geometry.R_w, mesh.geometry.R_o};
  for (int i = 0; i < 2; ++i) {
    DMLabel label;
    DMGetLabel(mesh.dm, names[i], &label);
    for (PetscInt v = vStart; v < vEnd; ++v) {
      PetscInt value;
      DMLabelGetValue(label, v, &value);
      if (value < 0) continue;
      const double r = std::hypot(mesh.vertexXY[2 * (v - vStart)], mesh.vertexXY[2 * (v - vStart) + 1]);
      worst = std::max(worst, std::fabs(r - radius[i]) / radius[i]);
    }
  }
  return worst;
}

std::vector<Level> Study(int degree, int levels, double h0) {
  std::vector<Level> out;
  analytic::Thiem thiem;  // R_w 0.5, R_o 3, P_w 0, P_o 1 MPa, k 1e-13, mu 1e-3
  for (int level = 0; level < levels; ++level) {
    const double t0 = WallTime();
    auto mesh = MakeMesh(PETSC_COMM_WORLD, Annulus(h0, level, degree), "thiem");
    EXPECT_TRUE(mesh);
    if (!mesh) return out;
    EXPECT_LT(MaxBoundaryDeviation(*mesh), 1e-12) << "refined boundary vertices must lie on the circles";
    PermeabilityOptions po;
    po.k = thiem.k;
    auto k = MakePermeability(*mesh, po);
    DarcyOptions o;
    o.degree = degree;
    DarcySolver darcy;
    EXPECT_EQ(darcy.setup(*mesh, o, k), 0);
    EXPECT_EQ(darcy.solve(), 0);
    double rel, norm;
    EXPECT_EQ(darcy.l2Error(analytic::Thiem::Pressure, &thiem, rel, norm), 0);
    DarcyFluxes f;
    EXPECT_EQ(darcy.computeFluxes(f), 0);
    EXPECT_LT(f.massBalance, 1e-10);
    out.push_back({mesh->globalCells, darcy.globalDofs(), rel, std::fabs(f.intoWell / thiem.flowRate() - 1.0),
                   WallTime() - t0});
  }
  PetscPrintf(PETSC_COMM_WORLD, "Thiem P%d: level  cells    dofs      L2 rel. error  order  flow error  order  time[s]\n", degree);
  for (size_t i = 0; i < out.size(); ++i) {
    const double o1 = i ? Order(out[i - 1].l2, out[i].l2) : NAN, o2 = i ? Order(out[i - 1].flowError, out[i].flowError) : NAN;
    PetscPrintf(PETSC_COMM_WORLD, "          %5zu %7" PetscInt_FMT " %8" PetscInt_FMT "  %12.4e  %5.2f  %10.3e  %5.2f  %6.2f\n", i,
                out[i].cells, out[i].dofs, out[i].l2, o1, out[i].flowError, o2, out[i].seconds);
  }
  return out;
}

}  // namespace

TEST(Thiem, P1ConvergesAtSecondOrderAndFlowRateMatches) {
  const auto levels = Study(1, 5, 0.4);
  ASSERT_EQ(levels.size(), 5u);
  for (size_t i = 2; i < levels.size(); ++i)
    EXPECT_NEAR(Order(levels[i - 1].l2, levels[i].l2), 2.0, 0.15) << "refinement " << i;
  EXPECT_LT(levels.back().flowError, 1e-3) << "flow rate against 2 pi k (P_o - P_w) / (mu ln(R_o/R_w))";
}

TEST(Thiem, P2ConvergesAtThirdOrderOnCurvedCells) {
  const auto levels = Study(2, 5, 0.6);  // 4 refinements
  ASSERT_EQ(levels.size(), 5u);
  for (size_t i = 2; i < levels.size(); ++i)
    EXPECT_NEAR(Order(levels[i - 1].l2, levels[i].l2), 3.0, 0.2) << "refinement " << i;
  EXPECT_LT(levels.back().flowError, 1e-4);
}

// Natural condition: an inflow flux q on 'outer' and p = P_w on 'well'. Radial exact solution
//   p(r) = P_w + (q R_o mu / k) ln(r / R_w),   flow into the well Q = 2 pi R_o q.
// The discrete inflow is q times the length of the straight outer edges, and it must reach the
// well to the solver tolerance.
namespace {
struct RadialInflow {
  double q = 1e-6, R_w = 0.5, R_o = 3.0, k = 1e-13, mu = 1e-3, P_w = 0;
  static PetscErrorCode Pressure(PetscInt, PetscReal, const PetscReal x[], PetscInt, PetscScalar* u, void* ctx) {
    const auto* s = static_cast<const RadialInflow*>(ctx);
    u[0] = s->P_w + s->q * s->R_o * s->mu / s->k * std::log(std::hypot(x[0], x[1]) / s->R_w);
    return 0;
  }
};
}  // namespace

TEST(Thiem, PrescribedInflowOnOuterBoundaryIsSecondOrderAndBalances) {
  RadialInflow exact;
  std::vector<double> errors;
  for (int level = 0; level < 4; ++level) {
    auto mesh = MakeMesh(PETSC_COMM_WORLD, Annulus(0.4, level), "inflow");
    ASSERT_TRUE(mesh);
    PermeabilityOptions po;
    po.k = exact.k;
    const auto k = MakePermeability(*mesh, po);
    DarcyOptions o;
    o.fluxLabel = "outer";
    o.flux = exact.q;
    DarcySolver darcy;
    ASSERT_PETSC(darcy.setup(*mesh, o, k));
    ASSERT_PETSC(darcy.solve());
    DarcyFluxes f;
    ASSERT_PETSC(darcy.computeFluxes(f));
    double rel, norm;
    ASSERT_PETSC(darcy.l2Error(RadialInflow::Pressure, &exact, rel, norm));
    errors.push_back(rel);
    PetscPrintf(PETSC_COMM_WORLD, "inflow on 'outer': level %d, L2 rel. error %.4e, Q_well %.8g, q|G| %.8g, 2 pi R_o q %.8g, "
                "mass balance %.2e\n", level, rel, f.intoWell, f.inNeumann, 2 * M_PI * exact.R_o * exact.q, f.massBalance);
    EXPECT_LT(f.massBalance, 1e-10);
    EXPECT_NEAR(f.inNeumann / (2 * M_PI * exact.R_o * exact.q), 1.0, 0.01) << "polygon perimeter vs circle";
  }
  EXPECT_NEAR(Order(errors[2], errors[3]), 2.0, 0.15);
}
