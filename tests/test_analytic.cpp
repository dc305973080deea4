// The exact solutions used as references, each checked on its own: boundary conditions,
// equilibrium (finite-difference residual of the equations in polar form) and Hooke's law
// between the displacement and the stress. Central differences with a step of 1e-4 r have an
// error of about 1e-8 of the stress scale; the tolerances are 1e-6 of it.
#include <gtest/gtest.h>

#include <cmath>

#include "physics/analytic/elasticity.hpp"
#include "physics/analytic/ground_response.hpp"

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

// docs/design.md "Conventions": for scene (a) (no confinement, P_o = 1 MPa) the well wall moves
// outward under 'total' and inward under 'effective'; (a) under 'effective' equals (c) under
// 'total' (alpha 1).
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

// ---- External references of the failure around a hole (physics/analytic/ground_response.hpp) ----

// The TWC rock (Table 3.2.3.1: c 3.5 MPa, tan phi 0.39): UCS 2c cos(phi)/(1 - sin(phi)) = 10.24 MPa;
// the 19/95 mm cylinder's wall first fails at P = UCS (b^2 - a^2)/(2 b^2) = 4.92 MPa, where Lame's
// hoop stress at the wall equals the UCS.
TEST(GroundResponse, TwcWallFailsWhereLamesHoopStressReachesTheUcs) {
  const MohrCoulomb rock{3.5e6, 0.39};
  EXPECT_NEAR(rock.ucs(), 10.243e6, 1e3);
  const double P = CylinderWallFailurePressure(9.5e-3, 47.5e-3, rock);
  EXPECT_NEAR(P, 4.917e6, 1e3);
  Lame l;
  l.a = 9.5e-3, l.b = 47.5e-3, l.P_i = 0, l.P_e = P;
  EXPECT_NEAR(-l.stress(l.a).tt, rock.ucs(), 1e-9 * rock.ucs()) << "tension-positive Lame: compression is negative";
  EXPECT_NEAR(l.stress(l.a).rr, 0.0, 1e-9 * rock.ucs());
}

// The elastic-brittle-plastic ground response (Brown et al. 1983): no failed zone up to
// p0 = (UCS + (N + 1) p_i)/2; beyond it the failed zone's stresses are in radial equilibrium
// (d s_rr/dr = (s_tt - s_rr)/r, checked by a centred difference), on the residual envelope, and
// s_rr is continuous at R where the elastic side sits on the peak envelope; the far field is p0;
// phi_r -> 0 approaches the logarithmic solution; a cohesionless residual with no support is
// unbounded.
TEST(GroundResponse, ElasticBrittlePlasticZoneIsInEquilibriumOnBothEnvelopes) {
  GroundResponse g;
  g.a = 9.5e-3, g.pi = 0.5e6;
  g.peak = {3.5e6, 0.39};
  g.residual = {0.5e6, 0.39};
  const double onset = (g.peak.ucs() + (g.peak.N() + 1) * g.pi) / 2;
  g.p0 = 0.999 * onset;
  EXPECT_FALSE(g.failed());
  EXPECT_EQ(g.plasticRadius(), g.a);
  g.p0 = onset;
  EXPECT_NEAR(g.plasticRadius(), g.a, 1e-12 * g.a) << "the zone starts at the wall";
  g.p0 = 9e6;
  ASSERT_TRUE(g.failed());
  const double R = g.plasticRadius();
  EXPECT_GT(R, g.a);
  for (double r = 1.01 * g.a; r < 0.99 * R; r += 0.1 * (R - g.a)) {
    double s0, t0, sm, tm, sp, tp;
    const double h = 1e-7 * r;
    g.stress(r, s0, t0), g.stress(r - h, sm, tm), g.stress(r + h, sp, tp);
    EXPECT_NEAR((sp - sm) / (2 * h), (t0 - s0) / r, 1e-5 * std::fabs((t0 - s0) / r)) << "equilibrium at r = " << r;
    EXPECT_NEAR(t0, g.residual.N() * s0 + g.residual.ucs(), 1e-9 * t0) << "residual envelope";
  }
  double si, ti, so, to;
  g.stress(R * (1 - 1e-12), si, ti), g.stress(R * (1 + 1e-12), so, to);
  EXPECT_NEAR(si, so, 1e-6 * so) << "s_rr continuous at R";
  EXPECT_NEAR(to, g.peak.N() * so + g.peak.ucs(), 1e-6 * to) << "the elastic side on the peak envelope";
  EXPECT_GT(to, ti) << "the brittle drop of the hoop stress";
  double sf, tf;
  g.stress(1e4 * R, sf, tf);
  EXPECT_NEAR(sf, g.p0, 1e-6 * g.p0);
  EXPECT_NEAR(tf, g.p0, 1e-6 * g.p0);
  double s, t;
  g.stress(g.a, s, t);
  EXPECT_NEAR(s, g.pi, 1e-9 * g.p0) << "the support pressure at the wall";
  // phi_r -> 0: the power law's limit is the logarithm.
  GroundResponse small = g, zero = g;
  small.residual.tanPhi = 1e-7, zero.residual.tanPhi = 0;
  EXPECT_NEAR(small.plasticRadius(), zero.plasticRadius(), 1e-4 * zero.plasticRadius());
  // No support, friction only: unbounded.
  GroundResponse loose = g;
  loose.pi = 0, loose.residual.c = 0;
  EXPECT_TRUE(std::isinf(loose.plasticRadius()));
}
