// The exact solutions used as references, each checked on its own: boundary conditions,
// equilibrium (finite-difference residual of the equations in polar form) and Hooke's law
// between the displacement and the stress. Central differences with a step of 1e-4 r have an
// error of about 1e-8 of the stress scale; the tolerances are 1e-6 of it.
#include <gtest/gtest.h>

#include <cmath>

#include "physics/analytic/elasticity.hpp"

using namespace breakout::analytic;

namespace {

constexpr double kTol = 1e-6;

// Axisymmetric: equilibrium residual and Hooke check at radius r, relative to `scale`.
template <class U, class S>
void CheckAxisymmetric(const Elastic& m, U u, S stress, double r, double bodyForce, double scale) {
  const double h = 1e-4 * r;
  const auto s = stress(r), sp = stress(r + h), sm = stress(r - h);
  const double dsrr = (sp.rr - sm.rr) / (2 * h);
  EXPECT_NEAR((dsrr + (s.rr - s.tt) / r + bodyForce) * r / scale, 0.0, kTol) << "equilibrium at r = " << r;
  const double err = (u(r + h) - u(r - h)) / (2 * h), ett = u(r) / r;
  EXPECT_NEAR((m.M() * err + m.lambda() * ett - s.rr) / scale, 0.0, kTol) << "Hooke rr at r = " << r;
  EXPECT_NEAR((m.lambda() * err + m.M() * ett - s.tt) / scale, 0.0, kTol) << "Hooke tt at r = " << r;
}

}  // namespace

TEST(AnalyticLame, BoundaryConditionsEquilibriumAndHooke) {
  Lame l;
  l.P_i = 2e6;
  l.P_e = 5e6;
  EXPECT_NEAR(l.stress(l.a).rr, -l.P_i, 1e-9 * l.P_e);
  EXPECT_NEAR(l.stress(l.b).rr, -l.P_e, 1e-9 * l.P_e);
  for (double r : {0.5, 0.7, 1.3, 2.2, 3.0})
    CheckAxisymmetric(l.m, [&](double x) { return l.u_r(x); }, [&](double x) { return l.stress(x); }, r, 0.0, l.P_e);
}

TEST(AnalyticPoroCylinder, BothConventionsSatisfyTheirBoundaryConditionsAndEquilibrium) {
  for (auto conv : {TractionConvention::Effective, TractionConvention::Total}) {
    PoroCylinder c;  // report 3.5 case c: P_o = 1 MPa, P_w = 0, confinement 1 MPa
    c.S_c = 1e6;
    c.convention = conv;
    const double scale = 1e6;
    const auto sa = c.effectiveStress(c.flow.R_w), sb = c.effectiveStress(c.flow.R_o);
    const double wantA = -c.P_mw + (conv == TractionConvention::Total ? c.alpha * c.flow.P_w : 0.0);
    const double wantB = -c.S_c + (conv == TractionConvention::Total ? c.alpha * c.flow.P_o : 0.0);
    EXPECT_NEAR(sa.rr, wantA, 1e-9 * scale);
    EXPECT_NEAR(sb.rr, wantB, 1e-9 * scale);
    if (conv == TractionConvention::Total) {  // the total stress carries the loads
      EXPECT_NEAR(c.totalStress(c.flow.R_w).rr, -c.P_mw, 1e-9 * scale);
      EXPECT_NEAR(c.totalStress(c.flow.R_o).rr, -c.S_c, 1e-9 * scale);
    }
    for (double r : {0.5, 0.8, 1.5, 2.5, 3.0}) {
      // effective stress with the seepage body force f = -alpha dp/dr
      CheckAxisymmetric(c.m, [&](double x) { return c.u_r(x); }, [&](double x) { return c.effectiveStress(x); }, r,
                        -c.alpha * c.flow.dpdr(r), scale);
      // total stress: no body force
      const double h = 1e-4 * r;
      const auto s = c.totalStress(r);
      const double d = (c.totalStress(r + h).rr - c.totalStress(r - h).rr) / (2 * h);
      EXPECT_NEAR((d + (s.rr - s.tt) / r) * r / scale, 0.0, kTol);
    }
  }
}

// DESIGN.md: for scene (a) (no confinement, P_o = 1 MPa) the well wall moves outward under
// 'total' and inward under 'effective'; (a) under 'effective' equals (c) under 'total' (alpha 1).
TEST(AnalyticPoroCylinder, ReportScenesBehaveAsDesignStates) {
  PoroCylinder a, c;
  a.convention = TractionConvention::Effective;
  EXPECT_LT(a.u_r(a.flow.R_w), 0.0) << "(a) effective: inward";
  a.convention = TractionConvention::Total;
  EXPECT_GT(a.u_r(a.flow.R_w), 0.0) << "(a) total: outward";
  a.convention = TractionConvention::Effective;
  c.S_c = 1e6;
  c.convention = TractionConvention::Total;
  for (double r : {0.5, 1.0, 2.0, 3.0}) {
    EXPECT_NEAR(a.u_r(r), c.u_r(r), 1e-12 * std::fabs(c.u_r(0.5)));
    EXPECT_NEAR(a.effectiveStress(r).tt, c.effectiveStress(r).tt, 1e-9 * 1e6);
  }
  // (b): confinement only, no fluid, is Lame with P_i = 0, P_e = 1 MPa.
  PoroCylinder b;
  b.flow.P_o = 0;
  b.S_c = 1e6;
  Lame l;
  for (double r : {0.5, 1.0, 3.0}) {
    EXPECT_NEAR(b.u_r(r), l.u_r(r), 1e-12 * std::fabs(l.u_r(0.5)));
    EXPECT_NEAR(b.effectiveStress(r).tt, l.stress(r).tt, 1e-6);
  }
}

TEST(AnalyticKirsch, BoundaryConditionsEquilibriumHookeAndWallStress) {
  Kirsch k;
  k.P_i = 3e6;
  const double scale = 25.51e6, G = k.m.G();
  for (double t : {0.0, 0.4, 1.1, 2.0}) {
    const auto s = k.stress(k.a, t);
    EXPECT_NEAR(s.rr, -k.P_i, 1e-9 * scale);
    EXPECT_NEAR(s.rt, 0.0, 1e-9 * scale);
  }
  double far[3];
  k.cartesianStress(1e4 * k.a, 0.3 * 1e4 * k.a, far);
  EXPECT_NEAR(far[0], k.S_x, 1e-6 * scale);
  EXPECT_NEAR(far[1], k.S_y, 1e-6 * scale);
  EXPECT_NEAR(far[2], 0.0, 1e-6 * scale);
  EXPECT_NEAR(k.stress(k.a, 0.0).tt, 3 * k.S_y - k.S_x + k.P_i, 1e-9 * scale);
  for (double r : {0.1, 0.13, 0.3, 1.0})
    for (double t : {0.0, 0.3, 0.9, 1.5, 2.6}) {
      const double h = 1e-4 * r, ht = 1e-4;
      const auto s = k.stress(r, t);
      const auto sr1 = k.stress(r + h, t), sr0 = k.stress(r - h, t), st1 = k.stress(r, t + ht), st0 = k.stress(r, t - ht);
      const double eq1 = (sr1.rr - sr0.rr) / (2 * h) + (st1.rt - st0.rt) / (2 * ht) / r + (s.rr - s.tt) / r;
      const double eq2 = (sr1.rt - sr0.rt) / (2 * h) + (st1.tt - st0.tt) / (2 * ht) / r + 2 * s.rt / r;
      EXPECT_NEAR(eq1 * r / scale, 0.0, kTol) << r << " " << t;
      EXPECT_NEAR(eq2 * r / scale, 0.0, kTol) << r << " " << t;
      const auto u = k.displacement(r, t), ur1 = k.displacement(r + h, t), ur0 = k.displacement(r - h, t);
      const auto ut1 = k.displacement(r, t + ht), ut0 = k.displacement(r, t - ht);
      const double err = (ur1.rr - ur0.rr) / (2 * h);
      const double ett = (u.rr + (ut1.tt - ut0.tt) / (2 * ht)) / r;
      const double grt = (ut1.rr - ut0.rr) / (2 * ht) / r + (ur1.tt - ur0.tt) / (2 * h) - u.tt / r;
      EXPECT_NEAR((k.m.M() * err + k.m.lambda() * ett - s.rr) / scale, 0.0, kTol) << r << " " << t;
      EXPECT_NEAR((k.m.lambda() * err + k.m.M() * ett - s.tt) / scale, 0.0, kTol) << r << " " << t;
      EXPECT_NEAR((G * grt - s.rt) / scale, 0.0, kTol) << r << " " << t;
    }
}

TEST(AnalyticThiem, PressureBoundaryValuesGradientAndFlowRate) {
  Thiem t;
  EXPECT_NEAR(t.pressure(t.R_w), t.P_w, 1e-9 * t.P_o);
  EXPECT_NEAR(t.pressure(t.R_o), t.P_o, 1e-9 * t.P_o);
  for (double r : {0.6, 1.0, 2.5}) {
    const double h = 1e-5 * r;
    EXPECT_NEAR((t.pressure(r + h) - t.pressure(r - h)) / (2 * h), t.dpdr(r), 1e-7 * t.dpdr(r));
    // The flow through every circle is the same (div v = 0).
    EXPECT_NEAR(2 * M_PI * r * t.k / t.mu * t.dpdr(r), t.flowRate(), 1e-12 * t.flowRate());
  }
}
