// Exact plane-strain solutions for the mechanics verification (derivations in docs/analytic.md).
// Tension-positive stresses; compressive loads are negative numbers where a stress is given and
// positive where a pressure is given (P_i, P_e, well and confinement pressures).
#pragma once
#include <cmath>

#include "physics/analytic/thiem.hpp"

namespace breakout::analytic {

// Isotropic linear elasticity, plane strain (report: lambda = 2 G nu / (1 - 2 nu)).
struct Elastic {
  double E = 4.7e9, nu = 0.26;
  double G() const { return E / (2.0 * (1.0 + nu)); }
  double lambda() const { return 2.0 * G() * nu / (1.0 - 2.0 * nu); }
  double M() const { return lambda() + 2.0 * G(); }  // P-wave (constrained) modulus
};

// Polar components of a symmetric 2D tensor / a vector at one point.
struct Polar {
  double rr = 0, tt = 0, rt = 0;
};

// Lame: thick-walled cylinder a <= r <= b, pressure P_i inside, P_e outside:
//   sigma_rr = A - B/r^2, sigma_tt = A + B/r^2,  A = (P_i a^2 - P_e b^2)/(b^2 - a^2),
//   B = (P_i - P_e) a^2 b^2/(b^2 - a^2),  u_r = (1+nu)/E ((1-2nu) A r + B/r).
struct Lame {
  Elastic m;
  double a = 0.5, b = 3.0, P_i = 0.0, P_e = 1e6;
  double A() const { return (P_i * a * a - P_e * b * b) / (b * b - a * a); }
  double B() const { return (P_i - P_e) * a * a * b * b / (b * b - a * a); }
  Polar stress(double r) const { return {A() - B() / (r * r), A() + B() / (r * r), 0.0}; }
  double u_r(double r) const { return (1.0 + m.nu) / m.E * ((1.0 - 2.0 * m.nu) * A() * r + B() / r); }
};

enum class TractionConvention { Total, Effective };

// Poroelastic thick-walled cylinder R_w <= r <= R_o with the Thiem pore pressure p(r) and the
// seepage body force f = -alpha grad p on the solid (report 3.5, cases a/b/c). Radial
// equilibrium of the effective stress, d s'_rr/dr + (s'_rr - s'_tt)/r - alpha dp/dr = 0, in
// displacement form M d/dr[(1/r) d(r u)/dr] = alpha dp/dr, integrates to
//   u(r) = alpha/(2M) r p(r) + C1 r + C2 / r
// with C1, C2 from the boundary tractions: the well pressure P_mw on the wall and the
// confinement S_c on the outer boundary act on
//   effective: s'_rr(R_w) = -P_mw,               s'_rr(R_o) = -S_c
//   total:     s'_rr(R_w) = -P_mw + alpha P_w,   s'_rr(R_o) = -S_c + alpha P_o
// Total stress: s = s' - alpha p I.
struct PoroCylinder {
  Elastic m;
  Thiem flow;          // R_w, R_o, P_w, P_o of the pore pressure
  double alpha = 1.0;  // Biot coefficient
  double P_mw = 0.0;   // mechanical pressure on the well wall [Pa]
  double S_c = 0.0;    // confining pressure on the outer boundary [Pa]
  TractionConvention convention = TractionConvention::Effective;

  double c1() const { return (flow.P_o - flow.P_w) / std::log(flow.R_o / flow.R_w); }  // r dp/dr
  // s'_rr = particular(r) + 2 (lambda + G) C1 - 2 G C2 / r^2
  double particularRR(double r) const {
    const double M = m.M(), L = m.lambda();
    return alpha / (2.0 * M) * ((M + L) * flow.pressure(r) + M * c1());
  }
  double particularTT(double r) const {
    const double M = m.M(), L = m.lambda();
    return alpha / (2.0 * M) * ((M + L) * flow.pressure(r) + L * c1());
  }
  void constants(double& C1, double& C2) const {
    const double a = flow.R_w, b = flow.R_o, L = m.lambda(), G = m.G();
    double Sa = -P_mw, Sb = -S_c;
    if (convention == TractionConvention::Total) Sa += alpha * flow.P_w, Sb += alpha * flow.P_o;
    const double ra = Sa - particularRR(a), rb = Sb - particularRR(b);
    // 2(L+G) C1 - 2G C2/a^2 = ra ; 2(L+G) C1 - 2G C2/b^2 = rb
    C2 = (ra - rb) / (2.0 * G * (1.0 / (b * b) - 1.0 / (a * a)));
    C1 = (ra + 2.0 * G * C2 / (a * a)) / (2.0 * (L + G));
  }
  double u_r(double r) const {
    double C1, C2;
    constants(C1, C2);
    return alpha / (2.0 * m.M()) * r * flow.pressure(r) + C1 * r + C2 / r;
  }
  Polar effectiveStress(double r) const {
    double C1, C2;
    constants(C1, C2);
    const double L = m.lambda(), G = m.G();
    return {particularRR(r) + 2.0 * (L + G) * C1 - 2.0 * G * C2 / (r * r),
            particularTT(r) + 2.0 * (L + G) * C1 + 2.0 * G * C2 / (r * r), 0.0};
  }
  Polar totalStress(double r) const {
    Polar s = effectiveStress(r);
    const double ap = alpha * flow.pressure(r);
    return {s.rr - ap, s.tt - ap, 0.0};
  }
};

// Kirsch: a circular hole of radius a in an infinite plate under far-field stresses S_x, S_y
// (tension-positive; compression negative) with a pressure P_i in the hole. theta from x.
//   S_m = (S_x + S_y)/2, S_d = (S_x - S_y)/2
//   s_rr = S_m (1 - a^2/r^2) + S_d (1 - 4a^2/r^2 + 3a^4/r^4) cos 2t - P_i a^2/r^2
//   s_tt = S_m (1 + a^2/r^2) - S_d (1 + 3a^4/r^4) cos 2t + P_i a^2/r^2
//   s_rt = -S_d (1 + 2a^2/r^2 - 3a^4/r^4) sin 2t
// and, plane strain (displacement zero at the centre, no rotation):
//   u_r = [(1-2nu) S_m r + (S_m + P_i) a^2/r]/(2G) + S_d cos 2t [r + 4(1-nu) a^2/r - a^4/r^3]/(2G)
//   u_t = -S_d sin 2t [r + 2(1-2nu) a^2/r + a^4/r^3]/(2G)
// At the wall, s_tt(a, 0) = 3 S_y - S_x + P_i: "3 sigma_max - sigma_min" in compression.
struct Kirsch {
  Elastic m;
  double a = 0.1, S_x = -12.76e6, S_y = -25.51e6, P_i = 0.0;
  double Sm() const { return 0.5 * (S_x + S_y); }
  double Sd() const { return 0.5 * (S_x - S_y); }
  Polar stress(double r, double t) const {
    const double q = a * a / (r * r), c = std::cos(2 * t), s = std::sin(2 * t);
    return {Sm() * (1 - q) + Sd() * (1 - 4 * q + 3 * q * q) * c - P_i * q,
            Sm() * (1 + q) - Sd() * (1 + 3 * q * q) * c + P_i * q, -Sd() * (1 + 2 * q - 3 * q * q) * s};
  }
  // Displacement (u_r, u_t) in the rr / tt slots.
  Polar displacement(double r, double t) const {
    const double G = m.G(), nu = m.nu, a2 = a * a, a4 = a2 * a2;
    const double ur = ((1 - 2 * nu) * Sm() * r + (Sm() + P_i) * a2 / r) / (2 * G) +
                      Sd() * std::cos(2 * t) * (r + 4 * (1 - nu) * a2 / r - a4 / (r * r * r)) / (2 * G);
    const double ut = -Sd() * std::sin(2 * t) * (r + 2 * (1 - 2 * nu) * a2 / r + a4 / (r * r * r)) / (2 * G);
    return {ur, ut, 0.0};
  }
  // Cartesian stress (xx, yy, xy) from the polar components.
  void cartesianStress(double x, double y, double s[3]) const {
    const double r = std::hypot(x, y), t = std::atan2(y, x), c = std::cos(t), sn = std::sin(t);
    const Polar p = stress(r, t);
    s[0] = p.rr * c * c + p.tt * sn * sn - 2 * p.rt * sn * c;
    s[1] = p.rr * sn * sn + p.tt * c * c + 2 * p.rt * sn * c;
    s[2] = (p.rr - p.tt) * sn * c + p.rt * (c * c - sn * sn);
  }
};

}  // namespace breakout::analytic
