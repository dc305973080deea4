// The joint law "munjiza-mixed": the softening and breakage of the joint elements between the coincident
// edges of neighbouring triangles (docs/design.md "Joint element"; Munjiza 2004, "The Combined
// Finite-Discrete Element Method", the combined single and smeared crack model; mixed mode as in
// Mahabadi et al. 2012 (Y-Geo) and Lisjak et al. 2014). Equations are quoted from docs/design.md,
// not by the book's numbers. The intact pre-peak law of joint.hpp is the special case D = 0.
//
// Per joint end (integration point), with opening delta (normal gap, > 0 open), slip s and the
// characteristic length h:
//
//   sigma_n = max(0, -sigma)  compressive normal stress     f_s = c + sigma_n tan(phi)
//   delta_t = 2 h f_t / p_n   peak opening                  s_t = 2 h f_s / p_t   peak slip
//   L_I  = delta_c - delta_t = G_I  / (I_z f_t)   softening lengths ("exact", the default: the
//   L_II = s_c     - s_t     = G_II / (I_z f_s)   area under the softening branch is G exactly)
//       or 3 G_I / f_t, 3 G_II / f_s ("munjiza": Munjiza's codes; dissipates 3 I_z G = 1.159 G)
//   D_I  = max(0, (delta - delta_t) / L_I),  D_II = max(0, (|s| - s_t) / L_II),
//   D    = sqrt(D_I^2 + D_II^2)              (Mahabadi 2012; Lisjak 2014: f_s, s_t and L_II
//                                              from the current sigma_n)
//   z(D) = [1 - (a+b-1)/(a+b) exp(D (a+cb)/((a+b)(1-a-b)))] [a (1-D) + b (1-D)^c],
//          a = 0.63, b = 1.8, c = 6 (Munjiza 2004); z(0) = 1, z'(0) = 0, z(1) = 0, decreasing;
//          I_z = int_0^1 z dD = 0.38630729474394263 (kZIntegral below: mpmath quad to 40 digits;
//          the test recomputes it by composite Gauss-Legendre and SofteningIntegral's adaptive
//          Simpson, both agreeing to 2e-15).
//
// Damage is irreversible: each end stores D_max, the largest D reached, and the traction uses
// D* = max(D, D_max). With D* the law is, for the tensile (open) normal part and the shear part,
//
//   sigma = z(D*) f_t g_w(delta / Delta(D*)),   Delta = delta_t + D* L_I,    w   = delta_t / Delta
//   tau   = z(D*) f_s g_v(|s| / Sigma(D*)) sgn s, Sigma = s_t + D* L_II,     v   = s_t / Sigma
//   g_w(r) = r + w r (1 - r)  for 0 <= r <= 1   (and 1 for r > 1, never reached: see below)
//
// and for the closed normal part sigma = p_n delta / h (the penalty, whatever the damage, until
// the end breaks). Why this form:
//  * D* = 0 (intact): w = 1, Delta = delta_t, z = 1: g_1(r) = 2r - r^2, Munjiza's pre-peak
//    parabola (joint.hpp; tau likewise with f_s and s_t).
//  * Loading in pure mode I (D = D_I >= D_max): Delta(D) = delta, r = 1, sigma = z(D) f_t, the
//    softening curve of docs/design.md; pure mode II likewise tau = z(D) f_s sgn s.
//  * Unloading and reloading (D < D_max) at fixed D_max: a straight secant toward the origin,
//    sigma = z(D_max) f_t delta/Delta(D_max), plus the term w r (1 - r), which keeps a share
//    w = delta_t/Delta of the intact parabola's curvature. w = 1 at damage onset, so the law is
//    continuous there in both components (a pure secant would make the normal traction drop by
//    up to f_t/4 when shear damage starts with 0 < delta < delta_t), and w falls as 1/Delta:
//    for the TWC rock delta_t = 1.0e-8 m, L_I = 3.2e-5 m, so w < 7e-4 once D > 0.5 and the
//    reload path is the secant to within w/4 of z f_t.
//  * In mixed mode, D_I <= D* gives delta <= Delta(D*), so r <= 1 always (likewise shear).
//    The mixed-mode envelope is sigma = z(D) f_t g_w(delta/Delta(D)) <= z(D) f_t: on a path
//    with D_I = D_II it is about z f_t / sqrt(2) (likewise tau), so such a path dissipates about
//    (G_I + G_II)/2 in softening. Y-Geo's sigma = z(D) f_t (about (G_I + G_II)/sqrt(2)) cannot
//    unload consistently with D_max alone: it would need the opening at D_max as a second
//    history variable per end.
//  * Thermodynamic consistency: at fixed D* the tractions derive from the free energy
//        psi = z f_t Delta G_w(delta/Delta) + z f_s Sigma G_v(|s|/Sigma)   (+ p_n delta^2/(2h) closed),
//        G_w(r) = (1+w) r^2/2 - w r^3/3,
//    so any path at fixed damage (unload, reload, loops) does zero net work; and at fixed
//    (delta, s) psi decreases with D* (dpsi/dD = f_t [z' Delta G_w - z Delta' r^2 ((1+w)/2 -
//    2wr/3) + z Delta (r^2/2 - r^3/3) w'] <= 0 for r <= 1, as z' <= 0, Delta' >= 0, w' <= 0), so
//    the dissipation -dpsi/dD dD* >= 0: no cycle creates energy.
//    That holds for the normal part as written. The shear part written the same way would not
//    hold under compression: f_s follows sigma_n, so tau depends on delta while sigma does not
//    depend on s, and closed paths in (delta, s) at fixed D* do net work. Measured: an undamped
//    mesh (tests/test_fracture.cpp, the ejected fragment) gained energy from its damaged joints'
//    vibrations, 4.5 % of the balance by 40 000 steps and a runaway by 60 000 (docs/fracture.md).
//  * Shear of a damaged end: a slider under that curve. From the damage onset on, an end carries
//        tau = k_t (s - s_p),  |tau| <= z(D*) f_s g_v(|s| / Sigma(D*)) = tau_M,   k_t = p_t / h,
//    with the offset s_p (one more history variable per end) moved to the bound whenever the
//    trial k_t (s - s_p) exceeds it (a return map, as for contact friction). While the slip
//    grows, tau_M rises more slowly than k_t s, so the end slides on the bound: on every loading
//    path tau is Munjiza's tau_M exactly, the softening, the Coulomb peak and G_II unchanged.
//    When the slip reverses, the end unloads with the stiffness p_t/h and slides back on -tau_M:
//    the reversal dissipates (friction-like) instead of returning energy at a strength that has
//    moved with sigma_n. The stored shear energy k_t (s - s_p)^2 / 2 does not depend on delta, and
//    the bound's dependence on delta (through f_s) moves only s_p, whose work cap |ds_p| is
//    dissipated: no path creates energy, under compression too. (A secant toward the origin,
//    Munjiza's unloading, would store that energy; the slider keeps the loading curve and drops
//    the reversal's recovery.) At the onset the parabola's energy beyond the spring's,
//    psi_int(s) - tau_M^2 / (2 k_t) >= 0, is dissipated.
//  * Breakage: when D >= 1 the end breaks, stores D_max = 1 and carries nothing from then on,
//    neither tension, shear nor compression: contact takes over (docs/design.md "Joint element").
//    The failure mode is I if D_II = 0 at breakage, II if D_I = 0, mixed otherwise.
//
// Dissipated energy (per unit length at an end; the kernel integrates it with the trapezoidal
// weight L/2 into J/m of thickness): each time D_max grows from D0 to D1 at the current delta,
//     dPhi = psi_n(delta; D0) - psi_n(delta; D1)      (>= 0, see above; psi_n the normal part)
// plus, while the slider slides, the work of its traction over the step's slip less the spring's
// gain, (tau_0 + tau)(trial - tau)/(2 k_t) (cap |ds_p| at a steady bound; see the kernel), and
// the onset term above; and at breakage
// dPhi = psi_coh(delta, s; D0) (the end then stores nothing). psi_coh is the
// cohesive part of psi (the closed-normal penalty energy is not fracture energy: when an end
// breaks closed, its penalty energy p_n delta^2/(2h) is handed to contact, not dissipated).
// Because the kernel holds the damage fixed between two calls, the normal force between two calls
// is the conservative field at the previous D_max, and this rule makes its energy identity exact:
// the work of that field along the path = psi + Phi; the slider's booking is the work its
// traction does in the central-difference update (the mean of the tractions before and after a
// step over the step's slip, as contact friction books it). For a quasi-static
// path refined to zero step it converges to the continuum dissipation; in pure mode I loaded to
// breakage Phi = G_I + (2/3) f_t delta_t ("exact" softening; the test bounds the step error).
// JointEndStoredEnergy gives psi for the energy balance.
//
// Hot loop: plain data (struct of arrays in JointState), one inlined pointwise law per end, no
// allocation, no virtual call; a law is chosen once per step through the registry's function
// pointer (physics/fdem/joint_law.hpp; MunjizaMixedLaw at the end of this file is the law's entry).
// The kernel updates the damage state: call it once per time step (not for extra right-hand
// side evaluations at trial states).
#pragma once
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "physics/fdem/joint.hpp"
#include "physics/fdem/joint_law.hpp"

namespace breakout::fdem {

struct FractureMaterial {
  double pn = 0, pt = 0;     // normal and tangential penalties [Pa]
  double ft = 0, GI = 0;     // tensile strength [Pa], mode I fracture energy [J/m^2]
  double cohesion = 0;       // c [Pa]
  double tanPhi = 0;         // tan of the friction angle (the report's mu)
  double GII = 0;            // mode II fracture energy [J/m^2]
  enum class Softening { Exact, Munjiza } softening = Softening::Exact;
};

enum class JointEndStatus : std::uint8_t {
  Intact,     // D* = 0: pre-peak
  Damaged,    // 0 < D* < 1: softening, or unloading/reloading a damaged end
  BrokenNow,  // broke in this evaluation
  Broken      // was broken before (D_max >= 1): carries nothing
};

enum class FailureMode : std::uint8_t { None = 0, I = 1, II = 2, Mixed = 3 };

// I_z = int_0^1 z(D) dD (mpmath quad, 40 digits: 0.3863072947439426251619...).
inline constexpr double kZIntegral = 0.38630729474394263;

// Munjiza's softening function z(D) (Munjiza 2004; docs/design.md "Joint element"), clamped to
// [0, 1] outside.
inline double SofteningZ(double D) {
  constexpr double a = 0.63, b = 1.8, c = 6.0;
  constexpr double A = (a + b - 1) / (a + b), k = (a + c * b) / ((a + b) * (1 - a - b));
  if (D <= 0) return 1.0;
  if (D >= 1) return 0.0;
  const double u = 1 - D, u2 = u * u, u6 = u2 * u2 * u2;  // c = 6
  return (1 - A * std::exp(k * D)) * (a * u + b * u6);
}

// int_0^D z, by adaptive Simpson (tolerance 1e-14; not for the hot loop).
inline double SofteningIntegral(double D) {
  D = std::clamp(D, 0.0, 1.0);
  struct S {
    static double step(double a, double b, double fa, double fm, double fb, double whole, double tol, int depth) {
      const double m = 0.5 * (a + b), lm = 0.5 * (a + m), rm = 0.5 * (m + b);
      const double flm = SofteningZ(lm), frm = SofteningZ(rm);
      const double left = (m - a) / 6 * (fa + 4 * flm + fm), right = (b - m) / 6 * (fm + 4 * frm + fb);
      if (depth <= 0 || std::fabs(left + right - whole) <= 15 * tol) return left + right + (left + right - whole) / 15;
      return step(a, m, fa, flm, fm, left, tol / 2, depth - 1) + step(m, b, fm, frm, fb, right, tol / 2, depth - 1);
    }
  };
  const double fa = SofteningZ(0), fm = SofteningZ(0.5 * D), fb = SofteningZ(D);
  return S::step(0, D, fa, fm, fb, D / 6 * (fa + 4 * fm + fb), 1e-14, 40);
}

// L = factor * G / f: 1/I_z for the exact softening area, 3 for Munjiza's codes.
inline double SofteningFactor(FractureMaterial::Softening s) {
  return s == FractureMaterial::Softening::Exact ? 1.0 / kZIntegral : 3.0;
}

// The scales of one end at its current opening (f_s depends on the compressive normal stress).
struct JointEndScales {
  double fs;   // shear strength c + sigma_n tan(phi)
  double dt;   // peak opening delta_t
  double st;   // peak slip s_t
  double LI;   // delta_c - delta_t
  double LII;  // s_c - s_t (infinite when f_s = 0: no shear strength, no shear damage)
};

inline JointEndScales EndScales(const FractureMaterial& m, double h, double delta) {
  const double sn = delta < 0 ? -m.pn * delta / h : 0.0;  // compressive normal stress
  const double fs = m.cohesion + sn * m.tanPhi, k = SofteningFactor(m.softening);
  return {fs, 2.0 * h * m.ft / m.pn, 2.0 * h * fs / m.pt, k * m.GI / m.ft,
          fs > 0 ? k * m.GII / fs : std::numeric_limits<double>::infinity()};
}

namespace detail {
// The damaged curve g_w and its integral G_w (see the header comment); capped at 1 past r = 1
// (a C1 extension, used only for the energy of the field held at the previous damage).
inline double CurveShape(double r, double w) { return r >= 1 ? 1.0 : r + w * r * (1 - r); }
inline double CurveShapeIntegral(double r, double w) {
  return r >= 1 ? 0.5 + w / 6 + (r - 1) : r * r * (0.5 * (1 + w) - w * r / 3);
}
}  // namespace detail

// Cohesive free energy per unit length of the normal part at damage D (z = z(D)), when open.
inline double NormalCohesiveEnergy(const FractureMaterial& m, const JointEndScales& e, double delta, double D, double z) {
  if (!(delta > 0)) return 0.0;
  const double Dl = e.dt + D * e.LI;
  return z * m.ft * Dl * detail::CurveShapeIntegral(delta / Dl, e.dt / Dl);
}

// Shear energy per unit length of an intact end: f_s s_t G_1(|s|/s_t), the pre-peak parabola's
// integral (C1-extended past s_t), at the current f_s.
inline double IntactShearEnergy(const JointEndScales& e, double slip) {
  if (!(e.fs > 0) || slip == 0) return 0.0;
  return e.fs * e.st * detail::CurveShapeIntegral(std::fabs(slip) / e.st, 1.0);
}

// Shear energy per unit length of a damaged end: its slider's spring, (p_t/h) (s - s_p)^2 / 2.
inline double SliderEnergy(const FractureMaterial& m, double h, double slip, double slipOffset) {
  const double u = slip - slipOffset;
  return 0.5 * m.pt / h * u * u;
}

struct JointEndResult {
  double sigma = 0, tau = 0;  // normal (tension positive) and shear traction [Pa]
  double dissipated = 0;      // fracture energy dissipated in this evaluation [J/m^2]
  double DI = 0, DII = 0;     // the current mode I and II damages (before clamping by D_max)
  JointEndStatus status = JointEndStatus::Intact;
  FailureMode mode = FailureMode::None;  // set when status is BrokenNow
};


// The pointwise law of one end: tractions at (delta, slip); D_max and the slider updated in place
// (D_max = 1 when broken).
// invH = 1/h (the joint loop computes it once for both ends). The intact branch, which nearly
// every end takes nearly every step, is written with one division: with pen = p_n delta/h,
// delta <= delta_t reads pen <= 2 f_t and delta/delta_t = pen/(2 f_t); with a = p_t |s|/(2h),
// |s| <= s_t reads a <= f_s and f_s (2q - q^2) at q = |s|/s_t = a/f_s is 2a - a^2/f_s.
// The intact end (D_max = 0, below both peaks): Munjiza's pre-peak parabola, as joint.hpp writes
// it. True, with the tractions, if the end is intact; the hot loop's inline path.
inline bool JointEndIntactTraction(const FractureMaterial& m, double invH, double delta, double slip, double Dmax,
                                   double& sigma, double& tau) {
  const double pen = m.pn * delta * invH;          // the closed-normal penalty stress (used when delta < 0)
  const double sn = delta < 0 ? -pen : 0.0;        // compressive normal stress
  const double fs = m.cohesion + sn * m.tanPhi;    // Coulomb shear strength
  const double as = std::fabs(slip);
  const double a = 0.5 * m.pt * as * invH;         // |s|/s_t = a/f_s
  if (!(Dmax == 0 && pen <= 2.0 * m.ft && a <= fs)) return false;
  // Opening and closing selected, not branched on: the sign of an intact joint's opening flips
  // with every vibration (joint.hpp measured mispredicted branches 1.5x slower).
  const double q = pen * (0.5 / m.ft), open = m.ft * (2.0 * q - q * q);
  sigma = delta < 0 ? pen : open;
  tau = fs > 0 ? std::copysign(2.0 * a - a * a / fs, slip) : 0.0;
  return true;
}

// JointEndIntactTraction's arithmetic with every branch a select, for vector lanes: the tractions
// are computed whatever the answer (and are the same values where it is true).
inline bool JointEndIntactTractionSelect(const FractureMaterial& m, double invH, double delta, double slip,
                                         double Dmax, double& sigma, double& tau) {
  const double pen = m.pn * delta * invH;
  const double sn = delta < 0 ? -pen : 0.0;
  const double fs = m.cohesion + sn * m.tanPhi;
  const double as = std::fabs(slip);
  const double a = 0.5 * m.pt * as * invH;
  const double q = pen * (0.5 / m.ft), open = m.ft * (2.0 * q - q * q);
  sigma = delta < 0 ? pen : open;
  tau = fs > 0 ? std::copysign(2.0 * a - a * a / fs, slip) : 0.0;
  return (Dmax == 0) & (pen <= 2.0 * m.ft) & (a <= fs);  // (no short circuit: no branch in the lanes)
}

// The law of an end that JointEndIntactTraction has found not intact and that is not broken
// (D_max < 1): softening, the slider, breakage.
inline JointEndResult JointEndEvaluateDamaged(const FractureMaterial& m, double h, double invH, double delta,
                                              double slip, double& Dmax, SliderState& slider) {
  double& slipOffset = slider.offset;
  JointEndResult r;
  const double pen = m.pn * delta * invH;
  const double sn = delta < 0 ? -pen : 0.0;
  const double fs = m.cohesion + sn * m.tanPhi;
  const double as = std::fabs(slip), sgn = slip < 0 ? -1.0 : 1.0;
  const double dt = 2.0 * h * m.ft / m.pn, st = 2.0 * h * fs / m.pt;
  const double k = SofteningFactor(m.softening);
  const JointEndScales e{fs, dt, st, k * m.GI / m.ft, fs > 0 ? k * m.GII / fs : std::numeric_limits<double>::infinity()};
  r.DI = delta > dt ? (delta - dt) / e.LI : 0.0;
  r.DII = (fs > 0 && as > st) ? (as - st) / e.LII : 0.0;
  const double D = std::sqrt(r.DI * r.DI + r.DII * r.DII);
  const bool sliderOn = slipOffset == slipOffset;  // not NaN: the end's slider is on
  const double kt = m.pt / h;                     // its stiffness: the intact tangent p_t / h
  if (D >= 1) {  // breaks: everything the end held is dissipated
    // The slider's share: its spring before the step, tau_0^2/(2 k_t), plus the work of the mean
    // of tau_0 and 0 (the broken end's traction) over the step's slip: tau_0 trial/(2 k_t).
    const double shearAtBreak = sliderOn ? 0.5 * slider.tau * (slip - slipOffset) : IntactShearEnergy(e, slip);
    r.dissipated = NormalCohesiveEnergy(m, e, delta, Dmax, SofteningZ(Dmax)) + shearAtBreak;
    r.mode = r.DII == 0 ? FailureMode::I : r.DI == 0 ? FailureMode::II : FailureMode::Mixed;
    r.status = JointEndStatus::BrokenNow;
    Dmax = 1;
    return r;
  }
  const double Ds = std::max(D, Dmax), z = SofteningZ(Ds);
  if (delta < 0) {
    r.sigma = pen;
  } else {
    const double Dl = dt + Ds * e.LI;
    r.sigma = z * m.ft * detail::CurveShape(delta / Dl, dt / Dl);
  }
  if (Ds > 0) {  // shear: the slider, its strength Munjiza's damaged traction at (delta, s, D*)
    const double Sl = st + Ds * e.LII;
    const double cap = fs > 0 ? z * fs * detail::CurveShape(as / Sl, st / Sl) : 0.0;
    if (!sliderOn) {  // damage onset: the slider starts at Munjiza's traction, sliding
      r.tau = sgn * cap;
      slipOffset = slip - r.tau / kt;
      r.dissipated = IntactShearEnergy(e, slip) - 0.5 * r.tau * r.tau / kt;  // the parabola's beyond the spring's
    } else {
      const double trial = kt * (slip - slipOffset);
      if (std::fabs(trial) > cap) {  // slides: back to the strength
        r.tau = std::copysign(cap, trial);
        // Dissipated: the work of the end's traction over the step's slip, less the spring's gain.
        // The central-difference update does the work of the mean of the tractions before and
        // after the step, (tau_0 + tau)/2 per unit of slip (trial - tau_0)/k_t, so the step
        // dissipates (tau_0 + tau)(trial - tau)/(2 k_t): cap |ds_p| while the end slides at a
        // steady bound, and what the integrator does at a reversal (where cap |ds_p|, the
        // continuum slider's work, booked up to 25 % too much in the ejected-fragment test:
        // one step's slip there is 100 times the spring's elastic range).
        r.dissipated = 0.5 * (slider.tau + r.tau) * (trial - r.tau) / kt;
        slipOffset = slip - r.tau / kt;
      } else {
        r.tau = trial;
      }
    }
    slider.tau = r.tau;
  }
  if (D > Dmax) {  // the damage grows: the normal free energy released at fixed delta
    r.dissipated += NormalCohesiveEnergy(m, e, delta, Dmax, SofteningZ(Dmax)) - NormalCohesiveEnergy(m, e, delta, D, z);
    Dmax = D;
  }
  r.status = Ds > 0 ? JointEndStatus::Damaged : JointEndStatus::Intact;
  return r;
}

inline JointEndResult JointEndEvaluate(const FractureMaterial& m, double h, double delta, double slip, double& Dmax,
                                       SliderState& slider) {
  JointEndResult r;
  if (Dmax >= 1) {
    r.status = JointEndStatus::Broken;
    return r;
  }
  const double invH = 1.0 / h;
  if (JointEndIntactTraction(m, invH, delta, slip, Dmax, r.sigma, r.tau)) return r;
  return JointEndEvaluateDamaged(m, h, invH, delta, slip, Dmax, slider);
}

// The pointwise law with the plain signature: tractions out, D_max in-out, the end's status back.
inline JointEndStatus JointEndTraction(const FractureMaterial& m, double h, double delta, double slip, double& Dmax,
                                       SliderState& slider, double& sigma, double& tau) {
  const JointEndResult r = JointEndEvaluate(m, h, delta, slip, Dmax, slider);
  sigma = r.sigma, tau = r.tau;
  return r.status;
}

// Stored (recoverable) energy per unit length of an end in the state (D_max, s_p): the normal
// cohesive free energy, the shear energy (the parabola's while intact, the slider's spring once
// damaged) and the closed-normal penalty; 0 when broken. Evaluate it at the positions of the last
// force call.
inline double JointEndStoredEnergy(const FractureMaterial& m, double h, double delta, double slip, double Dmax,
                                   double slipOffset) {
  if (Dmax >= 1) return 0.0;
  const JointEndScales e = EndScales(m, h, delta);
  const double pen = delta < 0 ? 0.5 * m.pn * delta * delta / h : 0.0;
  const double shear = slipOffset == slipOffset ? SliderEnergy(m, h, slip, slipOffset) : IntactShearEnergy(e, slip);
  return pen + NormalCohesiveEnergy(m, e, delta, Dmax, SofteningZ(Dmax)) + shear;
}


// One joint of JointForcesFractureRange, end by end: the geometry of JointForces (joint.hpp):
// mean edge direction u, normal n = (u_y, -u_x) from triangle 1 to triangle 2, delta =
// (x_two - x_one).n, s = (x_two - x_one).u at each end, trapezoidal weight L/2. Updates the
// damage, broken bits, failure mode and time and the dissipated energy; counts the ends that broke.
template <bool Offsets>
inline void JointForceOne(std::size_t j, const Joint& J, const FractureMaterial& m, JointState& state, const double* x,
                          double* f, double time, std::size_t& brokeNow) {
  std::uint8_t* broken = state.broken.data();
  double* damage = state.damage.data();
  const double tx = 0.5 * (x[2 * J.b1] - x[2 * J.a1] + x[2 * J.b2] - x[2 * J.a2]);
  const double ty = 0.5 * (x[2 * J.b1 + 1] - x[2 * J.a1 + 1] + x[2 * J.b2 + 1] - x[2 * J.a2 + 1]);
  const double L = std::sqrt(tx * tx + ty * ty), ux = tx / L, uy = ty / L;
  const double nx = uy, ny = -ux;  // outward normal of triangle 1's edge: towards triangle 2
  const std::int32_t one[2] = {J.a1, J.b1}, two[2] = {J.a2, J.b2};
  const double w = 0.5 * L;  // trapezoidal weight of an end
  const double invH = 1.0 / J.h;
  for (int k = 0; k < 2; ++k) {
    if (broken[j] >> k & 1) continue;
    const double dx = x[2 * two[k]] - x[2 * one[k]], dy = x[2 * two[k] + 1] - x[2 * one[k] + 1];
    double delta = dx * nx + dy * ny, slip = dx * ux + dy * uy;
    if (Offsets) delta += state.offset[4 * j + 2 * k], slip += state.offset[4 * j + 2 * k + 1];
    double sigma, tau;
    if (!JointEndIntactTraction(m, invH, delta, slip, damage[2 * j + k], sigma, tau)) {
      const bool wasIntact = damage[2 * j + k] == 0;
      // (an end with D_max >= 1 has its broken bit set and was skipped above)
      const JointEndResult r =
          JointEndEvaluateDamaged(m, J.h, invH, delta, slip, damage[2 * j + k], state.slider[2 * j + k]);
      if (wasIntact && damage[2 * j + k] > 0) ++state.onsets;
      if (r.dissipated != 0) state.dissipated[j] += w * r.dissipated;
      if (r.status == JointEndStatus::BrokenNow) {
        broken[j] |= static_cast<std::uint8_t>(1u << k);
        ++brokeNow;
        if (state.mode[j] == 0) state.mode[j] = static_cast<std::uint8_t>(r.mode), state.failureTime[j] = time;
        continue;
      }
      sigma = r.sigma, tau = r.tau;
    }
    const double fx = w * (sigma * nx + tau * ux), fy = w * (sigma * ny + tau * uy);
    f[2 * one[k]] += fx, f[2 * one[k] + 1] += fy;  // pulled towards triangle 2 when open
    f[2 * two[k]] -= fx, f[2 * two[k] + 1] -= fy;
  }
}

// The joints [begin, end) one by one (the reference the chunked loop below is tested against).
template <bool Offsets>
inline std::size_t JointForcesFractureRangeOneByOne(std::size_t begin, std::size_t end, const Joint* joints,
                                                    const FractureMaterial& material, JointState& state,
                                                    const double* x, double* f, double time) {
  const FractureMaterial m = material;  // a local copy: f cannot alias it
  std::size_t brokeNow = 0;
  for (std::size_t j = begin; j < end; ++j)
    if (state.broken[j] != 3) JointForceOne<Offsets>(j, joints[j], m, state, x, f, time, brokeNow);
  return brokeNow;
}

// Adds the forces of joints [begin, end) to f (2 per node): JointForceOne's, for chunks of
// kJointChunk joints in two passes. Pass 1, in vector lanes (`#pragma omp simd`): every joint's
// geometry and the intact law of both ends (JointEndIntactTraction's arithmetic, with selects), and
// whether both ends are intact. Pass 2, joint by joint in order: the forces of an intact joint
// scattered, any other joint (damaged, breaking, half broken) through JointForceOne. The same
// operations in the same order on every value, and no FMA contraction (-ffp-contract=off): the
// forces are those of the one-by-one loop bit for bit (test
// JointLaw.ChunkedJointForcesEqualOneByOneBitForBit). Returns the number of ends that broke.
template <bool Offsets>
inline std::size_t JointForcesFractureRange(std::size_t begin, std::size_t end, const Joint* joints,
                                            const FractureMaterial& material, JointState& state, const double* x,
                                            double* f, double time) {
  const FractureMaterial m = material;  // a local copy: f cannot alias it
  const double* offset = state.offset.data();
  const double* damage = state.damage.data();
  const std::uint8_t* broken = state.broken.data();
  std::size_t brokeNow = 0;
  // Columns: the end vectors x_two - x_one, the mean edge (t, |t|) and 1/h (pass 1a, gathered),
  // then the forces of both ends and whether the joint is intact (pass 1b, in lanes).
  alignas(64) double dx0[kJointChunk], dy0[kJointChunk], dx1[kJointChunk], dy1[kJointChunk];
  alignas(64) double tx[kJointChunk], ty[kJointChunk], len[kJointChunk], hc[kJointChunk];
  alignas(64) double d0[kJointChunk], d1[kJointChunk], o[4][kJointChunk];
  alignas(64) double fx0[kJointChunk], fy0[kJointChunk], fx1[kJointChunk], fy1[kJointChunk];
  alignas(64) std::int32_t intact[kJointChunk], whole[kJointChunk];
  for (std::size_t j0 = begin; j0 < end; j0 += kJointChunk) {
    const std::size_t n = std::min(kJointChunk, end - j0);
    // 1a. The gather, and the square root (with errno, GCC keeps std::sqrt out of vector lanes).
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t j = j0 + i;
      const Joint& J = joints[j];
      const double xa1 = x[2 * J.a1], ya1 = x[2 * J.a1 + 1], xb1 = x[2 * J.b1], yb1 = x[2 * J.b1 + 1];
      const double xa2 = x[2 * J.a2], ya2 = x[2 * J.a2 + 1], xb2 = x[2 * J.b2], yb2 = x[2 * J.b2 + 1];
      tx[i] = 0.5 * (xb1 - xa1 + xb2 - xa2), ty[i] = 0.5 * (yb1 - ya1 + yb2 - ya2);
      len[i] = std::sqrt(tx[i] * tx[i] + ty[i] * ty[i]);
      dx0[i] = xa2 - xa1, dy0[i] = ya2 - ya1, dx1[i] = xb2 - xb1, dy1[i] = yb2 - yb1;
      hc[i] = J.h, d0[i] = damage[2 * j], d1[i] = damage[2 * j + 1], whole[i] = broken[j] == 0;
      if (Offsets)
        for (int q = 0; q < 4; ++q) o[q][i] = offset[4 * j + q];
    }
    // 1b. Both ends' intact law.
#pragma omp simd
    for (std::size_t i = 0; i < n; ++i) {
      const double L = len[i], ux = tx[i] / L, uy = ty[i] / L;
      const double nx = uy, ny = -ux;
      const double w = 0.5 * L, invH = 1.0 / hc[i];
      double delta0 = dx0[i] * nx + dy0[i] * ny, slip0 = dx0[i] * ux + dy0[i] * uy;
      double delta1 = dx1[i] * nx + dy1[i] * ny, slip1 = dx1[i] * ux + dy1[i] * uy;
      if (Offsets) {
        delta0 += o[0][i], slip0 += o[1][i];
        delta1 += o[2][i], slip1 += o[3][i];
      }
      double sigma0, tau0, sigma1, tau1;
      const bool ok0 = JointEndIntactTractionSelect(m, invH, delta0, slip0, d0[i], sigma0, tau0);
      const bool ok1 = JointEndIntactTractionSelect(m, invH, delta1, slip1, d1[i], sigma1, tau1);
      intact[i] = whole[i] & ok0 & ok1;
      fx0[i] = w * (sigma0 * nx + tau0 * ux), fy0[i] = w * (sigma0 * ny + tau0 * uy);
      fx1[i] = w * (sigma1 * nx + tau1 * ux), fy1[i] = w * (sigma1 * ny + tau1 * uy);
    }
    // 2. In order: the scatter, or the whole law of a joint that is not intact.
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t j = j0 + i;
      if (broken[j] == 3) continue;  // a broken joint carries nothing
      const Joint& J = joints[j];
      if (intact[i]) {
        f[2 * J.a1] += fx0[i], f[2 * J.a1 + 1] += fy0[i];
        f[2 * J.a2] -= fx0[i], f[2 * J.a2 + 1] -= fy0[i];
        f[2 * J.b1] += fx1[i], f[2 * J.b1 + 1] += fy1[i];
        f[2 * J.b2] -= fx1[i], f[2 * J.b2 + 1] -= fy1[i];
      } else {
        JointForceOne<Offsets>(j, J, m, state, x, f, time, brokeNow);
      }
    }
  }
  return brokeNow;
}

// The joints [begin, end): those before state.offsetBegin without offsets (the hot loop), the
// others with theirs.
inline std::size_t JointForcesFracture(std::size_t begin, std::size_t end, const Joint* joints,
                                       const FractureMaterial& material, JointState& state, const double* x, double* f,
                                       double time) {
  const std::size_t split = std::clamp(state.offsetBegin, begin, end);
  std::size_t broke = JointForcesFractureRange<false>(begin, split, joints, material, state, x, f, time);
  if (split < end) broke += JointForcesFractureRange<true>(split, end, joints, material, state, x, f, time);
  return broke;
}

// Stored energy of joints [begin, end) in their current state (same trapezoidal rule, offsets
// included).
inline double JointStrainEnergyFracture(std::size_t begin, std::size_t end, const Joint* joints,
                                        const FractureMaterial& m, const JointState& state, const double* x) {
  double W = 0;
  for (std::size_t j = begin; j < end; ++j) {
    if (state.broken[j] == 3) continue;
    const bool off = j >= state.offsetBegin;
    W += JointEnergy(joints[j], x, [&](int k, double delta, double slip) {
      if (off) delta += state.offset[4 * j + 2 * k], slip += state.offset[4 * j + 2 * k + 1];
      return JointEndStoredEnergy(m, joints[j].h, delta, slip, state.damage[2 * j + k], state.slider[2 * j + k].offset);
    });
  }
  return W;
}

// ---- The law's entry (physics/fdem/joint_law.hpp) ------------------------------------------

// The reference offsets (delta_0, s_0) of an intact end of length scale h whose intact law
// (JointEndIntactTraction) gives the tractions (sigma, tau): the law's inverse.
//   closed (sigma < 0): sigma = p_n delta/h                        -> delta_0 = sigma h / p_n
//   open:               sigma = f_t (2q - q^2), q = p_n delta/(2 h f_t) -> q = 1 - sqrt(1 - sigma/f_t)
//   shear:              tau = f_s (2a' - a'^2), a' = p_t |s|/(2 h f_s)  -> a' = 1 - sqrt(1 - |tau|/f_s)
// with f_s = c + max(0, -sigma) tan(phi). A traction at or beyond the peak is held just below it
// (the growth rule converts elements well before; the caller counts such ends).
inline bool IntactEndOffsets(const FractureMaterial& m, double h, double sigma, double tau, double& delta0,
                             double& s0) {
  constexpr double kBelowPeak = 0.999;
  bool clipped = false;
  if (sigma < 0) {
    delta0 = sigma * h / m.pn;
  } else {
    double r = sigma / m.ft;
    if (r > kBelowPeak) r = kBelowPeak, clipped = true;
    delta0 = (1.0 - std::sqrt(1.0 - r)) * 2.0 * h * m.ft / m.pn;
  }
  const double fs = m.cohesion + std::max(0.0, -sigma) * m.tanPhi;
  if (fs <= 0) {
    s0 = 0;
    return !clipped && tau == 0;
  }
  double r = std::fabs(tau) / fs;
  if (r > kBelowPeak) r = kBelowPeak, clipped = true;
  s0 = std::copysign((1.0 - std::sqrt(1.0 - r)) * 2.0 * h * fs / m.pt, tau);
  return !clipped;
}

// "munjiza-mixed": its own parameters are the fracture energies, the Mohr-Coulomb strength and the
// softening rule; p_n, p_t and f_t are the joints' shared material. Defaults: the TWC rock (the
// report's Table 3.2.3.1).
struct MunjizaMixedLaw {
  static constexpr const char* kName = "munjiza-mixed";
  static constexpr const char* kHelp = "munjiza-mixed softens and breaks";
  static constexpr bool kBreaks = true;
  struct Parameters {
    double GI = 10, GII = 30;           // fracture energies [J/m^2]
    double cohesion = 3.5e6;            // c [Pa]
    double tanPhi = 0.39;               // tan phi, the report's mu
    FractureMaterial::Softening softening = FractureMaterial::Softening::Exact;
    void visit(ParameterVisitor& v) {
      static const char* const softenings[] = {"exact", "munjiza"};
      int soft = static_cast<int>(softening);
      v.real("-GI", "Mode I fracture energy G_I [J/m^2]", GI);
      v.real("-GII", "Mode II fracture energy G_II [J/m^2]", GII);
      v.real("-cohesion", "Joint cohesion c [Pa] (shear strength c + sigma_n tan phi)", cohesion);
      v.real("-joint_friction", "Joint friction coefficient tan phi (the report's mu)", tanPhi);
      v.choice("-softening",
               "Softening length: exact (softening area = G) or munjiza (3 G / f, Munjiza's codes: 1.159 G)",
               softenings, 2, soft);
      softening = static_cast<FractureMaterial::Softening>(soft);
    }
  };
  static std::string Check(const Parameters& p) {
    char msg[160] = "";
    if (!(p.GI > 0 && p.GII > 0))
      std::snprintf(msg, sizeof msg, "-fdem_GI and -fdem_GII must be > 0, got %g and %g", p.GI, p.GII);
    else if (!(p.cohesion > 0))
      std::snprintf(msg, sizeof msg, "-fdem_cohesion must be > 0, got %g", p.cohesion);
    else if (!(p.tanPhi >= 0))
      std::snprintf(msg, sizeof msg, "-fdem_joint_friction must be >= 0, got %g", p.tanPhi);
    return msg;
  }
  using Material = FractureMaterial;
  static Material MakeMaterial(const JointMaterial& shared, const Parameters& p) {
    Material m;
    m.pn = shared.pn, m.pt = shared.pt, m.ft = shared.ft;
    m.GI = p.GI, m.GII = p.GII, m.cohesion = p.cohesion, m.tanPhi = p.tanPhi, m.softening = p.softening;
    return m;
  }
  static std::size_t Forces(std::size_t begin, std::size_t end, const Joint* joints, const Material& m,
                            JointState& state, const double* x, double* f, double time) {
    return JointForcesFracture(begin, end, joints, m, state, x, f, time);
  }
  static double StoredEnergy(std::size_t begin, std::size_t end, const Joint* joints, const Material& m,
                             const JointState& state, const double* x) {
    return JointStrainEnergyFracture(begin, end, joints, m, state, x);
  }
  static JointStrength Strength(const Material& m) { return {m.cohesion, m.tanPhi, m.ft}; }
  static bool InsertionOffsets(const Material& m, double h, double sigma, double tau, double& d0, double& s0) {
    return IntactEndOffsets(m, h, sigma, tau, d0, s0);
  }
};
}  // namespace breakout::fdem
