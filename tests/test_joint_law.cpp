// Unit tests of the fracture joint law (physics/fdem/laws/munjiza_mixed.hpp): Munjiza's softening function
// and its integral, a single joint driven quasi-statically by prescribed positions (no dynamics)
// in pure mode I, pure shear, shear under compression and mixed mode, breakage, unloading and
// reloading, the energy identity on random paths, the pre-peak agreement with joint.hpp, the
// law registry and the equilibrium of the nodal forces. Material: the TWC rock of
// docs/design.md "Joint element" (report Table 3.2.3.1), h = 1.5 mm. Every tolerance is derived
// from the step sizes (trapezoidal or Riemann-sum error bounds) or from rounding, as stated at
// each check.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>
#include <vector>

#include "physics/fdem/joint.hpp"
#include "physics/fdem/joint_law.hpp"
#include "physics/fdem/laws/elastic.hpp"
#include "physics/fdem/laws/munjiza_mixed.hpp"
#include "app/mechanics.hpp"

using namespace breakout::fdem;

namespace {

using Softening = FractureMaterial::Softening;
constexpr double kH = 1.5e-3;  // characteristic length [m]: the TWC mesh size

FractureMaterial Twc(Softening s = Softening::Exact) {
  FractureMaterial m;
  m.pn = 2.35e11, m.pt = 2.35e12, m.ft = 0.81e6, m.GI = 10.0, m.cohesion = 3.5e6, m.tanPhi = 0.39, m.GII = 30.0;
  m.softening = s;
  return m;
}

// z(D) transcribed from docs/design.md "Joint element", independently of the header.
double ZDesign(double D) {
  const double a = 0.63, b = 1.8, c = 6;
  return (1 - (a + b - 1) / (a + b) * std::exp(D * (a + c * b) / ((a + b) * (1 - a - b)))) *
         (a * (1 - D) + b * std::pow(1 - D, c));
}

// int_lo^hi ZDesign by composite 5-point Gauss-Legendre on `panels` panels (z is analytic: the
// error of 2000 panels is ~ (1/2000)^10, far below rounding).
double IntegrateZ(double lo, double hi, int panels = 2000) {
  static const double xg[5] = {0.0, -0.5384693101056831, 0.5384693101056831, -0.9061798459386640, 0.9061798459386640};
  static const double wg[5] = {0.5688888888888889, 0.4786286704993665, 0.4786286704993665, 0.2369268850561891,
                               0.2369268850561891};
  double s = 0;
  const double hp = (hi - lo) / panels;
  for (int p = 0; p < panels; ++p) {
    const double c = lo + (p + 0.5) * hp;
    for (int q = 0; q < 5; ++q) s += 0.5 * hp * wg[q] * ZDesign(c + 0.5 * hp * xg[q]);
  }
  return s;
}

// The scales of the law, written out from docs/design.md "Joint element" for the tests.
double PeakOpening(const FractureMaterial& m) { return 2 * kH * m.ft / m.pn; }
double PeakSlip(const FractureMaterial& m, double fs) { return 2 * kH * fs / m.pt; }
double SoftLength(const FractureMaterial& m, double G, double f) {
  return m.softening == Softening::Exact ? G / (IntegrateZ(0, 1) * f) : 3 * G / f;
}
// The damaged curve g_w(r) = r + w r (1 - r) of the header comment (r <= 1).
double Shape(double r, double w) { return r + w * r * (1 - r); }

// One joint of unit length (L = 1) along direction theta: triangle 1's edge a1 = -u/2 -> b1 = +u/2
// (triangle 1 on its left), triangle 2's edge a2, b2 moved from it by opening and slip per end.
// For theta = 0 the slips are rounded to multiples of 2^-53 m (1.1e-16 m), so that -0.5 + s and
// 0.5 + s are exact and both ends see exactly the applied slip (the opening, along y from 0, is
// exact anyway): d, s hold what was applied.
struct Single {
  FractureMaterial m;
  JointState st;
  Joint J{0, 1, 2, 3, kH};
  double ux, uy, nx, ny;
  std::vector<double> x = std::vector<double>(8), f = std::vector<double>(8);
  double S = 0, T = 0;  // normal and tangential force on triangle 1 (= tractions times L = 1)
  double d = 0, s = 0;  // the applied opening and slip (rigid translation)
  std::size_t broke = 0;
  bool exact = false;
  explicit Single(const FractureMaterial& mat, double theta = 0) : m(mat) {
    st.resize(1);
    ux = std::cos(theta), uy = std::sin(theta), nx = uy, ny = -ux;
    exact = theta == 0;
    x[0] = -0.5 * ux, x[1] = -0.5 * uy, x[2] = 0.5 * ux, x[3] = 0.5 * uy;
  }
  // Ends moved independently (a2 by (d0, s0), b2 by (d1, s1) in the reference frame u, n).
  void atEnds(double d0, double s0, double d1, double s1, double time = 0) {
    if (exact) s0 = std::ldexp(std::round(std::ldexp(s0, 53)), -53), s1 = std::ldexp(std::round(std::ldexp(s1, 53)), -53);
    d = d0, s = s0;
    x[4] = x[0] + d0 * nx + s0 * ux, x[5] = x[1] + d0 * ny + s0 * uy;
    x[6] = x[2] + d1 * nx + s1 * ux, x[7] = x[3] + d1 * ny + s1 * uy;
    std::fill(f.begin(), f.end(), 0.0);
    broke = JointForcesFracture(0, 1, &J, m, st, x.data(), f.data(), time);
    const double Fx = f[0] + f[2], Fy = f[1] + f[3];
    S = Fx * nx + Fy * ny, T = Fx * ux + Fy * uy;
  }
  // A rigid translation of triangle 2's edge: L stays 1.
  void at(double delta, double slip, double time = 0) { atEnds(delta, slip, delta, slip, time); }
  double stored() const { return JointStrainEnergyFracture(0, 1, &J, m, st, x.data()); }
};

// Trapezoidal work of the joint forces along a prescribed path (per unit length: L = 1).
struct Work {
  double W = 0, d = 0, s = 0, S = 0, T = 0;
  void add(double dn, double sn, double Sn, double Tn) {
    W += 0.5 * (S + Sn) * (dn - d) + 0.5 * (T + Tn) * (sn - s);
    d = dn, s = sn, S = Sn, T = Tn;
  }
};

// Quasi-static pull to breakage in one displacement q (opening for mode I, slip for mode II; the
// other held at `fixedDelta`): Npre steps to the peak qt, then steps of L/Nsoft centred so that
// no sample sits on q_c (the end breaks at step Nsoft + 1 of the softening, q = q_c + L/(2 Nsoft)).
struct Pull {
  double peak = 0, work = 0, firstSoft = 0;
  int breakStep = -1;
  std::size_t brokeAtBreak = 0;
};
Pull PullToBreak(Single& J, bool shear, double fixedDelta, double qt, double L, int Npre, int Nsoft) {
  Pull p;
  Work w;
  auto eval = [&](double q, int step) {
    const double d = shear ? fixedDelta : q, s = shear ? q : 0.0;
    J.at(d, s, 1e-6 * step);
    const double F = shear ? J.T : J.S;
    w.add(J.d, J.s, J.S, J.T);
    p.peak = std::max(p.peak, F);
    return F;
  };
  J.at(shear ? fixedDelta : 0.0, 0.0);
  w.d = shear ? fixedDelta : 0.0, w.S = J.S, w.T = J.T;
  int step = 0;
  for (int i = 1; i <= Npre; ++i) eval(qt * i / Npre, ++step);
  for (int i = 1; i <= Nsoft + 10; ++i) {
    const double F = eval(qt + (i - 0.5) * L / Nsoft, ++step);
    if (i == 1) p.firstSoft = F;
    if (J.broke && p.breakStep < 0) p.breakStep = i, p.brokeAtBreak = J.broke;
  }
  p.work = w.W;
  return p;
}

}  // namespace

// z(0) = 1, z(1) = 0, z decreasing, the header's z is docs/design.md's formula, and I_z = 0.3863.
TEST(JointLaw, SofteningFunctionAndItsIntegral) {
  EXPECT_EQ(SofteningZ(0.0), 1.0);
  EXPECT_EQ(SofteningZ(1.0), 0.0);
  EXPECT_NEAR(ZDesign(0.0), 1.0, 1e-15);  // [1 - (a+b-1)/(a+b)] (a+b) = 1
  EXPECT_NEAR(ZDesign(1.0), 0.0, 1e-15);
  double prev = 1.0, maxZ2 = 0;
  const int n = 100000;
  for (int i = 1; i <= n; ++i) {
    const double D = double(i) / n, z = SofteningZ(D);
    EXPECT_NEAR(z, ZDesign(D), 1e-15) << D;   // pow vs products: a few ulps of z <= 1
    EXPECT_LT(z, prev) << "z not decreasing at D = " << D;  // z' < 0 on (0, 1] (z'(0) = 0)
    prev = z;
  }
  // max |z''| on [0, 1] (used by the trapezoid bounds below): |z''(0)| = 37.50.
  for (int i = 0; i <= 1000; ++i) {
    const double D = std::clamp(i / 1000.0, 1e-3, 1 - 1e-3), e = 1e-3;
    maxZ2 = std::max(maxZ2, std::fabs(ZDesign(D + e) - 2 * ZDesign(D) + ZDesign(D - e)) / (e * e));
  }
  EXPECT_LT(maxZ2, 40.0);
  const double Iz = IntegrateZ(0, 1);
  EXPECT_NEAR(Iz, 0.3863, 5e-5);                   // docs/design.md's 4 digits
  EXPECT_NEAR(kZIntegral, Iz, 1e-14);              // the header's constant (rounding of 1e4 terms)
  EXPECT_NEAR(SofteningIntegral(1.0), Iz, 1e-13);  // adaptive Simpson at tolerance 1e-14
  EXPECT_NEAR(SofteningIntegral(0.5), IntegrateZ(0, 0.5), 1e-13);
  EXPECT_NEAR(3 * Iz, 1.159, 5e-4);  // Munjiza's 3 G / f: 1.159 G dissipated
  std::printf("  I_z = %.17g (Gauss-Legendre), %.17g (adaptive Simpson), max|z''| = %.2f\n", Iz, SofteningIntegral(1.0),
              maxZ2);
}

// Pure mode I, exact softening: peak f_t, work G_I + (2/3) f_t delta_t, breakage at delta_c,
// mode I, and the dissipated energy of the state.
TEST(JointLaw, PureModeIDissipatesGIPlusThePrePeakArea) {
  const FractureMaterial m = Twc();
  Single J(m);
  const double dt = PeakOpening(m), L = SoftLength(m, m.GI, m.ft);
  const int Npre = 1000, Nsoft = 20000;
  const Pull p = PullToBreak(J, false, 0, dt, L, Npre, Nsoft);
  const double pre = 2.0 / 3.0 * m.ft * dt, exact = m.GI + pre, Delta = L / Nsoft;
  // The peak is sampled at delta_t exactly: f_t to rounding (the step resolution bound would be
  // f_t / Npre^2); the first softening sample is already below it.
  EXPECT_NEAR(p.peak, m.ft, 1e-12 * m.ft);
  EXPECT_LT(p.firstSoft, m.ft);
  // Trapezoid error: pre-peak f_t dt / (6 Npre^2) (parabola); softening max|z''| f_t L / (12 Nsoft^2)
  // with max|z''| < 40; the last cell (the curve drops to 0 at delta_c inside it) f_t Delta / Nsoft.
  const double tol = m.ft * dt / (6.0 * Npre * Npre) + 40 * m.ft * L / (12.0 * Nsoft * Nsoft) +
                     m.ft * Delta / Nsoft + 1e-12 * exact;
  EXPECT_NEAR(p.work, exact, tol);
  EXPECT_NEAR(p.work, exact, 0.005 * exact);  // the 0.5 % asked for
  EXPECT_EQ(p.breakStep, Nsoft + 1);          // first sample past delta_c = delta_t + L
  EXPECT_EQ(p.brokeAtBreak, 2u);              // both ends at once (uniform opening)
  EXPECT_TRUE(J.st.jointBroken(0));
  EXPECT_EQ(J.st.mode[0], std::uint8_t(FailureMode::I));
  EXPECT_DOUBLE_EQ(J.st.failureTime[0], 1e-6 * (Npre + Nsoft + 1));
  EXPECT_EQ(J.st.damage[0], 1.0);
  EXPECT_EQ(J.st.damage[1], 1.0);
  // Dissipated = the exact work of the force held at the previous damage between samples: the
  // pre-peak exactly, the softening as a left Riemann sum of the decreasing curve, so
  // 0 <= Phi - exact <= f_t Delta.
  const double Phi = J.st.dissipated[0];
  EXPECT_GE(Phi - exact, -1e-12 * exact);
  EXPECT_LE(Phi - exact, m.ft * Delta + 1e-12 * exact);
  EXPECT_EQ(J.stored(), 0.0);
  std::printf("  mode I: peak/f_t - 1 = %.1e, work %.9f J/m vs G_I + pre %.9f (rel. %.1e, bound %.1e), "
              "dissipated - exact = %.2e (bound %.2e)\n",
              p.peak / m.ft - 1, p.work, exact, p.work / exact - 1, tol / exact, Phi - exact, m.ft * Delta);
}

// Munjiza's softening length 3 G_I / f_t: the softening dissipates 3 I_z G_I = 1.159 G_I.
TEST(JointLaw, PureModeIMunjizaSofteningDissipates1159GI) {
  const FractureMaterial m = Twc(Softening::Munjiza);
  Single J(m);
  const double dt = PeakOpening(m), L = 3 * m.GI / m.ft;
  const int Npre = 1000, Nsoft = 20000;
  const Pull p = PullToBreak(J, false, 0, dt, L, Npre, Nsoft);
  const double pre = 2.0 / 3.0 * m.ft * dt, exact = 3 * IntegrateZ(0, 1) * m.GI + pre, Delta = L / Nsoft;
  const double tol = m.ft * dt / (6.0 * Npre * Npre) + 40 * m.ft * L / (12.0 * Nsoft * Nsoft) +
                     m.ft * Delta / Nsoft + 1e-12 * exact;
  EXPECT_NEAR(p.peak, m.ft, 1e-12 * m.ft);
  EXPECT_NEAR(p.work, exact, tol);
  EXPECT_NEAR((p.work - pre) / m.GI, 1.159, 5e-4);
  std::printf("  munjiza: (work - pre) / G_I = %.6f (3 I_z = %.6f)\n", (p.work - pre) / m.GI, 3 * IntegrateZ(0, 1));
  EXPECT_EQ(p.breakStep, Nsoft + 1);
  EXPECT_EQ(J.st.mode[0], std::uint8_t(FailureMode::I));
}

// Pure shear at delta = 0 (sigma_n = 0, f_s = c): peak c, work G_II + (2/3) c s_t, mode II, no
// normal force.
TEST(JointLaw, PureShearDissipatesGIIPlusThePrePeakArea) {
  const FractureMaterial m = Twc();
  Single J(m);
  const double st = PeakSlip(m, m.cohesion), L = SoftLength(m, m.GII, m.cohesion);
  const int Npre = 1000, Nsoft = 20000;
  const Pull p = PullToBreak(J, true, 0.0, st, L, Npre, Nsoft);
  const double exact = m.GII + 2.0 / 3.0 * m.cohesion * st, Delta = L / Nsoft;
  const double tol = m.cohesion * st / (6.0 * Npre * Npre) + 40 * m.cohesion * L / (12.0 * Nsoft * Nsoft) +
                     m.cohesion * Delta / Nsoft + 1e-12 * exact;
  // The peak sample is at s_t (rounded to 1.1e-16 m: (2.5e-8)^2 relative off the top).
  EXPECT_NEAR(p.peak, m.cohesion, 1e-12 * m.cohesion);
  EXPECT_NEAR(p.work, exact, tol);
  EXPECT_NEAR(p.work, exact, 0.005 * exact);
  EXPECT_EQ(p.breakStep, Nsoft + 1);
  EXPECT_EQ(J.st.mode[0], std::uint8_t(FailureMode::II));
  // Dissipated: the pre-peak exactly (at the onset), then the slider's work at its bound, cap |ds_p|
  // per step: a right Riemann sum of the decreasing curve, so -c Delta <= Phi - exact, plus the
  // spring's share sum dtau^2 / (2 k_t) <= (max|dtau| / 2 k_t) c with max|dtau| <= max|z'| c / Nsoft,
  // |z'| <= 40 (z'(0) = 0, |z''| < 40): <= 10 c s_t / Nsoft (k_t = p_t / h = 2 c / s_t).
  const double Phi = J.st.dissipated[0];
  EXPECT_GE(Phi - exact, -m.cohesion * Delta - 1e-12 * exact);
  EXPECT_LE(Phi - exact, 10 * m.cohesion * st / Nsoft + 1e-12 * exact);
  std::printf("  shear: peak/c - 1 = %.1e, work %.9f J/m vs G_II + pre %.9f (rel. %.1e), dissipated - exact = %.2e\n",
              p.peak / m.cohesion - 1, p.work, exact, p.work / exact - 1, Phi - exact);
}

// Under a compressive normal stress sigma_n the shear strength is c + sigma_n tan(phi), the peak
// slip and softening length follow it, the normal penalty holds the stress until breakage, and a
// broken joint in compression carries nothing (contact takes over). The penalty energy is not
// counted as fracture energy.
TEST(JointLaw, ShearUnderCompressionPeaksAtCoulombStrength) {
  const FractureMaterial m = Twc();
  Single J(m);
  const double sn = 5e6, d0 = -sn * kH / m.pn;  // 5 MPa compression
  const double sigmaN = -m.pn * d0 / kH, fs = m.cohesion + sigmaN * m.tanPhi;  // 5.45 MPa
  const double st = PeakSlip(m, fs), L = SoftLength(m, m.GII, fs);
  const int Npre = 1000, Nsoft = 20000;
  J.at(d0, 0);
  EXPECT_NEAR(J.S, -sn, 1e-12 * sn);  // the penalty p_n delta / h
  EXPECT_NEAR(J.T, 0.0, 1e-9);
  const Pull p = PullToBreak(J, true, d0, st, L, Npre, Nsoft);
  const double exact = m.GII + 2.0 / 3.0 * fs * st, Delta = L / Nsoft;
  const double tol = fs * st / (6.0 * Npre * Npre) + 40 * fs * L / (12.0 * Nsoft * Nsoft) + fs * Delta / Nsoft +
                     1e-12 * exact;
  EXPECT_NEAR(p.peak, fs, 1e-12 * fs);
  EXPECT_GT(p.peak, 1.5 * m.cohesion);
  EXPECT_NEAR(p.work, exact, tol);
  EXPECT_EQ(p.breakStep, Nsoft + 1);
  EXPECT_EQ(J.st.mode[0], std::uint8_t(FailureMode::II));
  const double Phi = J.st.dissipated[0];  // G_II + pre-peak, no penalty energy (0.5 p_n d0^2 / h)
  EXPECT_GE(Phi - exact, -fs * Delta - 1e-12 * exact);  // the slider's right Riemann sum (pure shear test)
  EXPECT_LE(Phi - exact, 10 * fs * st / Nsoft + 1e-12 * exact);
  std::printf("  shear at sigma_n = 5 MPa: peak %.6f MPa (c + sigma_n tan phi = %.6f), work rel. error %.1e\n",
              p.peak / 1e6, fs / 1e6, p.work / exact - 1);
  // Broken: still compressed, yet no force at all.
  J.at(d0, 2 * (st + L));
  EXPECT_EQ(J.S, 0.0);
  EXPECT_EQ(J.T, 0.0);
  J.at(10 * d0, 0);
  EXPECT_EQ(J.S, 0.0);
  EXPECT_EQ(J.T, 0.0);
}

// Opening and slip increasing in proportion: the end breaks on the first sample past the
// analytic crossing of sqrt(D_I^2 + D_II^2) = 1, the mode is mixed, and on the way the tractions
// follow the mixed envelope sigma = z f_t g_w(delta/Delta(D)), tau = z c g_v(s/Sigma(D)).
TEST(JointLaw, MixedModeBreaksWhenTheCombinedDamageReachesOne) {
  const FractureMaterial m = Twc();
  Single J(m);
  const double dt = PeakOpening(m), st = PeakSlip(m, m.cohesion);
  const double LI = SoftLength(m, m.GI, m.ft), LII = SoftLength(m, m.GII, m.cohesion);
  // The path (delta, s) = t (dStar, sStar) crosses D = 1 at t = 1, with D_I = 0.6, D_II = 0.8.
  const double dStar = dt + 0.6 * LI, sStar = st + 0.8 * LII;
  const int N = 2000;  // samples t_i = i / (N - 1/2): t = 1 falls mid-way between samples N-1 and N
  int breakStep = -1;
  for (int i = 1; i <= N + 5; ++i) {
    const double t = i / (N - 0.5);
    J.at(t * dStar, t * sStar, i);
    const double d = J.d, s = J.s;
    if (J.broke && breakStep < 0) breakStep = i;
    if (i < N) {
      const double DI = std::max(0.0, (d - dt) / LI), DII = std::max(0.0, (s - st) / LII);
      const double D = std::hypot(DI, DII);
      ASSERT_FALSE(J.st.broken[0]) << "broke early at t = " << t;
      // D grows monotonically along the path, so D_max = D (to rounding).
      EXPECT_NEAR(J.st.damage[0], D, 1e-14) << i;
      EXPECT_EQ(J.st.damage[1], J.st.damage[0]);
      if (D > 0) {
        // The envelope at the state's D (near D = 0 sigma is steep in D: dsigma/dD ~ f_t L_I/Delta).
        const double Dm = J.st.damage[0], z = ZDesign(Dm), Dl = dt + Dm * LI, Sl = st + Dm * LII;
        EXPECT_NEAR(J.S, z * m.ft * Shape(d / Dl, dt / Dl), 1e-12 * m.ft) << i;
        EXPECT_NEAR(J.T, z * m.cohesion * Shape(s / Sl, st / Sl), 1e-12 * m.cohesion) << i;
        EXPECT_LE(J.S, z * m.ft * (1 + 1e-12));  // below Y-Geo's z f_t
      }
    }
  }
  EXPECT_EQ(breakStep, N);
  EXPECT_EQ(J.st.mode[0], std::uint8_t(FailureMode::Mixed));
  EXPECT_EQ(J.st.failureTime[0], double(N));
  std::printf("  mixed: broke at sample %d of t_i = i/(N - 1/2) (crossing t = 1 between %d and %d)\n", breakStep, N - 1, N);
}

// After breakage: no tension, no shear, no compression; nothing more breaks or dissipates.
TEST(JointLaw, BrokenJointCarriesNothing) {
  const FractureMaterial m = Twc();
  Single J(m);
  const double dt = PeakOpening(m), L = SoftLength(m, m.GI, m.ft);
  PullToBreak(J, false, 0, dt, L, 100, 2000);
  ASSERT_TRUE(J.st.jointBroken(0));
  const double Phi = J.st.dissipated[0], tf = J.st.failureTime[0];
  const double paths[][2] = {{2 * (dt + L), 0}, {3 * L, 1e-4}, {dt, -2e-5}, {0, 1e-5}, {-1e-7, 0}, {-1e-6, 3e-6}};
  for (const auto& q : paths) {
    J.at(q[0], q[1], 99.0);
    EXPECT_EQ(J.broke, 0u);
    for (double v : J.f) EXPECT_EQ(v, 0.0) << q[0] << " " << q[1];
  }
  EXPECT_EQ(J.st.dissipated[0], Phi);
  EXPECT_EQ(J.st.failureTime[0], tf);
  EXPECT_EQ(J.stored(), 0.0);
  // The pointwise law on a broken end.
  double Dmax = 1, sigma = 1, tau = 1;
  SliderState slider;
  slider.offset = 0;
  EXPECT_EQ(JointEndTraction(m, kH, -1e-6, 1e-6, Dmax, slider, sigma, tau), JointEndStatus::Broken);
  EXPECT_EQ(sigma, 0.0);
  EXPECT_EQ(tau, 0.0);
}

// Load past the peak to D = 0.5, unload into compression, reload: the unload/reload path is the
// damaged secant (to w/4, w = delta_t/Delta), below the loading curve, the damage and dissipated
// energy stay put, the reload peak is z(0.5) f_t, the cycle's work is the trapezoid error of the
// damaged curve (>= 0: energy never created), and loading on follows the softening curve again.
TEST(JointLaw, UnloadReloadFollowsTheDamagedSecant) {
  const FractureMaterial m = Twc();
  Single J(m);
  const double dt = PeakOpening(m), L = SoftLength(m, m.GI, m.ft);
  const int Npre = 500, N = 10000;
  const double Delta = 0.5 * L / N;
  Work w, c;  // the whole history; the cycle alone
  bool cycling = false;
  auto go = [&](double d) {
    J.at(d, 0);
    w.add(d, 0, J.S, J.T);
    if (cycling) c.add(d, 0, J.S, J.T);
  };
  for (int i = 1; i <= Npre; ++i) go(dt * i / Npre);
  for (int i = 1; i <= N; ++i) go(dt + i * Delta);
  const double dStar = dt + N * Delta, Wload = w.W;
  const double Ds = J.st.damage[0], Phi = J.st.dissipated[0];
  EXPECT_NEAR(Ds, 0.5, 1e-12);
  const double z = ZDesign(Ds), Dl = dt + Ds * L, wc = dt / Dl;
  EXPECT_NEAR(J.S, z * m.ft, 1e-12 * m.ft);
  EXPECT_NEAR(z, 0.30413807418037345, 1e-11);  // z(0.5), mpmath
  // Dissipation at D = 0.5: the loading work minus the stored energy z f_t Delta (1/2 + w/6); the
  // state's value is a left Riemann sum of the decreasing curve: 0 <= Phi - exact <= f_t Delta (1 - z).
  const double psi = z * m.ft * Dl * (0.5 + wc / 6);
  const double exactPhi = 2.0 / 3.0 * m.ft * dt + m.ft * L * IntegrateZ(0, Ds) - psi;
  EXPECT_GE(Phi - exactPhi, -1e-12 * exactPhi);
  EXPECT_LE(Phi - exactPhi, m.ft * Delta * (1 - z) + 1e-12 * exactPhi);
  EXPECT_NEAR(J.stored(), psi, 1e-12 * psi);
  // Unload to 0 in M1 steps, on to -delta_t; reload from -delta_t to 0, then to dStar in M2 steps.
  const int M1 = 777, M2 = 1000, K = 10;
  double peak = 0;
  auto check = [&](double d) {
    EXPECT_EQ(J.st.damage[0], Ds);
    EXPECT_EQ(J.st.dissipated[0], Phi);
    if (d >= 0) {
      const double secant = z * m.ft * d / Dl;
      EXPECT_NEAR(J.S, z * m.ft * Shape(d / Dl, wc), 1e-12 * m.ft) << d;
      EXPECT_LE(std::fabs(J.S - secant), 0.25 * wc * z * m.ft * (1 + 1e-9) + 1e-12 * m.ft) << d;
      // below the loading curve at the same opening: f_t (2r - r^2) before delta_t, z(D) f_t after
      const double env = d <= dt ? m.ft * (2 * d / dt - (d / dt) * (d / dt)) : ZDesign((d - dt) / L) * m.ft;
      EXPECT_LE(J.S, env * (1 + 1e-12)) << d;
    } else {
      EXPECT_NEAR(J.S, m.pn * d / kH, 1e-12 * m.pn * dt / kH) << d;
    }
    peak = std::max(peak, J.S);
  };
  c.d = dStar, c.S = J.S, cycling = true;
  for (int j = 1; j <= M1; ++j) go(dStar * (1 - double(j) / M1)), check(dStar * (1 - double(j) / M1));
  for (int j = 1; j <= K; ++j) go(-dt * j / K), check(-dt * j / K);
  for (int j = K - 1; j >= 0; --j) go(-dt * j / K), check(-dt * j / K);
  peak = 0;
  for (int j = 1; j <= M2; ++j) go(dStar * j / M2), check(dStar * j / M2);
  const double Wcycle = c.W;
  cycling = false;
  EXPECT_NEAR(peak, 0.30413807418037345 * m.ft, 1e-11 * m.ft);  // z(0.5) f_t
  // At fixed damage the force is conservative: the exact cyclic work is 0. The damaged curve is a
  // parabola on [0, dStar] (sigma'' = -2 w z f_t / Delta^2) and linear in compression, so the
  // trapezoid gives exactly dStar (h2^2 - h1^2) sigma'' / 12 with h1 = dStar/M1, h2 = dStar/M2:
  // positive (M2 > M1), and tiny.
  const double h1 = dStar / M1, h2 = dStar / M2, f2 = -2 * wc * z * m.ft / (Dl * Dl);
  const double predicted = dStar * (h2 * h2 - h1 * h1) * f2 / 12;
  EXPECT_GT(predicted, 0.0);
  // Rounding: 1800 additions to a sum of up to 2 J/m (ulp 4.4e-16): < 1e-12 Wload.
  EXPECT_NEAR(Wcycle, predicted, 1e-12 * Wload);
  EXPECT_LT(1e-12 * Wload, 0.05 * predicted);  // so the check above resolves the prediction
  EXPECT_GE(Wcycle, 0.0);
  std::printf("  unload/reload at D = %.15f: reload peak / f_t = %.12f, cyclic work %.4e J/m (predicted %.4e), "
              "dissipated - exact = %.3e J/m (bound %.3e), w = %.2e\n",
              Ds, peak / m.ft, Wcycle, predicted, Phi - exactPhi, m.ft * Delta * (1 - z), wc);
  // Over the whole history the joint took in more than it stores.
  EXPECT_GT(w.W - J.stored(), 0.99 * Phi);
  // Loading on past dStar: back on the softening curve, the damage grows again.
  for (int i = 1; i <= 100; ++i) {
    const double d = dStar + i * Delta;
    go(d);
    EXPECT_NEAR(J.S, ZDesign((d - dt) / L) * m.ft, 1e-10 * m.ft) << i;
  }
  EXPECT_GT(J.st.damage[0], Ds);
  EXPECT_GT(J.st.dissipated[0], Phi);
}

// Random mixed paths in the open half-plane that damage the joint (D up to 0.7) and come back to
// the origin: the work done on the joint equals stored + dissipated energy at every step (to the
// derived quadrature bound), the dissipation never decreases by more than a step's quadrature
// bound, and the closed path's work is >= 0.
TEST(JointLaw, RandomPathsNeverCreateEnergy) {
  const FractureMaterial m = Twc();
  const double dt = PeakOpening(m), st = PeakSlip(m, m.cohesion);
  const double LI = SoftLength(m, m.GI, m.ft), LII = SoftLength(m, m.GII, m.cohesion);
  std::mt19937_64 rng(20240531);
  auto uniform = [&] { return double(rng() >> 11) * 0x1.0p-53; };
  for (int trial = 0; trial < 3; ++trial) {
    Single J(m);
    std::vector<std::pair<double, double>> way{{0, 0}};
    for (int k = 0; k < 12; ++k)  // D <= hypot(0.5, 0.5) < 1: never breaks
      way.emplace_back(uniform() * (dt + 0.5 * LI), (2 * uniform() - 1) * (st + 0.5 * LII));
    way.emplace_back(0, 0);
    Work w;
    double tol = 0, prevPhi = 0, S0 = 0, T0 = 0, maxDrop = 0;
    const double eps = 2e-10;  // step length [m]: s_t / 22
    J.at(0, 0);
    for (std::size_t k = 1; k < way.size(); ++k) {
      const auto [da, sa] = way[k - 1];
      const auto [db, sb] = way[k];
      const int n = std::max(1, int(std::ceil(std::hypot(db - da, sb - sa) / eps)));
      for (int i = 1; i <= n; ++i) {
        const double d0 = w.d, s0 = w.s, D0 = J.st.damage[0];
        const double d = da + (db - da) * i / n, s = sa + (sb - sa) * i / n;
        J.at(d, s);
        w.add(J.d, J.s, J.S, J.T);
        // Between samples the force is the conservative field at the previous damage D0, whose
        // components have Lipschitz constants k = z f (1 + w)/Delta (2 f_t/delta_t = p_n/h intact):
        // |trapezoid - its work| <= k_n dd^2/2 + k_s ds^2/2 + (|dS| |dd| + |dT| |ds|)/2.
        const double z = SofteningZ(D0), Dl = dt + D0 * LI, Sl = st + D0 * LII;
        const double kn = z * m.ft * (1 + dt / Dl) / Dl, ks = z * m.cohesion * (1 + st / Sl) / Sl;
        const double dd = J.d - d0, ds = J.s - s0;
        const double stepTol =
            0.5 * (kn * dd * dd + ks * ds * ds + std::fabs(J.S - S0) * std::fabs(dd) + std::fabs(J.T - T0) * std::fabs(ds));
        tol += stepTol;
        S0 = J.S, T0 = J.T;
        const double Phi = J.st.dissipated[0];
        // A slide is booked as the trapezoid's work less the spring's gain, which can fall short
        // of zero by the step's quadrature error (where the bound moves against the slip).
        if (Phi < prevPhi) maxDrop = std::max(maxDrop, (prevPhi - Phi) / stepTol);
        ASSERT_GE(Phi, prevPhi - stepTol - 1e-15 * Phi);
        prevPhi = Phi;
        ASSERT_NEAR(w.W, J.stored() + Phi, tol + 1e-12 * (w.W + Phi)) << trial << " " << k << " " << i;
      }
    }
    EXPECT_FALSE(J.st.broken[0]);
    EXPECT_GT(J.st.damage[0], 0.2);
    EXPECT_LT(J.stored(), 1e-20 * prevPhi);  // back at the origin (positions rebuilt from sums: rounding only)
    EXPECT_GT(prevPhi, 1.0);     // J/m: a good share of G_I, G_II was spent
    EXPECT_GE(w.W, -tol);
    EXPECT_NEAR(w.W, prevPhi, tol + 1e-12 * prevPhi);
    EXPECT_LT(tol, 1e-3 * prevPhi);  // the bound is tight enough to mean something
    std::printf("  random path %d: D_max %.3f, closed-path work %.6f J/m, dissipated %.6f J/m, |diff| %.1e (bound %.1e), "
                "largest drop of the dissipation %.2f of its step's bound\n",
                trial, J.st.damage[0], w.W, prevPhi, std::fabs(w.W - prevPhi), tol, maxDrop);
  }
}

// A damaged end under compression driven round closed loops in (delta, s) that change sigma_n
// (1 and 3 MPa) at fixed damage, both ways round. Munjiza's secant unloading with f_s following
// sigma_n did net work on such loops (energy out of nothing one way round: the curl of tau in
// delta); the slider cannot: each loop's work done on the joint is >= 0 and equals what it
// dissipated (stored energy back where it started), to the trapezoid's bound.
TEST(JointLaw, ClosedLoopsUnderChangingCompressionCreateNoEnergy) {
  const FractureMaterial m = Twc();
  auto opening = [&](double sn) { return -sn * kH / m.pn; };  // the closing that holds sigma_n
  const double d1 = opening(1e6), d2 = opening(3e6), dMid = opening(2e6);
  const double fs = m.cohesion + 2e6 * m.tanPhi, st = PeakSlip(m, fs), L = SoftLength(m, m.GII, fs);
  for (int way = 0; way < 2; ++way) {
    Single J(m);
    J.at(dMid, 0);
    Work w;
    w.d = dMid, w.S = J.S;
    const int N = 20000;
    const double sStar = st + 0.4 * L;  // D = 0.4 at sigma_n = 2 MPa
    for (int i = 1; i <= N; ++i) J.at(dMid, sStar * i / N), w.add(J.d, J.s, J.S, J.T);
    const double D0 = J.st.damage[0];
    EXPECT_NEAR(D0, 0.4, 1e-3);
    // To the loop's corner (d1, s_a), then 10 loops: s between s_a and s_b, delta between d1 and d2.
    const double sa = 0.9 * sStar, sb = 0.3 * sStar;
    const int M = 4000;
    auto leg = [&](double da, double sa_, double db, double sb_) {
      for (int i = 1; i <= M; ++i)
        J.at(da + (db - da) * i / M, sa_ + (sb_ - sa_) * i / M), w.add(J.d, J.s, J.S, J.T);
    };
    leg(dMid, sStar, d1, sa);
    const double W0 = w.W, Phi0 = J.st.dissipated[0], stored0 = J.stored();
    double bound = 0;
    for (int loop = 0; loop < 10; ++loop) {
      if (way == 0) leg(d1, sa, d1, sb), leg(d1, sb, d2, sb), leg(d2, sb, d2, sa), leg(d2, sa, d1, sa);
      else leg(d1, sa, d2, sa), leg(d2, sa, d2, sb), leg(d2, sb, d1, sb), leg(d1, sb, d1, sa);
    }
    // Trapezoid bound per step |dT| |ds| / 2 + |dS| |dd| / 2 (the fields are linear between samples
    // but for the bound's moves): the shear jumps by at most 2 tau_M per reversal.
    bound = 4 * 10 * (2 * fs * (sa - sb) / M + m.pn / kH * (d1 - d2) * (d1 - d2) / M) + 1e-12 * W0;
    const double Wloops = w.W - W0, dPhi = J.st.dissipated[0] - Phi0, dStored = J.stored() - stored0;
    std::printf("  loops %s: work done on the joint %.6e J/m, dissipated %.6e, stored change %.1e, D %.6f -> %.6f\n",
                way ? "clockwise" : "anticlockwise", Wloops, dPhi, dStored, D0, J.st.damage[0]);
    EXPECT_EQ(J.st.damage[0], D0) << "the loops stay below the damage reached";
    EXPECT_GT(Wloops, 0.0) << "a closed loop gave energy out";
    EXPECT_NEAR(Wloops, dPhi + dStored, bound);
    EXPECT_NEAR(dStored, 0.0, 1e-9 * W0);
  }
}

// Below the peak with no slip, "munjiza-mixed" gives the forces of joint.hpp's JointForces, and
// "elastic" is JointForces itself; with slip the pre-peak shear is Munjiza's parabola in c.
TEST(JointLaw, PrePeakMatchesTheIntactJointForces) {
  const FractureMaterial m = Twc();
  const JointMaterial e{m.pn, m.pt, m.ft};
  // Four joints, rotated, of different lengths and h, opened (below the peak) or closed by a
  // translation along n: the slip is then rounding only (~1e-17 m).
  const double theta[4] = {0.3, 2.1, -1.2, 0.8}, hh[4] = {1.5e-3, 0.8e-3, 2.2e-3, 1.1e-3};
  const double open[4][2] = {{0.3, 0.3}, {-2.0, -2.0}, {0.95, 0.95}, {0.0, 0.0}};  // units of delta_t
  std::vector<double> x;
  std::vector<Joint> joints;
  for (int j = 0; j < 4; ++j) {
    const double ux = std::cos(theta[j]), uy = std::sin(theta[j]), nx = uy, ny = -ux;
    const double cx = 0.37 * j, cy = -0.21 * j, len = 0.8 + 0.1 * j, dtj = 2 * hh[j] * m.ft / m.pn;
    const double a[2] = {cx - 0.5 * len * ux, cy - 0.5 * len * uy}, b[2] = {cx + 0.5 * len * ux, cy + 0.5 * len * uy};
    const std::int32_t base = std::int32_t(x.size() / 2);
    x.insert(x.end(), {a[0], a[1], b[0], b[1], a[0] + open[j][0] * dtj * nx, a[1] + open[j][0] * dtj * ny,
                       b[0] + open[j][1] * dtj * nx, b[1] + open[j][1] * dtj * ny});
    joints.push_back({base, base + 1, base + 2, base + 3, hh[j]});
  }
  const std::size_t nd = x.size();
  std::vector<double> f0(nd, 0.0), fe(nd, 0.0), fm(nd, 0.0);
  JointForces(0, 4, joints.data(), e, x.data(), f0.data());
  JointState st;
  st.resize(4);
  const JointLawEntry* elastic = FindJointLaw("elastic");
  const JointLawEntry* munjiza = FindJointLaw("munjiza-mixed");
  ASSERT_NE(elastic, nullptr);
  ASSERT_NE(munjiza, nullptr);
  EXPECT_EQ(elastic->forces(0, 4, joints.data(), &e, st, x.data(), fe.data(), 0.0), 0u);
  EXPECT_EQ(munjiza->forces(0, 4, joints.data(), &m, st, x.data(), fm.data(), 0.0), 0u);
  double scale = 0;
  for (double v : f0) scale = std::max(scale, std::fabs(v));
  ASSERT_GT(scale, 0.0);
  for (std::size_t i = 0; i < nd; ++i) {
    EXPECT_EQ(fe[i], f0[i]) << i;
    // Rounding of the positions leaves slips ~1e-17 m, where the two shear laws agree to first
    // order (p_t s / h; relative difference s/(2 s_t) ~ 1e-9 of a 0.1 Pa shear): what is left
    // is rounding of the normal law, a few ulps.
    EXPECT_NEAR(fm[i], f0[i], 1e-14 * scale) << i;
  }
  for (int j = 0; j < 4; ++j) {
    EXPECT_EQ(st.damage[2 * j], 0.0);
    EXPECT_EQ(st.damage[2 * j + 1], 0.0);
    EXPECT_EQ(st.broken[j], 0);
    EXPECT_EQ(st.dissipated[j], 0.0);
    EXPECT_TRUE(std::isnan(st.failureTime[j]));
  }
  // Pre-peak shear: tau = c (2q - q^2), q = |s|/s_t; the same sign as s.
  const double stp = PeakSlip(m, m.cohesion);
  for (double q : {-0.9, -0.2, 0.1, 0.5, 1.0}) {
    double Dmax = 0, sigma, tau;
    SliderState slider;
    EXPECT_EQ(JointEndTraction(m, kH, 0.4 * PeakOpening(m), q * stp, Dmax, slider, sigma, tau), JointEndStatus::Intact);
    const double a = std::fabs(q);
    EXPECT_NEAR(tau, (q < 0 ? -1 : 1) * m.cohesion * (2 * a - a * a), 1e-12 * m.cohesion) << q;
    EXPECT_NEAR(sigma, m.ft * (2 * 0.4 - 0.16), 1e-12 * m.ft);
    EXPECT_EQ(Dmax, 0.0);
  }
}

// The registry: both built-in laws, nullptr for an unknown name, and a law of this file's own,
// with a parameter of its own, registered in one line: its option is read with the others
// (FdemOptionsFromOptions), and its kernel breaks a joint at the opening that option gave.
namespace {
// "test-brittle": a linear spring k = p_n / h in opening and p_t / h in slip, and an end breaks
// once it opens past breakOpening (-fdem_test_break_opening), its own parameter.
struct BrittleTestLaw {
  static constexpr const char* kName = "test-brittle";
  static constexpr const char* kHelp = "test-brittle breaks at a fixed opening (a test's law)";
  static constexpr bool kBreaks = true;
  struct Parameters {
    double breakOpening = 1e-6;  // [m]
    void visit(ParameterVisitor& v) { v.real("-test_break_opening", "Opening at which an end breaks [m]", breakOpening); }
  };
  static std::string Check(const Parameters& p) {
    return p.breakOpening > 0 ? "" : "-fdem_test_break_opening must be > 0, got " + std::to_string(p.breakOpening);
  }
  struct Material {
    JointMaterial shared;
    double breakOpening;
  };
  static Material MakeMaterial(const JointMaterial& shared, const Parameters& p) { return {shared, p.breakOpening}; }
  static std::size_t Forces(std::size_t begin, std::size_t end, const Joint* joints, const Material& m,
                            JointState& state, const double* x, double* f, double) {
    std::size_t broke = 0;
    for (std::size_t j = begin; j < end; ++j) {
      const Joint& J = joints[j];
      const double tx = x[2 * J.b1] - x[2 * J.a1], ty = x[2 * J.b1 + 1] - x[2 * J.a1 + 1];
      const double L = std::sqrt(tx * tx + ty * ty), ux = tx / L, uy = ty / L, nx = uy, ny = -ux;
      const std::int32_t one[2] = {J.a1, J.b1}, two[2] = {J.a2, J.b2};
      for (int k = 0; k < 2; ++k) {
        if (state.broken[j] >> k & 1) continue;
        const double dx = x[2 * two[k]] - x[2 * one[k]], dy = x[2 * two[k] + 1] - x[2 * one[k] + 1];
        const double delta = dx * nx + dy * ny, slip = dx * ux + dy * uy;
        if (delta > m.breakOpening) {
          state.broken[j] |= static_cast<std::uint8_t>(1u << k), ++broke;
          continue;
        }
        const double sigma = m.shared.pn * delta / J.h, tau = m.shared.pt * slip / J.h, w = 0.5 * L;
        const double fx = w * (sigma * nx + tau * ux), fy = w * (sigma * ny + tau * uy);
        f[2 * one[k]] += fx, f[2 * one[k] + 1] += fy, f[2 * two[k]] -= fx, f[2 * two[k] + 1] -= fy;
      }
    }
    return broke;
  }
  static double StoredEnergy(std::size_t begin, std::size_t end, const Joint* joints, const Material& m,
                             const JointState& state, const double* x) {
    double W = 0;
    for (std::size_t j = begin; j < end; ++j)
      W += JointEnergy(joints[j], x, [&](int k, double delta, double slip) {
        return (state.broken[j] >> k & 1) ? 0.0 : 0.5 * (m.shared.pn * delta * delta + m.shared.pt * slip * slip) / joints[j].h;
      });
    return W;
  }
  static JointStrength Strength(const Material& m) { return {0.0, 0.0, m.shared.ft}; }
};
}  // namespace

TEST(JointLaw, RegistryFindsBuiltInAndUserLaws) {
  ASSERT_NE(FindJointLaw("munjiza-mixed"), nullptr);
  ASSERT_NE(FindJointLaw("elastic"), nullptr);
  EXPECT_EQ(FindJointLaw("no-such-law"), nullptr);
  EXPECT_NE(FindJointLaw("munjiza-mixed")->insertionOffsets, nullptr);  // it starts inserted joints loaded
  EXPECT_EQ(FindJointLaw("elastic")->strength, nullptr);                 // it never breaks: no strength
  const auto names = JointLawNames();
  EXPECT_NE(std::find(names.begin(), names.end(), "munjiza-mixed"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "elastic"), names.end());

  const bool had = std::find(names.begin(), names.end(), "test-brittle") != names.end();  // (a repeated run)
  const JointLawEntry* elastic = FindJointLaw("elastic");
  RegisterJointLaw<BrittleTestLaw>();  // the one line that adds a law
  const JointLawEntry* law = FindJointLaw("test-brittle");
  ASSERT_NE(law, nullptr);
  EXPECT_TRUE(law->breaks);
  EXPECT_EQ(law->insertionOffsets, nullptr);
  EXPECT_EQ(JointLawNames().size(), names.size() + !had);
  EXPECT_EQ(FindJointLaw("elastic"), elastic);  // an entry stays where it was when a law is added
  RegisterJointLaw<BrittleTestLaw>();  // replaces, does not duplicate
  EXPECT_EQ(JointLawNames().size(), names.size() + !had);

  // Its option, read as every law's are, by the application's one options pass.
  PetscOptionsSetValue(nullptr, "-fdem_joint_law", "test-brittle");
  PetscOptionsSetValue(nullptr, "-fdem_test_break_opening", "3e-7");
  breakout::MechanicsOptions mech;
  breakout::FdemOptions fo;
  const PetscErrorCode err = breakout::FdemOptionsFromOptions(PETSC_COMM_WORLD, mech, fo);
  PetscOptionsClearValue(nullptr, "-fdem_joint_law");
  PetscOptionsClearValue(nullptr, "-fdem_test_break_opening");
  ASSERT_EQ(err, 0);
  ASSERT_EQ(fo.jointLaw.name, "test-brittle");
  ASSERT_NE(fo.jointLaw.parameters, nullptr);
  EXPECT_EQ(static_cast<const BrittleTestLaw::Parameters*>(fo.jointLaw.parameters.get())->breakOpening, 3e-7);

  // Its kernel through the registry, with the material built from that choice: intact at an
  // opening of 2e-7 m (the spring's force), broken at 4e-7 m, past the 3e-7 m of its option.
  const JointMaterial shared{2.35e11, 2.35e12, 0.81e6};
  JointStrength strength;
  const auto material = JointLawMaterial(fo.jointLaw, shared, &strength);
  ASSERT_NE(material, nullptr);
  EXPECT_EQ(strength.ft, shared.ft);
  Joint J{0, 1, 2, 3, kH};
  JointState st;
  st.resize(1);
  for (const double open : {2e-7, 4e-7}) {
    // Edge 1 from (0, 0) to (1, 0); its copy opened by `open` along the normal (0, -1) of edge 1.
    std::vector<double> x{0, 0, 1, 0, 0, -open, 1, -open}, f(8, 0.0);
    const std::size_t broke = law->forces(0, 1, &J, material.get(), st, x.data(), f.data(), 0.0);
    if (open < 3e-7) {
      EXPECT_EQ(broke, 0u);
      EXPECT_NEAR(f[1], -0.5 * shared.pn * open / kH, 1e-9 * shared.pn * open / kH);  // pulled towards the copy
      EXPECT_NEAR(law->storedEnergy(0, 1, &J, material.get(), st, x.data()), 0.5 * shared.pn * open * open / kH,
                  1e-9 * shared.pn * open * open / kH);
    } else {
      EXPECT_EQ(broke, 2u);
      EXPECT_EQ(st.broken[0], 3);
      for (double v : f) EXPECT_EQ(v, 0.0);
    }
  }
  // Parameters of one law under another's name are refused, not reinterpreted.
  JointLawChoice mismatched = JointLawChoice::Of<BrittleTestLaw>({});
  mismatched.name = "munjiza-mixed";
  EXPECT_EQ(JointLawMaterial(mismatched, shared), nullptr);
  // What a run decides from the law (fracture, contact, solids, the elastic references):
  EXPECT_TRUE(JointLawBreaks("munjiza-mixed"));
  EXPECT_FALSE(JointLawBreaks("elastic"));
  EXPECT_FALSE(JointLawBreaks("no-such-law"));
  EXPECT_TRUE(JointLawBreaks("test-brittle"));
}

// The four nodal forces of a joint sum to zero in every regime: intact open, closed with slip,
// damaged mixed, one end broken, both broken. Also: one broken end transmits nothing while the
// other still holds, and the joint does not count as broken.
TEST(JointLaw, NodalForcesBalanceInEveryRegime) {
  const FractureMaterial m = Twc();
  const double dt = PeakOpening(m), st = PeakSlip(m, m.cohesion);
  const double LI = SoftLength(m, m.GI, m.ft), LII = SoftLength(m, m.GII, m.cohesion);
  Single J(m, 0.4);
  auto balanced = [&](const char* regime) {
    double sx = 0, sy = 0, mag = 0;
    for (int n = 0; n < 4; ++n) sx += J.f[2 * n], sy += J.f[2 * n + 1], mag += std::hypot(J.f[2 * n], J.f[2 * n + 1]);
    EXPECT_LE(std::fabs(sx), 1e-15 * mag) << regime;
    EXPECT_LE(std::fabs(sy), 1e-15 * mag) << regime;
    return mag;
  };
  J.atEnds(0.3 * dt, 0.2 * st, 0.7 * dt, -0.4 * st);
  EXPECT_GT(balanced("intact open"), 0.0);
  J.atEnds(-3 * dt, 0.9 * st, -1 * dt, 0.5 * st);
  EXPECT_GT(balanced("closed, slipping"), 0.0);
  J.atEnds(dt + 0.3 * LI, st + 0.2 * LII, dt + 0.1 * LI, -(st + 0.4 * LII));
  EXPECT_GT(balanced("damaged, mixed"), 0.0);
  EXPECT_GT(J.st.damage[0], 0.0);
  EXPECT_GT(J.st.damage[1], 0.0);
  EXPECT_EQ(J.st.broken[0], 0);
  // End 0 pulled past delta_c, end 1 held damaged: end 0 breaks alone.
  J.atEnds(dt + 1.2 * LI, 0, dt + 0.1 * LI, -(st + 0.4 * LII), 7.0);
  EXPECT_GT(balanced("one end broken"), 0.0);
  EXPECT_EQ(J.broke, 1u);
  EXPECT_EQ(J.st.broken[0], 1);
  EXPECT_FALSE(J.st.jointBroken(0));
  EXPECT_EQ(J.st.mode[0], std::uint8_t(FailureMode::I));
  EXPECT_EQ(J.st.failureTime[0], 7.0);
  for (int c : {0, 1, 4, 5}) EXPECT_EQ(J.f[c], 0.0) << c;   // a1, a2: end 0 carries nothing
  EXPECT_GT(std::hypot(J.f[2], J.f[3]), 0.0);               // b1, b2: end 1 still holds
  // End 1 broken in shear later: the joint is broken, the mode stays that of the first end.
  J.atEnds(dt + 1.2 * LI, 0, 0.5 * dt, st + 1.5 * LII, 9.0);
  EXPECT_EQ(J.st.broken[0], 3);
  EXPECT_TRUE(J.st.jointBroken(0));
  EXPECT_EQ(J.st.mode[0], std::uint8_t(FailureMode::I));
  EXPECT_EQ(J.st.failureTime[0], 7.0);
  for (double v : J.f) EXPECT_EQ(v, 0.0);
}

// A strip of nj joints: joint j ties nodes (2j, 2j + 2) of side 1 to (2j + 1, 2j + 3) of side 2, so
// consecutive joints share two nodes; length scales kH within +-20 %.
std::vector<Joint> JointStrip(std::size_t nj, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Joint> joints(nj);
  for (std::size_t j = 0; j < nj; ++j)
    joints[j] = {static_cast<std::int32_t>(2 * j), static_cast<std::int32_t>(2 * j + 2),
                 static_cast<std::int32_t>(2 * j + 1), static_cast<std::int32_t>(2 * j + 3), kH * (1 + 0.2 * u(rng))};
  return joints;
}

// The chunked joint loop (vector lanes for the intact ends, the rest joint by joint) against the
// one-by-one loop: forces and every state array bit for bit, over steps that take ends from intact
// through damage to breakage, with and without reference offsets, across more than two chunks and a
// partial last one, and with joints that share nodes (the scatter order matters).
TEST(JointLaw, ChunkedJointForcesEqualOneByOneBitForBit) {
  const FractureMaterial m = Twc();
  const std::size_t nj = 3 * kJointChunk + 17, nn = 2 * nj + 2;
  std::mt19937 rng(7);
  const std::vector<Joint> joints = JointStrip(nj, rng);  // edges of length kH along x
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> x(2 * nn);
  for (std::size_t k = 0; k < nn; ++k) x[2 * k] = kH * static_cast<double>(k / 2), x[2 * k + 1] = 0;
  JointState a;
  a.resize(nj);
  // Some ends damaged already, some joints half broken or broken, offsets on the last third.
  for (std::size_t j = 0; j < nj; ++j) {
    if (j % 11 == 3) a.damage[2 * j] = 0.3, a.slider[2 * j].offset = 1e-9 * u(rng);
    if (j % 13 == 5) a.broken[j] = 2, a.damage[2 * j + 1] = 1;
    if (j % 19 == 9) a.broken[j] = 1, a.damage[2 * j] = 1;
    if (j % 17 == 7) a.broken[j] = 3, a.damage[2 * j] = a.damage[2 * j + 1] = 1;
  }
  a.offsetBegin = 2 * nj / 3;
  for (std::size_t j = a.offsetBegin; j < nj; ++j)
    for (int q = 0; q < 4; ++q) a.offset[4 * j + q] = 2e-9 * u(rng);
  JointState b = a;
  // Side 2 drifts away (-y opens: the normal points from side 1 to side 2) and along x, each node at
  // its own rate r^4 (r uniform in [0, 1]: most slow, some fast), plus a jitter of a hundredth of
  // the peak opening: over 400 steps the fast ends soften and break, the slowest stay intact.
  const double dt = 2 * kH * m.ft / m.pn, LI = m.GI / (kZIntegral * m.ft);
  std::vector<double> rate(nn);
  for (double& r : rate) r = std::pow(0.5 * (1 + u(rng)), 4);
  std::size_t brokeA = 0, brokeB = 0;
  for (int step = 0; step < 400; ++step) {
    for (std::size_t k = 1; k < nn; k += 2)
      x[2 * k] += rate[k] * 0.002 * LI + 0.01 * dt * u(rng), x[2 * k + 1] -= rate[k] * 0.005 * LI + 0.01 * dt * u(rng);
    std::vector<double> fa(2 * nn, 0.0), fb(2 * nn, 0.0);
    for (auto [first, last] : {std::pair<std::size_t, std::size_t>{0, a.offsetBegin}, {a.offsetBegin, nj}}) {
      if (first == 0) {
        brokeA += JointForcesFractureRangeOneByOne<false>(first, last, joints.data(), m, a, x.data(), fa.data(), step);
        brokeB += JointForcesFractureRange<false>(first, last, joints.data(), m, b, x.data(), fb.data(), step);
      } else {
        brokeA += JointForcesFractureRangeOneByOne<true>(first, last, joints.data(), m, a, x.data(), fa.data(), step);
        brokeB += JointForcesFractureRange<true>(first, last, joints.data(), m, b, x.data(), fb.data(), step);
      }
    }
    for (std::size_t i = 0; i < fa.size(); ++i) ASSERT_EQ(fa[i], fb[i]) << "step " << step << " dof " << i;
    ASSERT_EQ(brokeA, brokeB);
    ASSERT_EQ(a.onsets, b.onsets);
    for (std::size_t i = 0; i < a.damage.size(); ++i) {
      ASSERT_EQ(a.damage[i], b.damage[i]);
      ASSERT_TRUE(a.slider[i].offset == b.slider[i].offset ||
                  (std::isnan(a.slider[i].offset) && std::isnan(b.slider[i].offset)));
      ASSERT_EQ(a.slider[i].tau, b.slider[i].tau);
    }
    for (std::size_t j = 0; j < nj; ++j) {
      ASSERT_EQ(a.broken[j], b.broken[j]);
      ASSERT_EQ(a.mode[j], b.mode[j]);
      ASSERT_EQ(a.dissipated[j], b.dissipated[j]);
      ASSERT_TRUE(a.failureTime[j] == b.failureTime[j] || (std::isnan(a.failureTime[j]) && std::isnan(b.failureTime[j])));
    }
  }
  // The path went through every regime: ends damaged, and ends broken, in both loops alike.
  std::size_t intactJoints = 0;
  for (std::size_t j = 0; j < nj; ++j) intactJoints += a.broken[j] == 0 && a.damage[2 * j] == 0 && a.damage[2 * j + 1] == 0;
  EXPECT_GT(a.onsets, nj / 4);
  EXPECT_GT(brokeA, nj / 10);
  EXPECT_GT(intactJoints, 0u) << "no joint stayed intact: the lanes' path was not exercised at the end";
}

// The elastic (intact-only) joint loop in chunks against the one-by-one loop, bit for bit: joints
// that share nodes, open, closed and past the peak opening, over more than two chunks.
TEST(JointLaw, ChunkedElasticJointForcesEqualOneByOneBitForBit) {
  const JointMaterial m{2.35e11, 2.35e12, 0.81e6};
  const std::size_t nj = 2 * kJointChunk + 29, nn = 2 * nj + 2;
  std::mt19937 rng(11);
  const std::vector<Joint> joints = JointStrip(nj, rng);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> x(2 * nn);
  const double dt = 2 * kH * m.ft / m.pn;
  std::size_t open = 0, closed = 0, pastPeak = 0;
  for (std::size_t k = 0; k < nn; ++k)
    x[2 * k] = kH * static_cast<double>(k / 2) + (k % 2 ? 3 * dt * u(rng) : 0.0), x[2 * k + 1] = k % 2 ? 2 * dt * u(rng) : 0.0;
  for (std::size_t k = 1; k < nn; k += 2) {
    const double delta = -x[2 * k + 1];  // the normal points to -y
    open += delta > 0 && delta < dt, closed += delta < 0, pastPeak += delta > dt;
  }
  std::vector<double> fa(2 * nn, 0.0), fb(2 * nn, 0.0);
  JointForcesOneByOne(0, nj, joints.data(), m, x.data(), fa.data());
  JointForces(0, nj, joints.data(), m, x.data(), fb.data());
  for (std::size_t i = 0; i < fa.size(); ++i) ASSERT_EQ(fa[i], fb[i]) << "dof " << i;
  EXPECT_GT(open, 10u);
  EXPECT_GT(closed, 10u);
  EXPECT_GT(pastPeak, 10u);
}
