// The FDEM's numerical rules: see rules.hpp.
#include "physics/fdem/rules.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace breakout::fdem {

namespace {
double TriangleArea(const FdemMesh& m, const std::int32_t* t) {
  const double* x = m.x0.data();
  return 0.5 * std::fabs((x[2 * t[1]] - x[2 * t[0]]) * (x[2 * t[2] + 1] - x[2 * t[0] + 1]) -
                         (x[2 * t[2]] - x[2 * t[0]]) * (x[2 * t[1] + 1] - x[2 * t[0] + 1]));
}
double Distance(const FdemMesh& m, std::int32_t a, std::int32_t b) {
  return std::hypot(m.x0[2 * b] - m.x0[2 * a], m.x0[2 * b + 1] - m.x0[2 * a + 1]);
}
}  // namespace

double JointMatchedContactPenalty(const FdemMesh& mesh, double pn) {
  if (mesh.joints.empty()) return pn * 1.0 / 6;
  double altitudeOverH = 0;
  for (std::size_t j = 0; j < mesh.joints.size(); ++j) {
    const Joint& J = mesh.joints[j];
    const std::int32_t* t = &mesh.triangles[3 * mesh.jointElements[2 * j]];
    altitudeOverH += 2 * TriangleArea(mesh, t) / Distance(mesh, J.a1, J.b1) / J.h;
  }
  altitudeOverH /= mesh.joints.size();
  return pn * altitudeOverH / 6;
}

double ContactTimeStepBound(const FdemSystem& sys, const FdemMesh& mesh) {
  const FdemParameters& par = sys.parameters();
  double maxEdge = 0, minAltitude = std::numeric_limits<double>::infinity();
  double minMass = std::numeric_limits<double>::infinity();
  for (std::size_t e = 0; e < mesh.elements(); ++e) {
    if (!sys.contactRegion(e) && !sys.growable()) continue;  // a growing zone: wherever it may reach
    const std::int32_t* t = &mesh.triangles[3 * e];
    double longest = 0;
    for (int k = 0; k < 3; ++k) longest = std::max(longest, Distance(mesh, t[k], t[(k + 1) % 3]));
    maxEdge = std::max(maxEdge, longest);
    minAltitude = std::min(minAltitude, 2 * sys.references()[e].area0 / longest);
    for (int k = 0; k < 3; ++k) minMass = std::min(minMass, sys.masses()[t[k]]);
  }
  if (!(maxEdge > 0)) return 0.0;
  double dt = CriticalTimeStepWithContact(0.0, ContactNodeStiffness(par.contactParameters, maxEdge, minAltitude), minMass);
  if (par.damping == Damping::Local) dt /= std::sqrt(1.0 + par.localDamping);
  return dt;
}

double ScaleMassesToTimeStep(FdemSystem& sys, const FdemMesh& mesh, double pn, double pt, double targetDt) {
  const FdemParameters& par = sys.parameters();
  const double M = par.cst.lambda + 2 * par.cst.G;
  std::vector<double> k(sys.nodes(), 0.0);
  for (std::size_t e = 0; e < sys.elements(); ++e) {
    const std::int32_t* t = &mesh.triangles[3 * e];
    double perimeter2 = 0;
    for (int i = 0; i < 3; ++i) {
      const double dx = mesh.x0[2 * t[(i + 1) % 3]] - mesh.x0[2 * t[i]];
      const double dy = mesh.x0[2 * t[(i + 1) % 3] + 1] - mesh.x0[2 * t[i] + 1];
      perimeter2 += dx * dx + dy * dy;
    }
    // Row sum bound of a CST stiffness: M sum|edge|^2 / (4 A) per node, times 2 for the coupling.
    const double ke = M * perimeter2 / (2 * sys.references()[e].area0);
    for (int i = 0; i < 3; ++i) k[t[i]] += ke;
  }
  for (const Joint& j : mesh.joints) {
    const double L = Distance(mesh, j.a1, j.b1);
    const double kj = 2 * std::max(pn, pt) * L / (2 * j.h);
    for (std::int32_t n : {j.a1, j.b1, j.a2, j.b2}) k[n] += kj;
  }
  double added = 0, total = 0;
  std::vector<double>& m = sys.masses();
  for (std::size_t n = 0; n < sys.nodes(); ++n) {
    total += m[n];
    const double need = k[n] * targetDt * targetDt / 4;  // omega^2 <= k/m, dt <= 2/omega
    if (need > m[n]) added += need - m[n], m[n] = need;
  }
  return added / total;
}

}  // namespace breakout::fdem
