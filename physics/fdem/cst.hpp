// The FDEM constant-strain triangle of report section 3.4 (Munjiza 2004), as plain functions over
// contiguous arrays: no allocation, no virtual call per element.
//
//   F = X_c X_0^{-1}           deformation gradient: current edge matrix times the inverse of
//                              the initial one (eq. 1.3.1.2, "deformed initial frame")
//   L = V_c X_c^{-1}           velocity gradient in the current configuration (eq. 1.3.1.3)
//   B = F F^T                  left Cauchy-Green tensor (1.3.1.4)
//   E = (B - I)/2              strain from B
//   D = (L + L^T)/2            rate of deformation (1.3.1.5)
//   T = 2G E + lambda tr(E) I + 2 mu_d D     Cauchy stress with viscous damping (1.3.1.6)
//   s_i = T m_i                traction on edge i, m_i its outward normal times its length (1.3.1.7)
//   node force = -(s_i + s_j)/2 over the node's two edges (1.3.1.8; the sign makes it the
//                internal force on the node, m a = f_int + f_ext)
// For small strains this is linear elasticity, and a rigid rotation gives B = I, so no stress.
#pragma once
#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

namespace breakout::fdem {

using Mat2 = Eigen::Matrix2d;
using Vec2 = Eigen::Vector2d;

struct CstMaterial {
  double G = 0, lambda = 0, damping = 0;  // shear modulus, Lame lambda, viscous damping mu_d [Pa s]
};

// Reference data of one triangle, built once: the inverse of its initial edge matrix.
struct CstReference {
  double invX0[4];  // column-major 2x2
  double area0;
};

inline bool MakeReference(const double* x0, const double* x1, const double* x2, CstReference& ref) {
  Mat2 X;
  X << x1[0] - x0[0], x2[0] - x0[0], x1[1] - x0[1], x2[1] - x0[1];
  const double det = X.determinant();
  ref.area0 = 0.5 * det;
  if (!(det > 0)) return false;  // inverted or degenerate (nodes must be counter-clockwise)
  Eigen::Map<Mat2>(ref.invX0) = X.inverse();
  return true;
}

// Cauchy stress of one element from its node positions and velocities.
inline Mat2 CstStress(const CstMaterial& m, const CstReference& ref, const double* p0, const double* p1,
                      const double* p2, const double* v0, const double* v1, const double* v2, double* jacobian) {
  Mat2 Xc, Vc;
  Xc << p1[0] - p0[0], p2[0] - p0[0], p1[1] - p0[1], p2[1] - p0[1];
  Vc << v1[0] - v0[0], v2[0] - v0[0], v1[1] - v0[1], v2[1] - v0[1];
  const Mat2 F = Xc * Eigen::Map<const Mat2>(ref.invX0);
  if (jacobian) *jacobian = F.determinant();
  const Mat2 E = 0.5 * (F * F.transpose() - Mat2::Identity());
  Mat2 T = 2.0 * m.G * E + m.lambda * E.trace() * Mat2::Identity();
  if (m.damping != 0) {
    const Mat2 L = Vc * Xc.inverse();
    T += m.damping * (L + L.transpose());
  }
  return T;
}

// Adds the internal forces of elements [begin, end) to f (2 per node). Returns false, with the
// element in *bad, if an element is inverted (det F <= 0). The hot loop: the 2x2 algebra of
// CstStress written out (Eigen's fixed-size products measured 1.37x slower here, bench/fdem_bench).
inline bool CstForcesOneByOne(std::size_t begin, std::size_t end, const std::int32_t* conn, const CstReference* ref,
                              const CstMaterial& m, const double* x, const double* v, double* f, std::size_t* bad) {
  const double G2 = 2.0 * m.G, lam = m.lambda, mu = m.damping;
  for (std::size_t e = begin; e < end; ++e) {
    const std::int32_t a = conn[3 * e], b = conn[3 * e + 1], c = conn[3 * e + 2];
    // Current edge matrix X_c = [p_b - p_a, p_c - p_a] and F = X_c X_0^{-1} (eq. 1.3.1.2).
    const double x1 = x[2 * b] - x[2 * a], x2 = x[2 * c] - x[2 * a];
    const double y1 = x[2 * b + 1] - x[2 * a + 1], y2 = x[2 * c + 1] - x[2 * a + 1];
    const double* I = ref[e].invX0;  // column-major
    const double F00 = x1 * I[0] + x2 * I[1], F01 = x1 * I[2] + x2 * I[3];
    const double F10 = y1 * I[0] + y2 * I[1], F11 = y1 * I[2] + y2 * I[3];
    if (!(F00 * F11 - F01 * F10 > 0)) {
      if (bad) *bad = e;
      return false;
    }
    // E = (F F^T - I)/2 (1.3.1.4), T = 2G E + lambda tr(E) I (1.3.1.6).
    const double E00 = 0.5 * (F00 * F00 + F01 * F01 - 1.0), E11 = 0.5 * (F10 * F10 + F11 * F11 - 1.0);
    const double E01 = 0.5 * (F00 * F10 + F01 * F11), tr = E00 + E11;
    double T00 = G2 * E00 + lam * tr, T11 = G2 * E11 + lam * tr, T01 = G2 * E01;
    if (mu != 0) {
      // + 2 mu_d D, D = sym(L), L = V_c X_c^{-1} (1.3.1.3, 1.3.1.5).
      const double u1 = v[2 * b] - v[2 * a], u2 = v[2 * c] - v[2 * a];
      const double w1 = v[2 * b + 1] - v[2 * a + 1], w2 = v[2 * c + 1] - v[2 * a + 1];
      const double id = 1.0 / (x1 * y2 - x2 * y1);
      const double L00 = (u1 * y2 - u2 * y1) * id, L01 = (u2 * x1 - u1 * x2) * id;
      const double L10 = (w1 * y2 - w2 * y1) * id, L11 = (w2 * x1 - w1 * x2) * id;
      T00 += 2.0 * mu * L00, T11 += 2.0 * mu * L11, T01 += mu * (L01 + L10);
    }
    // Outward normals times lengths of the current edges a->b, b->c, c->a (counter-clockwise);
    // each node takes half the traction T m of its two edges (1.3.1.7-8).
    const double mab0 = x[2 * b + 1] - x[2 * a + 1], mab1 = -(x[2 * b] - x[2 * a]);
    const double mbc0 = x[2 * c + 1] - x[2 * b + 1], mbc1 = -(x[2 * c] - x[2 * b]);
    const double mca0 = x[2 * a + 1] - x[2 * c + 1], mca1 = -(x[2 * a] - x[2 * c]);
    const double sa0 = mca0 + mab0, sa1 = mca1 + mab1, sb0 = mab0 + mbc0, sb1 = mab1 + mbc1;
    const double sc0 = mbc0 + mca0, sc1 = mbc1 + mca1;
    f[2 * a] -= 0.5 * (T00 * sa0 + T01 * sa1), f[2 * a + 1] -= 0.5 * (T01 * sa0 + T11 * sa1);
    f[2 * b] -= 0.5 * (T00 * sb0 + T01 * sb1), f[2 * b + 1] -= 0.5 * (T01 * sb0 + T11 * sb1);
    f[2 * c] -= 0.5 * (T00 * sc0 + T01 * sc1), f[2 * c + 1] -= 0.5 * (T01 * sc0 + T11 * sc1);
  }
  return true;
}

// The lanes of CstForces: F, E, T and the three nodal forces of n elements from their reference
// inverses r (4 columns), their corners' positions p (xa, ya, xb, yb, xc, yc columns) and, if
// Damped, velocities q; ok[i]: not inverted. (Columns, not CstReference's 40-byte records: GCC does
// not vectorize a load with a stride of five doubles.)
inline constexpr std::size_t kCstChunk = 64;
template <bool Damped>
inline void CstChunkForces(std::size_t n, const double (*__restrict r)[kCstChunk], double G2, double lam, double mu,
                           const double (*__restrict p)[kCstChunk], const double (*__restrict q)[kCstChunk],
                           double (*__restrict out)[kCstChunk], std::int32_t* __restrict ok) {
#pragma omp simd
  for (std::size_t i = 0; i < n; ++i) {
    const double xa = p[0][i], ya = p[1][i], xb = p[2][i], yb = p[3][i], xc = p[4][i], yc = p[5][i];
    const double x1 = xb - xa, x2 = xc - xa, y1 = yb - ya, y2 = yc - ya;
    const double I0 = r[0][i], I1 = r[1][i], I2 = r[2][i], I3 = r[3][i];  // X_0^{-1}, column-major
    const double F00 = x1 * I0 + x2 * I1, F01 = x1 * I2 + x2 * I3;
    const double F10 = y1 * I0 + y2 * I1, F11 = y1 * I2 + y2 * I3;
    ok[i] = F00 * F11 - F01 * F10 > 0;
    const double E00 = 0.5 * (F00 * F00 + F01 * F01 - 1.0), E11 = 0.5 * (F10 * F10 + F11 * F11 - 1.0);
    const double E01 = 0.5 * (F00 * F10 + F01 * F11), tr = E00 + E11;
    double T00 = G2 * E00 + lam * tr, T11 = G2 * E11 + lam * tr, T01 = G2 * E01;
    if (Damped) {
      const double u1 = q[2][i] - q[0][i], u2 = q[4][i] - q[0][i];
      const double w1 = q[3][i] - q[1][i], w2 = q[5][i] - q[1][i];
      const double id = 1.0 / (x1 * y2 - x2 * y1);
      const double L00 = (u1 * y2 - u2 * y1) * id, L01 = (u2 * x1 - u1 * x2) * id;
      const double L10 = (w1 * y2 - w2 * y1) * id, L11 = (w2 * x1 - w1 * x2) * id;
      T00 += 2.0 * mu * L00, T11 += 2.0 * mu * L11, T01 += mu * (L01 + L10);
    }
    const double mab0 = y1, mab1 = -x1;  // (the one-by-one loop's differences, the same values)
    const double mbc0 = yc - yb, mbc1 = -(xc - xb);
    const double mca0 = ya - yc, mca1 = -(xa - xc);
    const double sa0 = mca0 + mab0, sa1 = mca1 + mab1, sb0 = mab0 + mbc0, sb1 = mab1 + mbc1;
    const double sc0 = mbc0 + mca0, sc1 = mbc1 + mca1;
    out[0][i] = 0.5 * (T00 * sa0 + T01 * sa1), out[1][i] = 0.5 * (T01 * sa0 + T11 * sa1);
    out[2][i] = 0.5 * (T00 * sb0 + T01 * sb1), out[3][i] = 0.5 * (T01 * sb0 + T11 * sb1);
    out[4][i] = 0.5 * (T00 * sc0 + T01 * sc1), out[5][i] = 0.5 * (T01 * sc0 + T11 * sc1);
  }
}

// CstForcesOneByOne in chunks of 64 elements: the corners' positions (and velocities) gathered
// element by element, CstChunkForces in vector lanes (`#pragma omp simd`), then the scatter in the
// elements' order, stopping at the first inverted element as the one-by-one loop does. The same
// operations in the same order on every value (and no FMA contraction): the forces are
// CstForcesOneByOne's bit for bit (test FdemCst.ChunkedForcesEqualOneByOneBitForBit).
inline bool CstForces(std::size_t begin, std::size_t end, const std::int32_t* conn, const CstReference* ref,
                      const CstMaterial& m, const double* x, const double* v, double* f, std::size_t* bad) {
  const double G2 = 2.0 * m.G, lam = m.lambda, mu = m.damping;
  alignas(64) double r[4][kCstChunk], p[6][kCstChunk], q[6][kCstChunk], out[6][kCstChunk];
  alignas(64) std::int32_t ok[kCstChunk];
  for (std::size_t e0 = begin; e0 < end; e0 += kCstChunk) {
    const std::size_t n = std::min(kCstChunk, end - e0);
    for (std::size_t i = 0; i < n; ++i) {
      const std::int32_t* c = conn + 3 * (e0 + i);
      for (int k = 0; k < 4; ++k) r[k][i] = ref[e0 + i].invX0[k];
      for (int k = 0; k < 3; ++k) p[2 * k][i] = x[2 * c[k]], p[2 * k + 1][i] = x[2 * c[k] + 1];
      if (mu != 0)
        for (int k = 0; k < 3; ++k) q[2 * k][i] = v[2 * c[k]], q[2 * k + 1][i] = v[2 * c[k] + 1];
    }
    if (mu != 0) CstChunkForces<true>(n, r, G2, lam, mu, p, q, out, ok);
    else CstChunkForces<false>(n, r, G2, lam, mu, p, q, out, ok);
    for (std::size_t i = 0; i < n; ++i) {
      if (!ok[i]) {
        if (bad) *bad = e0 + i;
        return false;
      }
      const std::int32_t* c = conn + 3 * (e0 + i);
      for (int k = 0; k < 3; ++k) f[2 * c[k]] -= out[2 * k][i], f[2 * c[k] + 1] -= out[2 * k + 1][i];
    }
  }
  return true;
}

// Strain energy of the small-strain reading of the same law: A0 (G E:E + lambda/2 tr(E)^2).
inline double CstStrainEnergy(std::size_t ne, const std::int32_t* conn, const CstReference* ref, const CstMaterial& m,
                              const double* x) {
  double W = 0;
  for (std::size_t e = 0; e < ne; ++e) {
    const std::int32_t a = conn[3 * e], b = conn[3 * e + 1], c = conn[3 * e + 2];
    Mat2 Xc;
    Xc << x[2 * b] - x[2 * a], x[2 * c] - x[2 * a], x[2 * b + 1] - x[2 * a + 1], x[2 * c + 1] - x[2 * a + 1];
    const Mat2 F = Xc * Eigen::Map<const Mat2>(ref[e].invX0);
    const Mat2 E = 0.5 * (F * F.transpose() - Mat2::Identity());
    W += ref[e].area0 * (m.G * (E.array() * E.array()).sum() + 0.5 * m.lambda * E.trace() * E.trace());
  }
  return W;
}

// Power dissipated by the viscous stress 2 mu_d D of elements [0, ne) at (x, v): sum of
// 2 mu_d (D : D) times the current area [W per m of thickness] (energy balance of viscous runs).
inline double CstViscousPower(std::size_t ne, const std::int32_t* conn, const CstMaterial& m, const double* x,
                              const double* v) {
  if (m.damping == 0) return 0.0;
  double P = 0;
  for (std::size_t e = 0; e < ne; ++e) {
    const std::int32_t a = conn[3 * e], b = conn[3 * e + 1], c = conn[3 * e + 2];
    const double x1 = x[2 * b] - x[2 * a], x2 = x[2 * c] - x[2 * a];
    const double y1 = x[2 * b + 1] - x[2 * a + 1], y2 = x[2 * c + 1] - x[2 * a + 1];
    const double u1 = v[2 * b] - v[2 * a], u2 = v[2 * c] - v[2 * a];
    const double w1 = v[2 * b + 1] - v[2 * a + 1], w2 = v[2 * c + 1] - v[2 * a + 1];
    const double det = x1 * y2 - x2 * y1, id = 1.0 / det;
    const double L00 = (u1 * y2 - u2 * y1) * id, L01 = (u2 * x1 - u1 * x2) * id;
    const double L10 = (w1 * y2 - w2 * y1) * id, L11 = (w2 * x1 - w1 * x2) * id;
    const double D01 = 0.5 * (L01 + L10);
    P += 2.0 * m.damping * (L00 * L00 + L11 * L11 + 2.0 * D01 * D01) * 0.5 * det;
  }
  return P;
}

// Lumped masses: rho A0 / 3 to each node of each element (added to mass, 1 per node).
inline void CstLumpedMass(std::size_t ne, const std::int32_t* conn, const CstReference* ref, double rho, double* mass) {
  for (std::size_t e = 0; e < ne; ++e)
    for (int k = 0; k < 3; ++k) mass[conn[3 * e + k]] += rho * ref[e].area0 / 3.0;
}

}  // namespace breakout::fdem
