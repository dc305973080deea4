// The static FE path (-mech fe): one SNES solve of the plane-strain equilibrium (StaticElasticity,
// physics/elasticity), its cell stresses and its errors against the scene's analytic reference.
#include <cmath>

#include "app/references.hpp"
#include "physics/elasticity/static_fe.hpp"

namespace breakout {

analytic::PoroCylinder PoroReference(const ElasticityProblem& p) {
  analytic::PoroCylinder c;
  c.m = p.material;
  c.flow = p.flow;
  c.alpha = p.alpha;
  c.P_mw = p.wellPressure;
  c.S_c = p.confinement;
  c.convention = p.convention;
  return c;
}

analytic::Kirsch KirschReference(const ElasticityProblem& p) {
  analytic::Kirsch k;
  k.m = p.material;
  k.a = p.flow.R_w;
  k.S_x = p.S_x, k.S_y = p.S_y, k.P_i = p.wellPressure;
  return k;
}

namespace {

// Cell stresses of a displacement given at the vertices (exact for P1).
void StressFromVertexDisplacement(const Mesh& mesh, const analytic::Elastic& m, const std::vector<double>& u,
                                  std::vector<double>& stress) {
  const size_t nc = mesh.cellVertices.size() / 3;
  stress.resize(3 * nc);
  const double G = m.G(), L = m.lambda();
  for (size_t c = 0; c < nc; ++c) {
    const PetscInt* vs = &mesh.cellVertices[3 * c];
    double x[3], y[3];
    for (int k = 0; k < 3; ++k) x[k] = mesh.vertexXY[2 * vs[k]], y[k] = mesh.vertexXY[2 * vs[k] + 1];
    const double t2 = (x[1] - x[0]) * (y[2] - y[0]) - (x[2] - x[0]) * (y[1] - y[0]);
    const double gx[3] = {(y[1] - y[2]) / t2, (y[2] - y[0]) / t2, (y[0] - y[1]) / t2};
    const double gy[3] = {(x[2] - x[1]) / t2, (x[0] - x[2]) / t2, (x[1] - x[0]) / t2};
    double exx = 0, eyy = 0, exy = 0;
    for (int k = 0; k < 3; ++k) {
      const double ux = u[2 * vs[k]], uy = u[2 * vs[k] + 1];
      exx += ux * gx[k], eyy += uy * gy[k], exy += 0.5 * (ux * gy[k] + uy * gx[k]);
    }
    stress[3 * c] = L * (exx + eyy) + 2 * G * exx;
    stress[3 * c + 1] = L * (exx + eyy) + 2 * G * eyy;
    stress[3 * c + 2] = 2 * G * exy;
  }
}

}  // namespace

double CellPressure(const Mesh& mesh, const ElasticityProblem& p, size_t c) {
  const PetscInt* vs = &mesh.cellVertices[3 * c];
  if (!p.vertexPressure.empty()) return (p.vertexPressure[vs[0]] + p.vertexPressure[vs[1]] + p.vertexPressure[vs[2]]) / 3;
  if (p.flow.P_o == 0 && p.flow.P_w == 0) return 0.0;
  const double x = (mesh.vertexXY[2 * vs[0]] + mesh.vertexXY[2 * vs[1]] + mesh.vertexXY[2 * vs[2]]) / 3;
  const double y = (mesh.vertexXY[2 * vs[0] + 1] + mesh.vertexXY[2 * vs[1] + 1] + mesh.vertexXY[2 * vs[2] + 1]) / 3;
  return p.flow.pressure(std::hypot(x, y));
}


std::vector<Field> StressFields(const std::vector<double>& cellStress, const std::vector<double>& cellPressure,
                                double alpha) {
  const size_t nc = cellPressure.size();
  const char* names[] = {"sigma_eff_xx", "sigma_eff_yy", "sigma_eff_xy", "sigma_eff_1", "sigma_eff_2",
                         "sigma_xx", "sigma_yy", "sigma_xy", "sigma_1", "sigma_2", "p_cell"};
  std::vector<Field> fields;
  for (const char* n : names) fields.push_back({n, 1, std::vector<double>(nc)});
  for (size_t c = 0; c < nc; ++c) {
    const double* t = &cellStress[3 * c];
    const double ap = alpha * cellPressure[c];
    const double m = 0.5 * (t[0] + t[1]), R = std::hypot(0.5 * (t[0] - t[1]), t[2]);
    const double v[11] = {t[0], t[1], t[2], m + R, m - R, t[0] - ap, t[1] - ap, t[2], m + R - ap, m - R - ap,
                          cellPressure[c]};
    for (int i = 0; i < 11; ++i) fields[i].values[c] = v[i];
  }
  return fields;
}

PetscErrorCode RunStaticFe(const Mesh& mesh, const MechanicsOptions& o, MechanicsResult& r) {
  MPI_Comm comm = PetscObjectComm((PetscObject)mesh.dm);
  PetscFunctionBeginUser;
  PetscCheck(o.problem.velocities.empty() && o.problem.fixedPoints.empty(), comm, PETSC_ERR_USER_INPUT,
             "-load_velocity and -load_fix_points are FDEM loads; the static FE path takes rollers (-load_rollers)");
  StaticElasticity fe;
  const double t0 = WallTime();
  PetscCall(fe.setup(mesh, o.feDegree, o.problem));
  PetscCall(fe.solve());
  const double solveTime = WallTime() - t0;
  PetscCall(fe.vertexDisplacement(r.vertexDisplacement));
  StressFromVertexDisplacement(mesh, o.problem.material, r.vertexDisplacement, r.cellStress);
  r.cellPressure.resize(mesh.cellVertices.size() / 3);
  for (size_t c = 0; c < r.cellPressure.size(); ++c) r.cellPressure[c] = CellPressure(mesh, o.problem, c);
  r.reference = ReferenceFor(mesh, o);
  if (r.reference == Reference::PoroCylinder) PetscCall(fe.errors(PoroReference(o.problem), r.uError, r.hoopError));
  if (r.reference == Reference::Kirsch) PetscCall(fe.errors(KirschReference(o.problem), r.uError, r.hoopError));
  r.json.set("method", "fe").set("degree", o.feDegree).set("unknowns", static_cast<long>(fe.globalDofs()))
      .set("solve_s", solveTime);
  PetscCall(PetscPrintf(comm, "mechanics: static FE P%d, %" PetscInt_FMT " unknowns, solved in %.3g s\n", o.feDegree,
                        fe.globalDofs(), solveTime));
  PetscFunctionReturn(0);
}

}  // namespace breakout
