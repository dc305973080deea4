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
// element in *bad, if an element is inverted (det F <= 0).
inline bool CstForces(std::size_t begin, std::size_t end, const std::int32_t* conn, const CstReference* ref,
                      const CstMaterial& m, const double* x, const double* v, double* f, std::size_t* bad) {
  for (std::size_t e = begin; e < end; ++e) {
    const std::int32_t a = conn[3 * e], b = conn[3 * e + 1], c = conn[3 * e + 2];
    double J;
    const Mat2 T = CstStress(m, ref[e], x + 2 * a, x + 2 * b, x + 2 * c, v + 2 * a, v + 2 * b, v + 2 * c, &J);
    if (!(J > 0)) {
      if (bad) *bad = e;
      return false;
    }
    // Outward normals times lengths of the current edges a->b, b->c, c->a (counter-clockwise).
    const Vec2 mab(x[2 * b + 1] - x[2 * a + 1], -(x[2 * b] - x[2 * a]));
    const Vec2 mbc(x[2 * c + 1] - x[2 * b + 1], -(x[2 * c] - x[2 * b]));
    const Vec2 mca(x[2 * a + 1] - x[2 * c + 1], -(x[2 * a] - x[2 * c]));
    const Vec2 fa = -0.5 * T * (mca + mab), fb = -0.5 * T * (mab + mbc), fc = -0.5 * T * (mbc + mca);
    f[2 * a] += fa[0], f[2 * a + 1] += fa[1];
    f[2 * b] += fb[0], f[2 * b + 1] += fb[1];
    f[2 * c] += fc[0], f[2 * c + 1] += fc[1];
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

// Lumped masses: rho A0 / 3 to each node of each element (added to mass, 1 per node).
inline void CstLumpedMass(std::size_t ne, const std::int32_t* conn, const CstReference* ref, double rho, double* mass) {
  for (std::size_t e = 0; e < ne; ++e)
    for (int k = 0; k < 3; ++k) mass[conn[3 * e + k]] += rho * ref[e].area0 / 3.0;
}

}  // namespace breakout::fdem
