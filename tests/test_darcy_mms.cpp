// Manufactured solution with a smooth, spatially varying permeability on the annulus:
//   p(x, y) = P (1 + a sin(2x) cos(1.5y)),     k(x, y) = k0 exp(b sin(x) cos(y)),
// source s = -div(k grad p / mu) = -(grad k . grad p + k lap p) / mu, Dirichlet data = p on both
// walls. Expected L2 orders: 2 for P1 and 3 for P2.
// breakout stores k per cell (P0, sampled at the centroid). With P1 that is a midpoint rule for
// the coefficient and keeps order 2; with P2 it limits the order to 2, so the P2 test evaluates
// k at the quadrature points through replacement flux kernels, and a third test records the
// P0-limited order so that the limit is documented by a measurement.
#include "support.hpp"

using namespace breakout;
using namespace breakout::test;

namespace {

constexpr double P = 1e6, A = 0.3, K0 = 1e-13, B = 0.5, MU = 1e-3;

double Pressure(double x, double y) { return P * (1 + A * std::sin(2 * x) * std::cos(1.5 * y)); }
void Gradient(double x, double y, double g[2]) {
  g[0] = P * A * 2 * std::cos(2 * x) * std::cos(1.5 * y);
  g[1] = -P * A * 1.5 * std::sin(2 * x) * std::sin(1.5 * y);
}
double Laplacian(double x, double y) { return -P * A * (4 + 2.25) * std::sin(2 * x) * std::cos(1.5 * y); }
double Perm(double x, double y) { return K0 * std::exp(B * std::sin(x) * std::cos(y)); }
void PermGradient(double x, double y, double g[2]) {
  const double k = Perm(x, y);
  g[0] = k * B * std::cos(x) * std::cos(y);
  g[1] = -k * B * std::sin(x) * std::sin(y);
}

PetscErrorCode Exact(PetscInt, PetscReal, const PetscReal x[], PetscInt, PetscScalar* u, void*) {
  u[0] = Pressure(x[0], x[1]);
  return 0;
}

// f0 = -s = (grad k . grad p + k lap p) / mu
void Source(PetscInt, PetscInt, PetscInt, const PetscInt[], const PetscInt[], const PetscScalar[], const PetscScalar[],
            const PetscScalar[], const PetscInt[], const PetscInt[], const PetscScalar[], const PetscScalar[],
            const PetscScalar[], PetscReal, const PetscReal x[], PetscInt, const PetscScalar constants[],
            PetscScalar f0[]) {
  double gp[2], gk[2];
  Gradient(x[0], x[1], gp);
  PermGradient(x[0], x[1], gk);
  f0[0] = (gk[0] * gp[0] + gk[1] * gp[1] + Perm(x[0], x[1]) * Laplacian(x[0], x[1])) / PetscRealPart(constants[0]);
}

// Flux kernels with k evaluated at the quadrature point.
void FluxPointwiseK(PetscInt dim, PetscInt, PetscInt, const PetscInt[], const PetscInt uOff_x[], const PetscScalar[],
                    const PetscScalar[], const PetscScalar u_x[], const PetscInt[], const PetscInt[],
                    const PetscScalar[], const PetscScalar[], const PetscScalar[], PetscReal, const PetscReal x[],
                    PetscInt, const PetscScalar constants[], PetscScalar f1[]) {
  const double k = Perm(x[0], x[1]) / PetscRealPart(constants[0]);
  for (PetscInt d = 0; d < dim; ++d) f1[d] = k * u_x[uOff_x[0] + d];
}
void FluxJacobianPointwiseK(PetscInt dim, PetscInt, PetscInt, const PetscInt[], const PetscInt[], const PetscScalar[],
                            const PetscScalar[], const PetscScalar[], const PetscInt[], const PetscInt[],
                            const PetscScalar[], const PetscScalar[], const PetscScalar[], PetscReal, PetscReal,
                            const PetscReal x[], PetscInt, const PetscScalar constants[], PetscScalar g3[]) {
  const double k = Perm(x[0], x[1]) / PetscRealPart(constants[0]);
  for (PetscInt i = 0; i < dim; ++i)
    for (PetscInt j = 0; j < dim; ++j) g3[i * dim + j] = i == j ? k : 0.0;
}

std::vector<double> Study(int degree, bool pointwiseK, int levels) {
  std::vector<double> errors;
  for (int level = 0; level < levels; ++level) {
    const double t0 = WallTime();
    auto mesh = MakeMesh(PETSC_COMM_WORLD, Annulus(0.4, level, degree), "mms");
    EXPECT_TRUE(mesh);
    if (!mesh) return errors;
    PermeabilityField k;  // per cell, sampled at the centroid
    const auto c = CellCentroids(*mesh);
    for (size_t i = 0; i < c.size() / 2; ++i) {
      const double v = Perm(c[2 * i], c[2 * i + 1]);
      k.scalar.push_back(v);
      k.tensor.insert(k.tensor.end(), {v, v, 0.0});
    }
    DarcyOptions o;
    o.degree = degree;
    o.mu = MU;
    DarcySolver darcy;
    darcy.setDirichletFunction(Exact, nullptr);
    darcy.setSourceKernel(Source);
    if (pointwiseK) darcy.setFluxKernels(FluxPointwiseK, FluxJacobianPointwiseK);
    EXPECT_EQ(darcy.setup(*mesh, o, k), 0);
    EXPECT_EQ(darcy.solve(), 0);
    double rel, norm;
    EXPECT_EQ(darcy.l2Error(Exact, nullptr, rel, norm), 0);
    errors.push_back(rel);
    PetscPrintf(PETSC_COMM_WORLD, "MMS P%d (k %s): level %d, %" PetscInt_FMT " cells, %" PetscInt_FMT
                " dofs, L2 rel. error %.4e, order %s, %.2f s\n", degree, pointwiseK ? "at quadrature points" : "per cell",
                level, mesh->globalCells, darcy.globalDofs(), rel,
                level ? std::to_string(Order(errors[level - 1], rel)).substr(0, 4).c_str() : "-", WallTime() - t0);
  }
  return errors;
}

}  // namespace

TEST(ManufacturedSolution, P1WithPerCellPermeabilityIsSecondOrder) {
  const auto e = Study(1, false, 5);
  ASSERT_EQ(e.size(), 5u);
  for (size_t i = 2; i < e.size(); ++i) EXPECT_NEAR(Order(e[i - 1], e[i]), 2.0, 0.15) << "refinement " << i;
}

TEST(ManufacturedSolution, P2WithSmoothPermeabilityIsThirdOrder) {
  const auto e = Study(2, true, 4);
  ASSERT_EQ(e.size(), 4u);
  for (size_t i = 2; i < e.size(); ++i) EXPECT_NEAR(Order(e[i - 1], e[i]), 3.0, 0.2) << "refinement " << i;
}

TEST(ManufacturedSolution, P2WithPerCellPermeabilityIsLimitedToSecondOrder) {
  const auto e = Study(2, false, 4);
  ASSERT_EQ(e.size(), 4u);
  EXPECT_NEAR(Order(e[2], e[3]), 2.0, 0.3) << "a P0 coefficient limits P2 to second order";
}
