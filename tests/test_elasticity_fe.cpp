// Static FE elasticity (P1, P2) on the quarter annulus of report 3.5 (rollers on the symmetry
// lines) against the exact solutions: Lame (case b) and the poroelastic cylinder with the Thiem
// seepage force, cases a and c under both traction conventions. Expected L2 orders on uniform
// refinement: displacement 2 (P1) and 3 (P2, curved cells), P1 stress 1.
#include "physics/analytic/elasticity.hpp"
#include "physics/elasticity/static_fe.hpp"
#include "poro_cases.hpp"
#include "support.hpp"

using namespace breakout;
using namespace breakout::test;
using analytic::TractionConvention;

namespace {

using Case = PoroCase;  // (poro_cases.hpp)

void Study(const Case& c, int degree, int levels, std::vector<double>& uErr, std::vector<double>& sErr) {
  for (int level = 0; level < levels; ++level) {
    MeshOptions mo = Annulus(0.4, level, 1);  // straight cells: see the P2 test
    mo.kind = SceneKind::QuarterDisc;
    auto mesh = MakeMesh(PETSC_COMM_WORLD, mo, "elastic");
    ASSERT_TRUE(mesh);
    ElasticityProblem p;  // rho, E 4.7 GPa, nu 0.26 (report 3.5)
    p.flow.P_o = c.P_o;
    p.flow.P_w = 0;
    p.confinement = c.confinement;
    p.convention = c.convention;
    p.rollers = {{"bottom", 1}, {"left", 0}};
    StaticElasticity fe;
    ASSERT_PETSC(fe.setup(*mesh, degree, p));
    ASSERT_PETSC(fe.solve());
    analytic::PoroCylinder exact;
    exact.m = p.material;
    exact.flow = p.flow;
    exact.S_c = c.confinement;
    exact.convention = c.convention;
    double eu, es;
    ASSERT_PETSC(fe.errors(exact, eu, es));
    uErr.push_back(eu);
    sErr.push_back(es);
    PetscPrintf(PETSC_COMM_WORLD, "%s P%d: level %d, %" PetscInt_FMT " cells, %" PetscInt_FMT
                " dofs, u L2 rel. error %.4e (order %s), hoop stress L2 rel. error %.4e (order %s)\n",
                c.name, degree, level, mesh->globalCells, fe.globalDofs(), eu,
                level ? std::to_string(Order(uErr[level - 1], eu)).substr(0, 4).c_str() : "-", es,
                level && degree == 1 ? std::to_string(Order(sErr[level - 1], es)).substr(0, 4).c_str() : "-");
  }
}

}  // namespace

TEST(StaticFE, P1DisplacementSecondOrderStressFirstOrder) {
  for (const auto& c : kPoroCases) {
    std::vector<double> u, s;
    Study(c, 1, 4, u, s);
    ASSERT_EQ(u.size(), 4u);
    EXPECT_NEAR(Order(u[2], u[3]), 2.0, 0.2) << c.name;
    EXPECT_NEAR(Order(s[2], s[3]), 1.0, 0.2) << c.name;
  }
}

// P2 on straight cells: the pressures act on the polygon, not on the circles, an O(h^2) error of
// the boundary that caps the displacement order at 2 (curved cells, which would restore 3, are
// refused: PETSc 3.18 crashes integrating boundary terms on them). Recorded, and P2 must still be
// more accurate than P1 on the same mesh.
TEST(StaticFE, P2OnStraightCellsIsSecondOrderAndMoreAccurateThanP1) {
  for (const auto& c : {kPoroCases[0], kPoroCases[4]}) {
    std::vector<double> u2, s2, u1, s1;
    Study(c, 2, 4, u2, s2);
    Study(c, 1, 4, u1, s1);
    ASSERT_EQ(u2.size(), 4u);
    EXPECT_NEAR(Order(u2[2], u2[3]), 2.0, 0.3) << c.name;
    EXPECT_LT(u2[3], u1[3]) << c.name;
  }
}

// The same pressure inside and outside: a uniform stress -P I and a linear displacement, which
// P1 reproduces exactly (the FE patch test; it also checks the Jacobian against the residual, as
// the linear solve is a single Newton step).
TEST(StaticFE, UniformPressureIsReproducedExactly) {
  MeshOptions mo = Annulus(0.4, 1, 1);
  mo.kind = SceneKind::QuarterDisc;
  auto mesh = MakeMesh(PETSC_COMM_WORLD, mo, "elastic-uniform");
  ASSERT_TRUE(mesh);
  ElasticityProblem p;
  p.flow.P_o = p.flow.P_w = 0;
  p.confinement = p.wellPressure = 1e6;
  p.rollers = {{"bottom", 1}, {"left", 0}};
  StaticElasticity fe;
  ASSERT_PETSC(fe.setup(*mesh, 1, p));
  ASSERT_PETSC(fe.solve());
  analytic::PoroCylinder exact;
  exact.m = p.material;
  exact.flow = p.flow;
  exact.S_c = exact.P_mw = 1e6;
  double eu, es;
  ASSERT_PETSC(fe.errors(exact, eu, es));
  EXPECT_LT(eu, 1e-12);
  EXPECT_LT(es, 1e-12);
}

TEST(StaticFE, BadMaterialIsRefusedWithTheValue) {
  auto mesh = MakeMesh(PETSC_COMM_WORLD, [] { MeshOptions m = Annulus(0.4, 0); m.kind = SceneKind::QuarterDisc; return m; }(), "elastic-bad");
  ASSERT_TRUE(mesh);
  for (double nu : {0.5, 0.7, -1.0}) {
    ElasticityProblem p;
    p.material.nu = nu;
    StaticElasticity fe;
    EXPECT_NE(fe.setup(*mesh, 1, p), 0) << "nu = " << nu;
  }
  ElasticityProblem p;
  p.material.E = -1;
  StaticElasticity fe;
  EXPECT_NE(fe.setup(*mesh, 1, p), 0);
}

// Kirsch (report 6.1 rock and far-field stresses, hole radius 0.1 m) on a quarter plate of half
// edge 0.5 m with the exact Kirsch traction on its outer sides and rollers on the symmetry lines:
// the finite plate then has the infinite plate's solution. P1: u order 2, hoop stress order 1.
TEST(StaticFE, KirschWithExactTractionsConverges) {
  analytic::Kirsch exact;
  exact.m.E = 19.5e9;
  exact.m.nu = 0.265;
  std::vector<double> u, s;
  for (int level = 0; level < 4; ++level) {
    MeshOptions mo;
    mo.kind = SceneKind::QuarterSquare;
    mo.R_w = exact.a;
    mo.L = 1.0;
    mo.h_well = 0.02;
    mo.h_outer = 0.1;
    mo.refine = level;
    auto mesh = MakeMesh(PETSC_COMM_WORLD, mo, "kirsch");
    ASSERT_TRUE(mesh);
    ElasticityProblem p;
    p.material = exact.m;
    p.flow.P_o = p.flow.P_w = 0;
    p.flow.R_w = exact.a;
    p.outerLoad = ElasticityProblem::OuterLoad::KirschExact;
    p.S_x = exact.S_x;
    p.S_y = exact.S_y;
    p.rollers = {{"bottom", 1}, {"left", 0}};
    StaticElasticity fe;
    ASSERT_PETSC(fe.setup(*mesh, 1, p));
    ASSERT_PETSC(fe.solve());
    double eu, es;
    ASSERT_PETSC(fe.errors(exact, eu, es));
    u.push_back(eu);
    s.push_back(es);
    PetscPrintf(PETSC_COMM_WORLD, "Kirsch, exact tractions, P1: level %d, %" PetscInt_FMT " cells, u L2 rel. error %.4e, "
                "hoop stress L2 rel. error %.4e\n", level, mesh->globalCells, eu, es);
  }
  EXPECT_NEAR(Order(u[2], u[3]), 2.0, 0.2);
  EXPECT_NEAR(Order(s[2], s[3]), 1.0, 0.2);
}
