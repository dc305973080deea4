// Permeability fields: the log-normal random field's statistics, the HDF5 layout round trip,
// regions (against the exact two-ring radial solution), layers, inclusions, anisotropy.
#include <hdf5.h>

#include <numeric>

#include "breakout/output.hpp"
#include "support.hpp"

using namespace breakout;
using namespace breakout::test;

namespace {
std::string Source(const std::string& rel) { return std::string(BREAKOUT_SOURCE_DIR) + "/" + rel; }
}  // namespace

// Sample ln k on a 100 l x 100 l grid (spacing l/2) for 8 seeds. For a Gaussian covariance the
// spatial mean of one realisation over an area A has a standard deviation of about
// sigma sqrt(pi l^2 / A) (here 0.018 sigma); the variance and the correlation at lag l have
// relative standard deviations of about sqrt(2 pi l^2 / A) (0.025). Averaged over 8 seeds these
// shrink by sqrt(8); the tolerances are 4 of those standard deviations.
TEST(LogNormalField, SampleMeanVarianceAndCorrelationLengthMatchTheRequest) {
  const double kg = 1e-13, sigma = 1.5, l = 0.2;
  const int n = 200, seeds = 8;
  const double dx = l / 2, A = (n * dx) * (n * dx);
  const double sdMean = sigma * std::sqrt(M_PI * l * l / A) / std::sqrt(seeds);
  const double sdRel = std::sqrt(2 * M_PI * l * l / A) / std::sqrt(seeds);
  double meanSum = 0, varSum = 0, rhoSum = 0;
  for (int s = 0; s < seeds; ++s) {
    LogNormalField g(kg, sigma, l, 1000 + s, 1000);
    std::vector<double> v(n * n);
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) v[j * n + i] = g.lnK(i * dx, j * dx);
    const double mean = std::accumulate(v.begin(), v.end(), 0.0) / v.size();
    double var = 0, cov = 0;
    int pairs = 0;
    for (double x : v) var += (x - mean) * (x - mean);
    var /= v.size();
    // Correlation at lag l = 2 grid spacings, along x and along y.
    for (int j = 0; j < n - 2; ++j)
      for (int i = 0; i < n - 2; ++i) {
        const double a = v[j * n + i] - mean;
        cov += a * (v[j * n + i + 2] - mean) + a * (v[(j + 2) * n + i] - mean);
        pairs += 2;
      }
    meanSum += mean;
    varSum += var;
    rhoSum += cov / pairs / var;
  }
  const double mean = meanSum / seeds, var = varSum / seeds, rho = rhoSum / seeds;
  const double lFit = l / std::sqrt(-std::log(rho));  // rho(h) = exp(-h^2/l^2) solved for l at h = l
  PetscPrintf(PETSC_COMM_WORLD,
              "log-normal field: mean ln k %.4f (requested %.4f), var %.4f (%.4f), rho(l) %.4f (%.4f), "
              "fitted correlation length %.4f m (%.4f)\n",
              mean, std::log(kg), var, sigma * sigma, rho, std::exp(-1.0), lFit, l);
  EXPECT_NEAR(mean, std::log(kg), 4 * sdMean);
  EXPECT_NEAR(var / (sigma * sigma), 1.0, 4 * sdRel);
  EXPECT_NEAR(rho, std::exp(-1.0), 4 * sdRel);
  // d l / l = d rho / (2 rho |ln rho|) = 1.36 d rho at rho = 1/e.
  EXPECT_NEAR(lFit / l, 1.0, 4 * 1.36 * sdRel * std::exp(-1.0));
}

TEST(LogNormalField, SameSeedSameFieldOtherSeedOtherField) {
  LogNormalField a(1e-13, 2.0, 0.3, 42, 500), b(1e-13, 2.0, 0.3, 42, 500), c(1e-13, 2.0, 0.3, 43, 500);
  EXPECT_EQ(a(0.37, -1.2), b(0.37, -1.2));
  EXPECT_NE(a(0.37, -1.2), c(0.37, -1.2));
}

TEST(PermeabilityHdf5, FieldWrittenByBreakoutReadsBackIdentically) {
  auto mesh = MakeMesh(PETSC_COMM_WORLD, Annulus(0.2, 0), "hdf5");
  ASSERT_TRUE(mesh);
  PermeabilityOptions po;
  po.kind = PermeabilityKind::LogNormal;
  po.sigmaLnK = 2;
  po.anisotropy = 0.3;
  po.angleDeg = 25;
  const auto k = MakePermeability(*mesh, po);
  int rank;
  MPI_Comm_rank(PETSC_COMM_WORLD, &rank);
  const std::string h5 = TempDir() + "/k.h5", xmf = TempDir() + "/k.xmf";
  ASSERT_PETSC(WriteHdf5Xdmf(*mesh, {}, {{"permeability", 1, k.scalar}, {"permeability_tensor", 3, k.tensor}}, h5, xmf, "k.h5"));
  PermeabilityOptions in;
  in.kind = PermeabilityKind::Hdf5;
  in.file = h5;
  const auto back = MakePermeability(*mesh, in);
  ASSERT_EQ(back.scalar.size(), k.scalar.size());
  EXPECT_EQ(back.scalar, k.scalar);
  EXPECT_EQ(back.tensor, k.tensor);
  EXPECT_TRUE(back.anisotropic);
}

// Two rings in series (R_w < r < R_1 with k_1, R_1 < r < R_o with k_2): the radial solution
// gives Q = 2 pi (P_o - P_w) / (mu (ln(R_1/R_w)/k_1 + ln(R_o/R_1)/k_2)).
TEST(PermeabilityRegions, TwoRingsMatchTheSeriesRadialSolution) {
  MeshOptions mo;
  mo.kind = SceneKind::File;
  mo.file = Source("tests/data/two_rings.geo");
  mo.refine = 1;
  mo.labelMap = {{"well", "borehole"}, {"outer", "farfield"}};
  auto mesh = MakeMesh(PETSC_COMM_WORLD, mo, "rings");
  ASSERT_TRUE(mesh);
  PermeabilityOptions po;
  po.kind = PermeabilityKind::Regions;
  po.regionNames = {"damaged", "intact"};
  po.regionValues = {5e-12, 1e-13};
  const auto k = MakePermeability(*mesh, po);
  DarcyOptions o;
  DarcySolver darcy;
  ASSERT_PETSC(darcy.setup(*mesh, o, k));
  ASSERT_PETSC(darcy.solve());
  DarcyFluxes f;
  ASSERT_PETSC(darcy.computeFluxes(f));
  const double Q = 2 * M_PI * (o.P_o - o.P_w) / (o.mu * (std::log(1.0 / 0.5) / 5e-12 + std::log(3.0 / 1.0) / 1e-13));
  PetscPrintf(PETSC_COMM_WORLD, "two rings: Q %.6g vs %.6g (relative error %.2e)\n", f.intoWell, Q, std::fabs(f.intoWell / Q - 1));
  EXPECT_NEAR(f.intoWell / Q, 1.0, 1e-4);  // P1 consistent flux, O(h^2): ~1e-5 at h = 0.05 (cf. Thiem)
}

TEST(PermeabilityLayersAndInclusions, CellsTakeTheirLayerOrInclusionValue) {
  auto mesh = MakeMesh(PETSC_COMM_WORLD, Annulus(0.2, 0), "layers");
  ASSERT_TRUE(mesh);
  PermeabilityOptions po;
  po.kind = PermeabilityKind::Layers;
  po.layerAngleDeg = 90;  // vertical layers: the normal is -x
  po.layerBounds = {-1.0, 1.0};
  po.layerValues = {1e-12, 1e-13, 1e-14};
  po.inclusionX = {2.0};
  po.inclusionY = {0.0};
  po.inclusionR = {0.5};
  po.inclusionK = {7e-11};
  const auto k = MakePermeability(*mesh, po);
  const auto c = CellCentroids(*mesh);
  int inInclusion = 0;
  for (size_t i = 0; i < k.scalar.size(); ++i) {
    const double x = c[2 * i], y = c[2 * i + 1], s = -x;
    double expected = s < -1 ? 1e-12 : (s < 1 ? 1e-13 : 1e-14);
    if (std::hypot(x - 2.0, y) < 0.5) expected = 7e-11, ++inInclusion;
    EXPECT_EQ(k.scalar[i], expected) << "cell at " << x << ", " << y;
  }
  EXPECT_GT(inInclusion, 10);
}

// A constant anisotropic tensor and a linear pressure: P1 reproduces it exactly (patch test), and
// the cell velocity is -K grad p / mu with the rotated tensor.
TEST(PermeabilityAnisotropic, LinearPressureIsReproducedWithRotatedTensor) {
  auto mesh = MakeMesh(PETSC_COMM_WORLD, Annulus(0.25, 0), "aniso");
  ASSERT_TRUE(mesh);
  PermeabilityOptions po;
  po.k = 2e-13;
  po.anisotropy = 0.1;
  po.angleDeg = 30;
  const auto k = MakePermeability(*mesh, po);
  static const double gx = 1e5, gy = -4e4;
  auto linear = [](PetscInt, PetscReal, const PetscReal x[], PetscInt, PetscScalar* u, void*) -> PetscErrorCode {
    u[0] = 1e6 + gx * x[0] + gy * x[1];
    return 0;
  };
  DarcyOptions o;
  DarcySolver darcy;
  darcy.setDirichletFunction(linear, nullptr);
  ASSERT_PETSC(darcy.setup(*mesh, o, k));
  ASSERT_PETSC(darcy.solve());
  double rel, norm;
  ASSERT_PETSC(darcy.l2Error(linear, nullptr, rel, norm));
  EXPECT_LT(rel, 1e-12);
  std::vector<double> v;
  ASSERT_PETSC(darcy.cellVelocity(v));
  const double a = 30 * M_PI / 180, c = std::cos(a), s = std::sin(a);
  const double K[3] = {2e-13 * (c * c + 0.1 * s * s), 2e-13 * (s * s + 0.1 * c * c), 2e-13 * 0.9 * c * s};
  const double vx = -(K[0] * gx + K[2] * gy) / o.mu, vy = -(K[2] * gx + K[1] * gy) / o.mu;
  for (size_t i = 0; i < v.size() / 2; ++i) {
    EXPECT_NEAR(v[2 * i], vx, 1e-9 * std::fabs(vx));
    EXPECT_NEAR(v[2 * i + 1], vy, 1e-9 * std::fabs(vx));
  }
}
