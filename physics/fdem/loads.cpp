#include "physics/fdem/loads.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace breakout::fdem {

namespace {

// Adds the consistent nodal forces of a traction t(x, y) on segment a -> b (2-point Gauss).
template <class Traction>
void AddSegmentTraction(const std::vector<double>& x0, const BoundarySegment& s, Traction t, double* f) {
  const double xa = x0[2 * s.a], ya = x0[2 * s.a + 1], xb = x0[2 * s.b], yb = x0[2 * s.b + 1];
  const double L = std::hypot(xb - xa, yb - ya), nx = (yb - ya) / L, ny = -(xb - xa) / L;
  const double g = 0.5 / std::sqrt(3.0);
  for (double xi : {0.5 - g, 0.5 + g}) {
    const std::array<double, 2> tr = t(xa + xi * (xb - xa), ya + xi * (yb - ya), nx, ny);
    const double w = 0.5 * L;  // Gauss weight times the segment length
    f[2 * s.a] += w * (1 - xi) * tr[0], f[2 * s.a + 1] += w * (1 - xi) * tr[1];
    f[2 * s.b] += w * xi * tr[0], f[2 * s.b + 1] += w * xi * tr[1];
  }
}

}  // namespace

double PorePressure(const Mesh& mesh, const FdemMesh& fm, const ElasticityProblem& p, std::size_t e, double x,
                    double y) {
  if (p.vertexPressure.empty()) {
    if (p.flow.P_o == 0 && p.flow.P_w == 0) return 0.0;
    return p.flow.pressure(std::hypot(x, y));
  }
  // Barycentric interpolation of the vertex pressures in element e.
  const std::int32_t* t = &fm.triangles[3 * e];
  double px[3], py[3], pv[3];
  for (int k = 0; k < 3; ++k) {
    const std::int32_t v = fm.nodeVertex[t[k]];
    px[k] = mesh.vertexXY[2 * v], py[k] = mesh.vertexXY[2 * v + 1], pv[k] = p.vertexPressure[v];
  }
  const double det = (px[1] - px[0]) * (py[2] - py[0]) - (px[2] - px[0]) * (py[1] - py[0]);
  const double l1 = ((x - px[0]) * (py[2] - py[0]) - (px[2] - px[0]) * (y - py[0])) / det;
  const double l2 = ((px[1] - px[0]) * (y - py[0]) - (x - px[0]) * (py[1] - py[0])) / det;
  return (1 - l1 - l2) * pv[0] + l1 * pv[1] + l2 * pv[2];
}

// Seepage force, element by element: a constant force (the load factor scales the boundary loads
// only: the flow is established before the confinement is raised, as in the TWC tests).
// Removed elements carry none (their nodes are held still).
PetscErrorCode SeepageForce(const Mesh& mesh, const FdemMesh& fm, const ElasticityProblem& p, FdemSystem& sys) {
  PetscFunctionBeginUser;
  const std::vector<double>& x0 = fm.x0;
  std::vector<double>& fc = sys.constantForce();
  std::fill(fc.begin(), fc.end(), 0.0);
  const bool wet = !p.vertexPressure.empty() || p.flow.P_o != 0 || p.flow.P_w != 0;
  if (wet)
    for (std::size_t e = 0; e < fm.elements(); ++e) {
      if (sys.removed(e)) continue;
      const std::int32_t* t = &fm.triangles[3 * e];
      double F[2] = {0, 0};  // \int_T grad p dA = \oint p n ds (3-point Gauss per edge)
      const double gp[3] = {0.5 - std::sqrt(0.15), 0.5, 0.5 + std::sqrt(0.15)}, gw[3] = {5.0 / 18, 8.0 / 18, 5.0 / 18};
      for (int k = 0; k < 3; ++k) {
        const double xa = x0[2 * t[k]], ya = x0[2 * t[k] + 1];
        const double xb = x0[2 * t[(k + 1) % 3]], yb = x0[2 * t[(k + 1) % 3] + 1];
        for (int q = 0; q < 3; ++q) {
          const double pq = PorePressure(mesh, fm, p, e, xa + gp[q] * (xb - xa), ya + gp[q] * (yb - ya));
          F[0] += gw[q] * pq * (yb - ya);  // n ds = (dy, -dx) on a counter-clockwise edge
          F[1] -= gw[q] * pq * (xb - xa);
        }
      }
      for (int k = 0; k < 3; ++k) fc[2 * t[k]] -= p.alpha * F[0] / 3, fc[2 * t[k] + 1] -= p.alpha * F[1] / 3;
    }
  PetscFunctionReturn(0);
}

void AddPressureOnSegments(const std::vector<double>& x0, const std::vector<BoundarySegment>& segments, double pressure,
                           double* f) {
  for (const auto& s : segments)
    AddSegmentTraction(x0, s, [&](double, double, double nx, double ny) { return std::array<double, 2>{-pressure * nx, -pressure * ny}; },
                       f);
}

PetscErrorCode ApplyLoads(const Mesh& mesh, const FdemMesh& fm, const ElasticityProblem& p, FdemSystem& sys) {
  PetscFunctionBeginUser;
  std::vector<double>& f = sys.externalForce();
  std::fill(f.begin(), f.end(), 0.0);
  const std::vector<double>& x0 = fm.x0;
  const bool total = p.convention == analytic::TractionConvention::Total;
  // What the skeleton sees (docs/design.md "Conventions"): under `total` the pore pressure
  // carries alpha p of the load.
  const double wellEff = WellSkeletonPressure(p);
  const double outerEff = p.confinement - (total ? p.alpha * p.flow.P_o : 0.0);
  AddPressureOnSegments(x0, fm.segmentsOf("well"), wellEff, f.data());
  analytic::Kirsch kirsch;
  kirsch.m = p.material;
  kirsch.a = p.flow.R_w;
  kirsch.S_x = p.S_x, kirsch.S_y = p.S_y, kirsch.P_i = wellEff;
  for (const auto& s : fm.segmentsOf("outer"))
    AddSegmentTraction(
        x0, s,
        [&](double x, double y, double nx, double ny) -> std::array<double, 2> {
          switch (p.outerLoad) {
            case ElasticityProblem::OuterLoad::KirschExact: {
              double c[3];
              kirsch.cartesianStress(x, y, c);
              return {c[0] * nx + c[2] * ny, c[2] * nx + c[1] * ny};
            }
            case ElasticityProblem::OuterLoad::FarField:
              return {p.S_x * nx, p.S_y * ny};
            default:
              return {-outerEff * nx, -outerEff * ny};
          }
        },
        f.data());

  PetscCall(SeepageForce(mesh, fm, p, sys));

  // Constraints.
  for (const auto& [label, component] : p.rollers)
    for (std::int32_t n : fm.nodesOf(label)) sys.constrain(n, component);
  for (const auto& vel : p.velocities)
    for (std::int32_t n : fm.nodesOf(vel.label)) sys.constrain(n, vel.component, vel.value);
  for (const auto& pt : p.fixedPoints) {
    double best = std::numeric_limits<double>::max();
    for (std::size_t n = 0; n < fm.nodes(); ++n) best = std::min(best, std::hypot(x0[2 * n] - pt[0], x0[2 * n + 1] - pt[1]));
    for (std::size_t n = 0; n < fm.nodes(); ++n)
      if (std::hypot(x0[2 * n] - pt[0], x0[2 * n + 1] - pt[1]) <= best * (1 + 1e-12) + 1e-300) {
        sys.constrain(n, 0);
        sys.constrain(n, 1);
      }
  }
  PetscFunctionReturn(0);
}

void ElementStresses(const FdemSystem& sys, std::vector<double>& stress) {
  const std::size_t ne = sys.elements();
  stress.resize(3 * ne);
  CstMaterial elastic = sys.parameters().cst;
  elastic.damping = 0;
  const double* x = sys.x();
  const auto& conn = sys.triangles();
  for (std::size_t e = 0; e < ne; ++e) {
    const std::int32_t a = conn[3 * e], b = conn[3 * e + 1], c = conn[3 * e + 2];
    const Mat2 T = CstStress(elastic, sys.references()[e], x + 2 * a, x + 2 * b, x + 2 * c, x, x, x, nullptr);
    stress[3 * e] = T(0, 0), stress[3 * e + 1] = T(1, 1), stress[3 * e + 2] = T(0, 1);
  }
}

void FdemErrors(const FdemSystem& sys, const std::function<std::array<double, 2>(double, double)>& exactU,
                const std::function<double(double, double)>& exactHoop, double& uError, double& hoopError) {
  // Dunavant's 6-point rule, exact for degree 4: barycentric (a, a, 1 - 2a) and permutations.
  const double A[2] = {0.445948490915965, 0.091576213509771}, W[2] = {0.223381589678011, 0.109951743655322};
  std::vector<double> stress;
  ElementStresses(sys, stress);
  const double* x = sys.x();
  const std::vector<double>& x0 = sys.x0();
  const auto& conn = sys.triangles();
  double eu = 0, nu = 0, es = 0, ns = 0;
  for (std::size_t e = 0; e < sys.elements(); ++e) {
    const std::int32_t n[3] = {conn[3 * e], conn[3 * e + 1], conn[3 * e + 2]};
    const double area = sys.references()[e].area0;
    for (int g = 0; g < 2; ++g)
      for (int perm = 0; perm < 3; ++perm) {
        double l[3] = {A[g], A[g], A[g]};
        l[perm] = 1 - 2 * A[g];
        double px = 0, py = 0, ux = 0, uy = 0;
        for (int k = 0; k < 3; ++k) {
          px += l[k] * x0[2 * n[k]], py += l[k] * x0[2 * n[k] + 1];
          ux += l[k] * (x[2 * n[k]] - x0[2 * n[k]]), uy += l[k] * (x[2 * n[k] + 1] - x0[2 * n[k] + 1]);
        }
        const auto u = exactU(px, py);
        eu += W[g] * area * ((ux - u[0]) * (ux - u[0]) + (uy - u[1]) * (uy - u[1]));
        nu += W[g] * area * (u[0] * u[0] + u[1] * u[1]);
      }
    const double sxx = stress[3 * e], syy = stress[3 * e + 1], sxy = stress[3 * e + 2];
    for (int k = 0; k < 3; ++k) {
      const double px = 0.5 * (x0[2 * n[k]] + x0[2 * n[(k + 1) % 3]]), py = 0.5 * (x0[2 * n[k] + 1] + x0[2 * n[(k + 1) % 3] + 1]);
      const double r = std::hypot(px, py), c = px / r, s = py / r;
      const double hoop = sxx * s * s + syy * c * c - 2 * sxy * s * c, want = exactHoop(px, py);
      es += area / 3 * (hoop - want) * (hoop - want);
      ns += area / 3 * want * want;
    }
  }
  uError = std::sqrt(eu / nu);
  hoopError = std::sqrt(es / ns);
}

}  // namespace breakout::fdem
