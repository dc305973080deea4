// External references for the onset and extent of failure around a hole (issue 18, item 5), in
// compression-positive principal stresses (the rock-mechanics convention these solutions are
// published in; the rest of physics/analytic is tension-positive).
//
// Mohr-Coulomb with cohesion c and friction angle phi, sigma_1 = N sigma_3 + sigma_c:
//   N = (1 + sin phi)/(1 - sin phi),  sigma_c = 2 c cos(phi)/(1 - sin phi)  (the UCS).
//
// 1. First failure of a thick-walled cylinder a <= r <= b under an outer pressure P and nothing in
//    the hole: the wall is in uniaxial compression sigma_tt(a) = 2 P b^2/(b^2 - a^2) (Lame), so it
//    fails at P = sigma_c (b^2 - a^2)/(2 b^2).
//
// 2. The elastic-brittle-plastic ground response of a circular hole of radius a in an infinite
//    medium under the hydrostatic stress p0, with the support pressure p_i on the wall (Brown,
//    Bray, Ladanyi & Hoek 1983, "Ground response curves for rock tunnels", J. Geotech. Eng. 109(1),
//    for their Mohr-Coulomb case): peak strength (c, phi), and once failed the residual strength
//    (c_r, phi_r), here the joints' friction after breakage (c_r = 0 or small). The elastic zone
//    r >= R carries sigma_rr = p0 - (p0 - s_re)(R/r)^2, sigma_tt = p0 + (p0 - s_re)(R/r)^2, on the
//    peak envelope at R:  s_re = (2 p0 - sigma_c)/(N + 1). The failed zone a <= r <= R is in
//    equilibrium d sigma_rr/dr = (sigma_tt - sigma_rr)/r on the residual envelope
//    sigma_tt = N_r sigma_rr + sigma_cr:
//      sigma_rr = (p_i + k) (r/a)^(N_r - 1) - k,   k = sigma_cr/(N_r - 1)
//      R = a [(s_re + k)/(p_i + k)]^(1/(N_r - 1))
//    (phi_r = 0: sigma_rr = p_i + sigma_cr ln(r/a), R = a exp((s_re - p_i)/sigma_cr)). There is no
//    failed zone while p_i >= s_re, i.e. p0 <= (sigma_c + (N + 1) p_i)/2; with p_i = 0 and a
//    cohesionless residual (k = 0) R is unbounded as soon as the wall fails: an unsupported hole in
//    rock that keeps only friction has no stable failed zone.
#pragma once
#include <cmath>
#include <limits>

namespace breakout::analytic {

struct MohrCoulomb {
  double c = 0, tanPhi = 0;  // cohesion [Pa], tan of the friction angle
  double sinPhi() const { return tanPhi / std::sqrt(1 + tanPhi * tanPhi); }
  double cosPhi() const { return 1 / std::sqrt(1 + tanPhi * tanPhi); }
  double N() const { return (1 + sinPhi()) / (1 - sinPhi()); }
  double ucs() const { return 2 * c * cosPhi() / (1 - sinPhi()); }
};

// The outer pressure at which the wall of the thick-walled cylinder a <= r <= b first fails.
inline double CylinderWallFailurePressure(double a, double b, const MohrCoulomb& rock) {
  return rock.ucs() * (b * b - a * a) / (2 * b * b);
}

struct GroundResponse {
  double a = 1, p0 = 0, pi = 0;
  MohrCoulomb peak, residual;
  double radialAtInterface() const { return (2 * p0 - peak.ucs()) / (peak.N() + 1); }  // s_re
  bool failed() const { return pi < radialAtInterface(); }
  // The failed zone's outer radius R (a if nothing failed, infinity if unbounded).
  double plasticRadius() const {
    if (!failed()) return a;
    const double sre = radialAtInterface(), scr = residual.ucs(), Nr = residual.N();
    if (Nr - 1 < 1e-12) return scr > 0 ? a * std::exp((sre - pi) / scr) : std::numeric_limits<double>::infinity();
    const double k = scr / (Nr - 1);
    if (pi + k <= 0) return std::numeric_limits<double>::infinity();
    return a * std::pow((sre + k) / (pi + k), 1 / (Nr - 1));
  }
  // (sigma_rr, sigma_tt) at r >= a, compression positive.
  void stress(double r, double& srr, double& stt) const {
    const double R = plasticRadius();
    if (!failed() || r >= R) {
      const double boundary = failed() ? radialAtInterface() : pi, Rb = failed() ? R : a;
      srr = p0 - (p0 - boundary) * (Rb / r) * (Rb / r);
      stt = p0 + (p0 - boundary) * (Rb / r) * (Rb / r);
      return;
    }
    const double scr = residual.ucs(), Nr = residual.N();
    if (Nr - 1 < 1e-12) {
      srr = pi + scr * std::log(r / a);
    } else {
      const double k = scr / (Nr - 1);
      srr = (pi + k) * std::pow(r / a, Nr - 1) - k;
    }
    stt = Nr * srr + scr;
  }
};

}  // namespace breakout::analytic
