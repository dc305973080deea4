#include <petscds.h>

#include <cmath>

#include "physics/elasticity/static_fe.hpp"
#include "breakout/linear_solver.hpp"
#include "breakout/util.hpp"
#include "physics/elasticity/kernels.hpp"

namespace breakout {

std::vector<std::string> ElasticityProblem::labels() const {
  // 'well' and 'outer' where something acts on them: a solid specimen (no hole) loaded by
  // platens needs neither.
  const bool wet = flow.P_o != 0 || flow.P_w != 0 || !vertexPressure.empty();
  std::vector<std::string> l;
  if (wellPressure != 0 || wet) l.push_back("well");
  if (confinement != 0 || outerLoad != OuterLoad::Pressure || wet) l.push_back("outer");
  for (const auto& r : rollers) l.push_back(r.first);
  for (const auto& v : velocities) l.push_back(v.label);
  return l;
}


namespace {

PetscErrorCode Zero(PetscInt, PetscReal, const PetscReal[], PetscInt Nc, PetscScalar* u, void*) {
  for (PetscInt c = 0; c < Nc; ++c) u[c] = 0;
  return 0;
}

PetscErrorCode ExactDisplacement(PetscInt, PetscReal, const PetscReal x[], PetscInt, PetscScalar* u, void* ctx) {
  const auto* c = static_cast<const analytic::PoroCylinder*>(ctx);
  const double r = std::hypot(x[0], x[1]), ur = c->u_r(r);
  u[0] = ur * x[0] / r;
  u[1] = ur * x[1] / r;
  return 0;
}

// A pure-traction problem (no roller, nothing fixed: the far-field square) has the rigid-body
// modes in its null space, and the direct solve fails. Pinning removes them without changing the
// stresses: vertex A (least x; least |y| among those) fixed in x and y, vertex B (largest x)
// fixed in y; B - A is not vertical, so the rotation is removed too. The pinned solution is the
// free one plus a rigid motion. Each rank marks its copy of A and B (found by coordinates).
PetscErrorCode PinRigidModes(DM dm, const char* name) {
  MPI_Comm comm = PetscObjectComm((PetscObject)dm);
  PetscInt vStart, vEnd;
  Vec coords;
  PetscSection cs;
  const PetscScalar* xc;
  PetscFunctionBeginUser;
  PetscCall(DMPlexGetDepthStratum(dm, 0, &vStart, &vEnd));
  PetscCall(DMGetCoordinatesLocal(dm, &coords));
  PetscCall(DMGetCoordinateSection(dm, &cs));
  PetscCall(VecGetArrayRead(coords, &xc));
  auto at = [&](PetscInt v, double* X) -> PetscErrorCode {
    PetscInt off;
    PetscFunctionBeginUser;
    PetscCall(PetscSectionGetOffset(cs, v, &off));
    X[0] = PetscRealPart(xc[off]);
    X[1] = PetscRealPart(xc[off + 1]);
    PetscFunctionReturn(0);
  };
  double ends[2][2] = {{0.0, 0.0}, {0.0, 0.0}};  // A, B
  for (int k = 0; k < 2; ++k) {
    const double sign = k == 0 ? 1.0 : -1.0;  // A: least x; B: largest x
    double best[2] = {INFINITY, INFINITY}, key = INFINITY;
    for (PetscInt v = vStart; v < vEnd; ++v) {
      double X[2] = {0.0, 0.0};
      PetscCall(at(v, X));
      const double kx = sign * X[0];
      if (kx < key - 1e-12 * std::fabs(key) || (std::fabs(kx - key) <= 1e-12 * std::fabs(key) && std::fabs(X[1]) < std::fabs(best[1])))
        key = kx, best[0] = X[0], best[1] = X[1];
    }
    struct {
      double value;
      int rank;
    } mine{key, 0}, global;
    MPI_Comm_rank(comm, &mine.rank);
    PetscCallMPI(MPI_Allreduce(&mine, &global, 1, MPI_DOUBLE_INT, MPI_MINLOC, comm));
    if (mine.rank == global.rank) ends[k][0] = best[0], ends[k][1] = best[1];
    PetscCallMPI(MPI_Bcast(ends[k], 2, MPI_DOUBLE, global.rank, comm));
  }
  PetscCall(DMCreateLabel(dm, name));
  for (PetscInt v = vStart; v < vEnd; ++v) {
    double X[2] = {0.0, 0.0};
    PetscCall(at(v, X));
    for (int k = 0; k < 2; ++k)
      if (X[0] == ends[k][0] && X[1] == ends[k][1]) PetscCall(DMSetLabelValue(dm, name, v, k + 1));
  }
  PetscCall(VecRestoreArrayRead(coords, &xc));
  PetscFunctionReturn(0);
}

}  // namespace

StaticElasticity::~StaticElasticity() {
  if (MpiFinalized()) return;
  SNESDestroy(&snes_);
  VecDestroy(&solution_);
  VecDestroy(&pressure_);
  PetscFEDestroy(&feAux_);
  DMDestroy(&dmAux_);
  PetscFEDestroy(&fe_);
  DMDestroy(&dmFree_);
  DMDestroy(&dm_);
}

PetscInt StaticElasticity::globalDofs() const {
  PetscInt n = 0;
  if (solution_) VecGetSize(solution_, &n);
  return n;
}

PetscErrorCode StaticElasticity::setup(const Mesh& mesh, int degree, const ElasticityProblem& p) {
  MPI_Comm comm = PetscObjectComm((PetscObject)mesh.dm);
  PetscFunctionBeginUser;
  mesh_ = &mesh;
  degree_ = degree;
  problem_ = p;
  PetscCheck(p.material.E > 0, comm, PETSC_ERR_USER_INPUT, "E must be > 0, got %g", p.material.E);
  PetscCheck(p.material.nu > -1 && p.material.nu < 0.5, comm, PETSC_ERR_USER_INPUT,
             "Poisson's ratio must lie in (-1, 0.5), got %g", p.material.nu);
  for (const char* l : {"well", "outer"}) PetscCall(RequireLabel(mesh, l, "the boundary pressures"));
  // PETSc 3.18 crashes integrating boundary terms on curved (second-order coordinate) cells.
  PetscCheck(mesh.geometryOrder == 1, comm, PETSC_ERR_USER_INPUT,
             "the static FE path applies boundary pressures, which needs straight cells: use -mesh_order 1");
  for (const auto& r : p.rollers) PetscCall(RequireLabel(mesh, r.first, "a roller"));

  PetscCall(PetscFECreateLagrange(comm, 2, 2, PETSC_TRUE, degree, 2 * degree, &fe_));
  PetscCall(PetscObjectSetName((PetscObject)fe_, "u"));
  PetscCall(DMClone(mesh.dm, &dm_));
  PetscCall(DMSetField(dm_, 0, nullptr, (PetscObject)fe_));
  PetscCall(DMCreateDS(dm_));
  PetscDS ds;
  PetscCall(DMGetDS(dm_, &ds));
  const bool wet = p.flow.P_o != 0 || p.flow.P_w != 0;
  const bool darcy = !p.vertexPressure.empty();
  PetscCall(PetscDSSetResidual(ds, 0, darcy ? elasticity::f0_u_aux_pressure : wet ? elasticity::f0_u_thiem : nullptr,
                               elasticity::f1_u));
  PetscCall(PetscDSSetJacobian(ds, 0, 0, nullptr, nullptr, nullptr, elasticity::g3_uu));
  // Effective pressures: what the solid skeleton sees on each boundary (analytic/elasticity.hpp).
  const bool total = p.convention == analytic::TractionConvention::Total;
  PetscScalar c[elasticity::kNumConstants];
  c[elasticity::kG] = p.material.G();
  c[elasticity::kLambda] = p.material.lambda();
  c[elasticity::kAlpha] = p.alpha;
  c[elasticity::kPo] = p.flow.P_o;
  c[elasticity::kPw] = p.flow.P_w;
  c[elasticity::kRw] = p.flow.R_w;
  c[elasticity::kRo] = p.flow.R_o;
  c[elasticity::kWellTraction] = p.wellPressure - (total ? p.alpha * p.flow.P_w : 0.0);
  c[elasticity::kOuterTraction] = p.confinement - (total ? p.alpha * p.flow.P_o : 0.0);
  c[elasticity::kSx] = p.S_x;
  c[elasticity::kSy] = p.S_y;
  c[elasticity::kHole] = p.flow.R_w;
  PetscCall(PetscDSSetConstants(ds, elasticity::kNumConstants, c));
  for (const auto& [name, component] : p.rollers) {
    DMLabel label;
    std::vector<PetscInt> values;
    PetscCall(DMGetLabel(dm_, name.c_str(), &label));
    PetscCall(LabelValuesAllRanks(dm_, name.c_str(), values));
    const PetscInt comp = component;
    PetscCall(DMAddBoundary(dm_, DM_BC_ESSENTIAL, name.c_str(), label, static_cast<PetscInt>(values.size()),
                            values.data(), 0, 1, &comp, (void (*)(void))Zero, nullptr, nullptr, nullptr));
  }
  if (p.rollers.empty()) {  // pure traction: pin the rigid-body modes (PinRigidModes)
    DMLabel label;
    PetscCall(PinRigidModes(dm_, "rigid_pins"));
    PetscCall(DMGetLabel(dm_, "rigid_pins", &label));
    const PetscInt both[2] = {0, 1}, a = 1, b = 2, y = 1;
    PetscCall(DMAddBoundary(dm_, DM_BC_ESSENTIAL, "pin_a", label, 1, &a, 0, 2, both, (void (*)(void))Zero, nullptr,
                            nullptr, nullptr));
    PetscCall(DMAddBoundary(dm_, DM_BC_ESSENTIAL, "pin_b", label, 1, &b, 0, 1, &y, (void (*)(void))Zero, nullptr,
                            nullptr, nullptr));
  }
  const char* names[2] = {"well", "outer"};
  for (int i = 0; i < 2; ++i) {
    DMLabel label;
    std::vector<PetscInt> values;
    PetscInt bd;
    PetscWeakForm wf;
    PetscCall(DMGetLabel(dm_, names[i], &label));
    PetscCall(LabelValuesAllRanks(dm_, names[i], values));
    PetscCall(DMAddBoundary(dm_, DM_BC_NATURAL, names[i], label, static_cast<PetscInt>(values.size()), values.data(), 0,
                            0, nullptr, nullptr, nullptr, nullptr, &bd));
    PetscCall(PetscDSGetBoundary(ds, bd, &wf, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr,
                                 nullptr, nullptr, nullptr));
    for (PetscInt v : values)
      PetscCall(PetscWeakFormSetIndexBdResidual(wf, label, v, 0, 0, 0,
                                                i == 0 ? elasticity::f0_bd_pressure<elasticity::kWellTraction>
                                                : p.outerLoad == ElasticityProblem::OuterLoad::KirschExact
                                                    ? elasticity::f0_bd_kirsch
                                                : p.outerLoad == ElasticityProblem::OuterLoad::FarField
                                                    ? elasticity::f0_bd_farfield
                                                    : elasticity::f0_bd_pressure<elasticity::kOuterTraction>,
                                                0, nullptr));
  }
  if (darcy) PetscCall(attachPressure(mesh, p.vertexPressure));
  PetscCall(DMClone(mesh.dm, &dmFree_));
  PetscCall(DMSetField(dmFree_, 0, nullptr, (PetscObject)fe_));
  PetscCall(DMCreateDS(dmFree_));

  PetscCall(DMCreateGlobalVector(dm_, &solution_));
  PetscCall(PetscObjectSetName((PetscObject)solution_, "u"));
  PetscCall(VecZeroEntries(solution_));
  PetscCall(CreateLinearSnes(dm_, "mech_", &snes_));
  PetscFunctionReturn(0);
}

// The Darcy pore pressure as PETSc's auxiliary field: a P1 field on a clone of the mesh, whose
// gradient reaches the residual kernel as a_x (f0 = alpha grad p, kernels.hpp).
PetscErrorCode StaticElasticity::attachPressure(const Mesh& mesh, const std::vector<double>& vertexPressure) {
  MPI_Comm comm = PetscObjectComm((PetscObject)mesh.dm);
  PetscInt vStart, vEnd;
  PetscSection s;
  PetscScalar* a;
  PetscFunctionBeginUser;
  PetscCall(DMPlexGetDepthStratum(mesh.dm, 0, &vStart, &vEnd));
  PetscCheck(static_cast<PetscInt>(vertexPressure.size()) == vEnd - vStart, comm, PETSC_ERR_ARG_SIZ,
             "the Darcy pressure has %zu values for %" PetscInt_FMT " vertices", vertexPressure.size(), vEnd - vStart);
  PetscCall(PetscFECreateLagrange(comm, 2, 1, PETSC_TRUE, 1, 2 * degree_, &feAux_));
  PetscCall(PetscObjectSetName((PetscObject)feAux_, "p"));
  PetscCall(PetscFECopyQuadrature(fe_, feAux_));
  PetscCall(DMClone(mesh.dm, &dmAux_));
  PetscCall(DMSetField(dmAux_, 0, nullptr, (PetscObject)feAux_));
  PetscCall(DMCreateDS(dmAux_));
  PetscCall(DMCreateLocalVector(dmAux_, &pressure_));
  PetscCall(DMGetLocalSection(dmAux_, &s));
  PetscCall(VecGetArray(pressure_, &a));
  for (PetscInt v = vStart; v < vEnd; ++v) {
    PetscInt off;
    PetscCall(PetscSectionGetOffset(s, v, &off));
    a[off] = vertexPressure[v - vStart];
  }
  PetscCall(VecRestoreArray(pressure_, &a));
  PetscCall(DMSetAuxiliaryVec(dm_, nullptr, 0, 0, pressure_));
  PetscFunctionReturn(0);
}

PetscErrorCode StaticElasticity::vertexDisplacement(std::vector<double>& u) const {
  Vec loc;
  PetscSection s;
  PetscInt vStart, vEnd;
  const PetscScalar* a;
  PetscFunctionBeginUser;
  PetscCall(DMGetLocalVector(dm_, &loc));
  PetscCall(DMGlobalToLocal(dm_, solution_, INSERT_VALUES, loc));
  PetscCall(DMPlexInsertBoundaryValues(dm_, PETSC_TRUE, loc, 0.0, nullptr, nullptr, nullptr));
  PetscCall(DMGetLocalSection(dm_, &s));
  PetscCall(DMPlexGetDepthStratum(dm_, 0, &vStart, &vEnd));
  PetscCall(VecGetArrayRead(loc, &a));
  u.resize(2 * (vEnd - vStart));
  for (PetscInt v = vStart; v < vEnd; ++v) {
    PetscInt off;
    PetscCall(PetscSectionGetOffset(s, v, &off));
    u[2 * (v - vStart)] = PetscRealPart(a[off]);
    u[2 * (v - vStart) + 1] = PetscRealPart(a[off + 1]);
  }
  PetscCall(VecRestoreArrayRead(loc, &a));
  PetscCall(DMRestoreLocalVector(dm_, &loc));
  PetscFunctionReturn(0);
}

PetscErrorCode StaticElasticity::solve() {
  PetscFunctionBeginUser;
  PetscCall(SNESSolve(snes_, nullptr, solution_));
  SNESConvergedReason reason;
  PetscCall(SNESGetConvergedReason(snes_, &reason));
  PetscCheck(reason > 0, PetscObjectComm((PetscObject)snes_), PETSC_ERR_NOT_CONVERGED,
             "the static elasticity solve did not converge (%s)", SNESConvergedReasons[reason]);
  PetscFunctionReturn(0);
}

PetscErrorCode StaticElasticity::errors(const analytic::PoroCylinder& exact, double& uError, double& hoopError) {
  return computeErrors(ExactDisplacement,
                       [](double x, double y, const void* ctx) {
                         return static_cast<const analytic::PoroCylinder*>(ctx)->effectiveStress(std::hypot(x, y)).tt;
                       },
                       &exact, uError, hoopError);
}

PetscErrorCode StaticElasticity::errors(const analytic::Kirsch& exact, double& uError, double& hoopError) {
  return computeErrors(
      [](PetscInt, PetscReal, const PetscReal x[], PetscInt, PetscScalar* u, void* ctx) -> PetscErrorCode {
        const auto* k = static_cast<const analytic::Kirsch*>(ctx);
        const double r = std::hypot(x[0], x[1]), t = std::atan2(x[1], x[0]);
        const analytic::Polar d = k->displacement(r, t);
        u[0] = d.rr * std::cos(t) - d.tt * std::sin(t);
        u[1] = d.rr * std::sin(t) + d.tt * std::cos(t);
        return 0;
      },
      [](double x, double y, const void* ctx) {
        return static_cast<const analytic::Kirsch*>(ctx)->stress(std::hypot(x, y), std::atan2(y, x)).tt;
      },
      &exact, uError, hoopError);
}

PetscErrorCode StaticElasticity::computeErrors(DisplacementFn exactU, HoopFn exactHoop, const void* ctx, double& uError,
                                               double& hoopError) {
  PetscFunctionBeginUser;
  double normExact;
  PetscCall(RelativeL2Error(dm_, dmFree_, exactU, const_cast<void*>(ctx), solution_, uError, normExact));

  // Hoop effective stress of P1 on straight cells: constant per cell, against the exact stress
  // at the three edge midpoints (a rule exact for quadratics).
  hoopError = NAN;
  if (degree_ == 1 && mesh_->geometryOrder == 1) {
    Vec loc;
    PetscSection s;
    PetscInt cStart, cEnd, vStart, vEnd;
    const PetscScalar* a;
    PetscCall(DMGetLocalVector(dm_, &loc));
    PetscCall(DMGlobalToLocal(dm_, solution_, INSERT_VALUES, loc));
    PetscCall(DMPlexInsertBoundaryValues(dm_, PETSC_TRUE, loc, 0.0, nullptr, nullptr, nullptr));
    PetscCall(DMGetLocalSection(dm_, &s));
    PetscCall(DMPlexGetHeightStratum(dm_, 0, &cStart, &cEnd));
    PetscCall(DMPlexGetDepthStratum(dm_, 0, &vStart, &vEnd));
    PetscCall(VecGetArrayRead(loc, &a));
    const double G = problem_.material.G(), L = problem_.material.lambda();
    double e2 = 0, n2 = 0;
    for (PetscInt c = cStart; c < cEnd; ++c) {
      const PetscInt* vs = &mesh_->cellVertices[3 * (c - cStart)];
      double x[3], y[3], ux[3], uy[3];
      for (int k = 0; k < 3; ++k) {
        PetscInt off;
        PetscCall(PetscSectionGetOffset(s, vs[k] + vStart, &off));
        x[k] = mesh_->vertexXY[2 * vs[k]], y[k] = mesh_->vertexXY[2 * vs[k] + 1];
        ux[k] = PetscRealPart(a[off]), uy[k] = PetscRealPart(a[off + 1]);
      }
      const double t2 = (x[1] - x[0]) * (y[2] - y[0]) - (x[2] - x[0]) * (y[1] - y[0]);
      const double gx[3] = {(y[1] - y[2]) / t2, (y[2] - y[0]) / t2, (y[0] - y[1]) / t2};
      const double gy[3] = {(x[2] - x[1]) / t2, (x[0] - x[2]) / t2, (x[1] - x[0]) / t2};
      double exx = 0, eyy = 0, exy = 0;
      for (int k = 0; k < 3; ++k) exx += ux[k] * gx[k], eyy += uy[k] * gy[k], exy += 0.5 * (ux[k] * gy[k] + uy[k] * gx[k]);
      const double sxx = L * (exx + eyy) + 2 * G * exx, syy = L * (exx + eyy) + 2 * G * eyy, sxy = 2 * G * exy;
      const double area = 0.5 * std::fabs(t2);
      for (int k = 0; k < 3; ++k) {
        const double px = 0.5 * (x[k] + x[(k + 1) % 3]), py = 0.5 * (y[k] + y[(k + 1) % 3]);
        const double r = std::hypot(px, py), cs = px / r, sn = py / r;
        const double hoop = sxx * sn * sn + syy * cs * cs - 2 * sxy * sn * cs;
        const double want = exactHoop(px, py, ctx);
        e2 += area / 3 * (hoop - want) * (hoop - want);
        n2 += area / 3 * want * want;
      }
    }
    PetscCall(VecRestoreArrayRead(loc, &a));
    PetscCall(DMRestoreLocalVector(dm_, &loc));
    double local[2] = {e2, n2}, global[2];
    PetscCallMPI(MPI_Allreduce(local, global, 2, MPI_DOUBLE, MPI_SUM, PetscObjectComm((PetscObject)dm_)));
    hoopError = std::sqrt(global[0] / global[1]);
  }
  PetscFunctionReturn(0);
}

}  // namespace breakout
