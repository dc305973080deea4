// The Darcy solve: PetscFE discretisation (snes ex12 style), permeability as a P0 auxiliary
// field, consistent boundary fluxes from the residual of the unconstrained problem.
#include "physics/darcy/darcy.hpp"

#include <petscdmplex.h>
#include <petscsf.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "breakout/linear_solver.hpp"
#include "breakout/logging.hpp"
#include "breakout/util.hpp"
#include "physics/darcy/kernels.hpp"

namespace breakout {

PetscErrorCode DarcyOptionsFromOptions(MPI_Comm comm, DarcyOptions& o) {
  static const char* assemblies[] = {"auto", "p1", "fem"};
  PetscInt degree = o.degree, assembly = 0;
  char label[256] = "";
  PetscBool fluxSet = PETSC_FALSE;
  PetscFunctionBeginUser;
  PetscOptionsBegin(comm, "darcy_", "Darcy flow", "breakout");
  PetscCall(PetscOptionsInt("-degree", "Polynomial degree of the pressure (1 or 2)", "", degree, &degree, nullptr));
  PetscCall(PetscOptionsReal("-mu", "Fluid viscosity [Pa s]", "", o.mu, &o.mu, nullptr));
  PetscCall(PetscOptionsReal("-P_w", "Pore pressure on the well wall (label 'well') [Pa]", "", o.P_w, &o.P_w, nullptr));
  PetscCall(PetscOptionsReal("-P_o", "Pore pressure on the outer boundary (label 'outer') [Pa]", "", o.P_o, &o.P_o,
                             nullptr));
  PetscCall(PetscOptionsString("-flux_label", "Label with a prescribed inflow flux (natural condition)", "", label,
                               label, sizeof label, &fluxSet));
  PetscCall(PetscOptionsReal("-flux", "Inflow flux per unit area on -darcy_flux_label [m/s]", "", o.flux, &o.flux,
                             nullptr));
  PetscCall(PetscOptionsEList("-assembly",
                              "Matrix assembly: p1 (breakout's kernel for P1 on straight cells), fem (PETSc's generic "
                              "PetscFE assembly), auto (p1 where it applies)",
                              "", assemblies, 3, assemblies[0], &assembly, nullptr));
  PetscOptionsEnd();
  o.assembly = assemblies[assembly];
  o.degree = static_cast<int>(degree);
  o.fluxLabel = fluxSet ? label : "";
  PetscCheck(o.degree == 1 || o.degree == 2, comm, PETSC_ERR_USER_INPUT, "-darcy_degree must be 1 or 2, got %d",
             o.degree);
  PetscCheck(o.mu > 0 && std::isfinite(o.mu), comm, PETSC_ERR_USER_INPUT, "-darcy_mu must be > 0, got %g", o.mu);
  PetscCheck(std::isfinite(o.P_w) && std::isfinite(o.P_o), comm, PETSC_ERR_USER_INPUT,
             "-darcy_P_w (%g) and -darcy_P_o (%g) must be finite", o.P_w, o.P_o);
  PetscCheck(std::isfinite(o.flux), comm, PETSC_ERR_USER_INPUT, "-darcy_flux must be finite, got %g", o.flux);
  PetscFunctionReturn(0);
}

namespace {

PetscErrorCode ConstantValue(PetscInt, PetscReal, const PetscReal[], PetscInt, PetscScalar* u, void* ctx) {
  u[0] = *static_cast<const double*>(ctx);
  return 0;
}

// Reference coordinates of a point in a cell: Newton on x(xi) = x with the cell's geometry
// (one step for straight cells). PETSc's DMPlexCoordinatesToReference searches the cell-type
// label on every call, which made a profile on a large mesh quadratic.
PetscErrorCode ReferenceCoordinates(DM dm, PetscInt cell, const PetscReal x[2], PetscReal xi[2]) {
  PetscQuadrature q;
  PetscReal *point, *weight;
  PetscFunctionBeginUser;
  PetscCall(PetscMalloc1(2, &point));
  PetscCall(PetscMalloc1(1, &weight));
  point[0] = point[1] = -1.0 / 3.0;
  weight[0] = 2.0;
  PetscCall(PetscQuadratureCreate(PETSC_COMM_SELF, &q));
  PetscCall(PetscQuadratureSetData(q, 2, 1, 1, point, weight));
  xi[0] = xi[1] = -1.0 / 3.0;
  for (int it = 0; it < 20; ++it) {
    PetscReal v[2], J[4], invJ[4], detJ;
    PetscCall(DMPlexComputeCellGeometryFEM(dm, cell, q, v, J, invJ, &detJ));
    const PetscReal r[2] = {x[0] - v[0], x[1] - v[1]};
    const PetscReal d0 = invJ[0] * r[0] + invJ[1] * r[1], d1 = invJ[2] * r[0] + invJ[3] * r[1];
    xi[0] += d0;
    xi[1] += d1;
    point[0] = xi[0], point[1] = xi[1];  // the quadrature owns `point`: move it to the new guess
    if (std::fabs(d0) + std::fabs(d1) < 1e-14) break;
  }
  PetscCall(PetscQuadratureDestroy(&q));
  PetscFunctionReturn(0);
}

}  // namespace

DarcySolver::~DarcySolver() {
  if (!MpiFinalized()) destroy();
}

PetscErrorCode DarcySolver::destroy() {
  PetscFunctionBeginUser;
  PetscCall(SNESDestroy(&snes_));
  PetscCall(MatDestroy(&matrix_));
  PetscCall(VecDestroy(&solution_));
  PetscCall(VecDestroy(&aux_));
  PetscCall(PetscFEDestroy(&fe_));
  PetscCall(DMDestroy(&dmAux_));
  PetscCall(DMDestroy(&dmFree_));
  PetscCall(DMDestroy(&dm_));
  grad_.clear(), area_.clear(), localDof_.clear(), cooValues_.clear();
  dirichletOffset_.clear(), dirichletValue_.clear();
  p1_ = false;
  PetscFunctionReturn(0);
}

PetscErrorCode DarcySolver::rebuild() {
  PetscFunctionBeginUser;
  PetscCheck(mesh_, PETSC_COMM_SELF, PETSC_ERR_ORDER, "DarcySolver::rebuild before setup");
  PermeabilityField k;
  k.tensor = tensor_;
  // The last pressure is the new solve's first guess (P1: one value per vertex), so an iterative
  // solver starts near the answer instead of from the uniform (P_w + P_o)/2.
  std::vector<double> last;
  if (solution_ && opts_.degree == 1) PetscCall(vertexPressure(last));
  PetscCall(destroy());
  PetscCall(setup(*mesh_, opts_, k));
  if (!last.empty()) {
    PetscInt vStart, vEnd, rStart;
    PetscSection gs;
    PetscScalar* a;
    PetscCall(DMPlexGetDepthStratum(dm_, 0, &vStart, &vEnd));
    PetscCall(DMGetGlobalSection(dm_, &gs));
    PetscCall(VecGetOwnershipRange(solution_, &rStart, nullptr));
    PetscCall(VecGetArray(solution_, &a));
    for (PetscInt v = vStart; v < vEnd; ++v) {
      PetscInt dof, cdof, off;
      PetscCall(PetscSectionGetDof(gs, v, &dof));
      PetscCall(PetscSectionGetConstraintDof(gs, v, &cdof));
      if (dof - cdof <= 0) continue;  // another rank's, or a Dirichlet vertex (its value is the boundary's)
      PetscCall(PetscSectionGetOffset(gs, v, &off));
      a[off - rStart] = last[v - vStart];
    }
    PetscCall(VecRestoreArray(solution_, &a));
  }
  PetscFunctionReturn(0);
}

PetscInt DarcySolver::globalDofs() const {
  PetscInt n = 0;
  if (solution_) VecGetSize(solution_, &n);
  return n;
}

PetscErrorCode DarcySolver::setupProblem(DM dm, bool essential) {
  PetscDS ds;
  PetscFunctionBeginUser;
  PetscCall(DMGetDS(dm, &ds));
  PetscCall(PetscDSSetResidual(ds, 0, source_, flux_ ? flux_ : darcy::f1_p));
  PetscCall(PetscDSSetJacobian(ds, 0, 0, nullptr, nullptr, nullptr, fluxJacobian_ ? fluxJacobian_ : darcy::g3_pp));
  const PetscScalar constants[2] = {opts_.mu, opts_.flux};
  PetscCall(PetscDSSetConstants(ds, 2, const_cast<PetscScalar*>(constants)));
  if (essential) {
    const char* names[2] = {"well", "outer"};
    for (int i = 0; i < 2; ++i) {
      if (i == 0 && !opts_.fluxLabel.empty() && opts_.fluxLabel == "well") continue;
      if (i == 1 && !opts_.fluxLabel.empty() && opts_.fluxLabel == "outer") continue;
      DMLabel label;
      std::vector<PetscInt> values;
      PetscCall(DMGetLabel(dm, names[i], &label));
      PetscCall(LabelValuesAllRanks(dm, names[i], values));
      PointFunction fn = bcFunction_ ? bcFunction_ : ConstantValue;
      void* ctx = bcFunction_ ? bcContext_ : static_cast<void*>(&bcValues_[i]);
      PetscCall(DMAddBoundary(dm, DM_BC_ESSENTIAL, names[i], label, static_cast<PetscInt>(values.size()),
                              values.data(), 0, 0, nullptr, (void (*)(void))fn, nullptr, ctx, nullptr));
    }
  }
  if (!opts_.fluxLabel.empty()) {
    DMLabel label;
    std::vector<PetscInt> values;
    PetscInt bd;
    PetscWeakForm wf;
    PetscCall(DMGetLabel(dm, opts_.fluxLabel.c_str(), &label));
    PetscCall(LabelValuesAllRanks(dm, opts_.fluxLabel.c_str(), values));
    PetscCall(DMAddBoundary(dm, DM_BC_NATURAL, "inflow", label, static_cast<PetscInt>(values.size()), values.data(), 0,
                            0, nullptr, nullptr, nullptr, nullptr, &bd));
    PetscCall(PetscDSGetBoundary(ds, bd, &wf, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr,
                                 nullptr, nullptr, nullptr));
    for (PetscInt v : values)
      PetscCall(PetscWeakFormSetIndexBdResidual(wf, label, v, 0, 0, 0, darcy::f0_bd_inflow, 0, nullptr));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode DarcySolver::setup(const Mesh& mesh, const DarcyOptions& opts, const PermeabilityField& k) {
  MPI_Comm comm = PetscObjectComm((PetscObject)mesh.dm);
  PetscFunctionBeginUser;
  const double t0 = WallTime();
  mesh_ = &mesh;
  opts_ = opts;
  bcValues_[0] = opts.P_w;
  bcValues_[1] = opts.P_o;
  PetscCall(RequireLabel(mesh, "well", "the well pressure (-darcy_P_w)"));
  PetscCall(RequireLabel(mesh, "outer", "the outer pressure (-darcy_P_o)"));
  if (!opts.fluxLabel.empty()) PetscCall(RequireLabel(mesh, opts.fluxLabel, "-darcy_flux_label"));
  PetscCheck(opts.fluxLabel.empty() || mesh.geometryOrder == 1, comm, PETSC_ERR_USER_INPUT,
             "-darcy_flux_label %s needs straight cells: add -mesh_order 1 (a natural condition on curved cells is not "
             "supported yet)", opts.fluxLabel.c_str());

  // The pressure field. Quadrature of order 2 * degree: exact stiffness on straight P1/P2 cells
  // with a constant K; also used by the error norms.
  PetscCall(PetscFECreateLagrange(comm, 2, 1, PETSC_TRUE, opts.degree, 2 * opts.degree, &fe_));
  PetscCall(PetscObjectSetName((PetscObject)fe_, "p"));
  auto makeFieldDM = [&](DM& dm, bool essential) -> PetscErrorCode {
    PetscFunctionBeginUser;
    PetscCall(DMClone(mesh.dm, &dm));
    PetscCall(DMSetField(dm, 0, nullptr, (PetscObject)fe_));
    PetscCall(DMCreateDS(dm));
    PetscCall(setupProblem(dm, essential));
    PetscFunctionReturn(0);
  };
  PetscCall(makeFieldDM(dm_, true));
  PetscCall(makeFieldDM(dmFree_, false));

  // Permeability: 3 components (kxx, kyy, kxy), one value per cell.
  PetscFE feAux;
  PetscCall(DMClone(mesh.dm, &dmAux_));
  PetscCall(PetscFECreateLagrange(comm, 2, 3, PETSC_TRUE, 0, 2 * opts.degree, &feAux));
  PetscCall(PetscFECopyQuadrature(fe_, feAux));
  PetscCall(PetscObjectSetName((PetscObject)feAux, "permeability"));
  PetscCall(DMSetField(dmAux_, 0, nullptr, (PetscObject)feAux));
  PetscCall(PetscFEDestroy(&feAux));
  PetscCall(DMCreateDS(dmAux_));
  PetscCall(DMCreateLocalVector(dmAux_, &aux_));
  PetscCall(setPermeability(k));
  PetscCall(DMSetAuxiliaryVec(dm_, nullptr, 0, 0, aux_));
  PetscCall(DMSetAuxiliaryVec(dmFree_, nullptr, 0, 0, aux_));

  PetscCall(DMCreateGlobalVector(dm_, &solution_));
  PetscCall(PetscObjectSetName((PetscObject)solution_, "p"));
  PetscCall(VecSet(solution_, 0.5 * (opts.P_w + opts.P_o)));

  // Linear problem: one Newton step (KSPONLY). MUMPS LU unless the options say otherwise.
  PetscCall(CreateLinearSnes(dm_, "darcy_", &snes_));

  // Assembly: breakout's P1 kernel where it applies (P1, straight cells, the standard kernels,
  // no natural condition), PETSc's generic FE assembly otherwise.
  const bool p1Applies = opts.degree == 1 && mesh.geometryOrder == 1 && !flux_ && !source_ && opts.fluxLabel.empty();
  PetscCheck(opts.assembly != "p1" || p1Applies, comm, PETSC_ERR_USER_INPUT,
             "-darcy_assembly p1 needs -darcy_degree 1, straight cells (-mesh_order 1) and no -darcy_flux_label");
  p1_ = opts.assembly == "p1" || (opts.assembly == "auto" && p1Applies);
  if (p1_) PetscCall(setupP1());
  info_.setupSeconds = WallTime() - t0;
  PetscFunctionReturn(0);
}

PetscErrorCode DarcySolver::setPermeability(const PermeabilityField& k) {
  PetscInt cStart, cEnd;
  PetscSection s;
  PetscScalar* a;
  PetscFunctionBeginUser;
  PetscCall(DMPlexGetHeightStratum(dmAux_, 0, &cStart, &cEnd));
  PetscCheck(k.tensor.size() == static_cast<size_t>(3 * (cEnd - cStart)), PETSC_COMM_SELF, PETSC_ERR_ARG_SIZ,
             "permeability field has %zu entries for %" PetscInt_FMT " cells", k.tensor.size() / 3, cEnd - cStart);
  tensor_ = k.tensor;
  PetscCall(DMGetLocalSection(dmAux_, &s));
  PetscCall(VecGetArray(aux_, &a));
  for (PetscInt c = cStart; c < cEnd; ++c) {
    PetscInt off;
    PetscCall(PetscSectionGetOffset(s, c, &off));
    for (int i = 0; i < 3; ++i) a[off + i] = k.tensor[3 * (c - cStart) + i];
  }
  PetscCall(VecRestoreArray(aux_, &a));
  PetscFunctionReturn(0);
}

PetscErrorCode DarcySolver::solve() {
  KSP ksp;
  PC pc;
  PetscFunctionBeginUser;
  const double t0 = WallTime();
  PetscCall(SNESSolve(snes_, nullptr, solution_));
  info_.solveSeconds = WallTime() - t0;
  PetscCall(SNESGetKSP(snes_, &ksp));
  PetscCall(KSPGetIterationNumber(ksp, &info_.iterations));
  PetscCall(KSPGetConvergedReason(ksp, &info_.reason));
  KSPType kspType;
  PCType pcType;
  PetscCall(KSPGetType(ksp, &kspType));
  PetscCall(KSPGetPC(ksp, &pc));
  PetscCall(PCGetType(pc, &pcType));
  info_.kspType = kspType;
  info_.pcType = pcType;
  info_.factorPackage.clear();
  if (!std::strcmp(pcType, PCLU) || !std::strcmp(pcType, PCCHOLESKY)) {
    MatSolverType package = nullptr;
    PetscCall(PCFactorGetMatSolverType(pc, &package));
    if (package) info_.factorPackage = package;
  }
  PetscCheck(info_.reason > 0, PetscObjectComm((PetscObject)snes_), PETSC_ERR_NOT_CONVERGED,
             "the Darcy solve did not converge: %s after %" PetscInt_FMT
             " iterations (-darcy_ksp_type %s -darcy_pc_type %s); try -darcy_ksp_monitor",
             KSPConvergedReasons[info_.reason], info_.iterations, kspType, pcType);
  PetscFunctionReturn(0);
}

PetscErrorCode DarcySolver::setupP1() {
  MPI_Comm comm = PetscObjectComm((PetscObject)dm_);
  PetscInt cStart, cEnd, vStart, vEnd;
  PetscSection ls, gs;
  PetscFunctionBeginUser;
  const double t0 = WallTime();
  PetscCall(DMPlexGetHeightStratum(dm_, 0, &cStart, &cEnd));
  PetscCall(DMPlexGetDepthStratum(dm_, 0, &vStart, &vEnd));
  PetscCall(DMGetLocalSection(dm_, &ls));
  PetscCall(DMGetGlobalSection(dm_, &gs));
  const PetscInt nc = cEnd - cStart;
  grad_.resize(6 * nc);
  area_.resize(nc);
  localDof_.resize(3 * nc);
  std::vector<PetscInt> globalDof(3 * nc), rows(9 * nc), cols(9 * nc);
  for (PetscInt c = cStart; c < cEnd; ++c) {
    const PetscInt i = c - cStart;
    PetscInt vs[3];
    for (int a = 0; a < 3; ++a) vs[a] = mesh_->cellVertices[3 * i + a] + vStart;
    double x[3], y[3];
    for (int a = 0; a < 3; ++a) {
      x[a] = mesh_->vertexXY[2 * (vs[a] - vStart)];
      y[a] = mesh_->vertexXY[2 * (vs[a] - vStart) + 1];
      PetscInt off, dof, cdof, goff;
      PetscCall(PetscSectionGetOffset(ls, vs[a], &off));
      localDof_[3 * i + a] = off;
      PetscCall(PetscSectionGetDof(gs, vs[a], &dof));
      PetscCall(PetscSectionGetConstraintDof(gs, vs[a], &cdof));
      PetscCall(PetscSectionGetOffset(gs, vs[a], &goff));
      if (dof < 0) dof = -(dof + 1), goff = -(goff + 1);  // owned by another rank
      globalDof[3 * i + a] = dof - cdof > 0 ? goff : -1;  // -1: Dirichlet node, not an unknown
    }
    // Gradients of the barycentric coordinates: constant on a straight triangle.
    const double twiceArea = (x[1] - x[0]) * (y[2] - y[0]) - (x[2] - x[0]) * (y[1] - y[0]);
    double* g = &grad_[6 * i];
    g[0] = (y[1] - y[2]) / twiceArea, g[1] = (x[2] - x[1]) / twiceArea;
    g[2] = (y[2] - y[0]) / twiceArea, g[3] = (x[0] - x[2]) / twiceArea;
    g[4] = (y[0] - y[1]) / twiceArea, g[5] = (x[1] - x[0]) / twiceArea;
    area_[i] = 0.5 * std::fabs(twiceArea);
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) {
        rows[9 * i + 3 * a + b] = globalDof[3 * i + a];
        cols[9 * i + 3 * a + b] = globalDof[3 * i + b];
      }
  }
  cooValues_.assign(9 * nc, 0.0);
  {
    Vec xl;
    const PetscScalar* a;
    PetscCall(DMGetLocalVector(dm_, &xl));
    PetscCall(VecZeroEntries(xl));
    PetscCall(DMPlexInsertBoundaryValues(dm_, PETSC_TRUE, xl, 0.0, nullptr, nullptr, nullptr));
    PetscCall(VecGetArrayRead(xl, &a));
    for (PetscInt v = vStart; v < vEnd; ++v) {
      PetscInt cdof, off;
      PetscCall(PetscSectionGetConstraintDof(ls, v, &cdof));
      if (cdof <= 0) continue;
      PetscCall(PetscSectionGetOffset(ls, v, &off));
      dirichletOffset_.push_back(off);
      dirichletValue_.push_back(a[off]);
    }
    PetscCall(VecRestoreArrayRead(xl, &a));
    PetscCall(DMRestoreLocalVector(dm_, &xl));
  }
  PetscInt nLocal, nGlobal;
  PetscCall(VecGetLocalSize(solution_, &nLocal));
  PetscCall(VecGetSize(solution_, &nGlobal));
  PetscCall(MatCreate(comm, &matrix_));
  PetscCall(MatSetSizes(matrix_, nLocal, nLocal, nGlobal, nGlobal));
  PetscCall(MatSetType(matrix_, MATAIJ));
  PetscCall(MatSetOptionsPrefix(matrix_, "darcy_"));
  PetscCall(MatSetFromOptions(matrix_));
  PetscCall(MatSetPreallocationCOO(matrix_, 9 * nc, rows.data(), cols.data()));
  PetscCall(MatSetOption(matrix_, MAT_SPD, PETSC_TRUE));
  PetscCall(SNESSetFunction(snes_, nullptr, ResidualP1, this));
  PetscCall(SNESSetJacobian(snes_, matrix_, matrix_, JacobianP1, this));
  matrixSeconds_ = WallTime() - t0;
  PetscFunctionReturn(0);
}

// Element residual r_e = K_e p_e with K_e,ab = |T| grad(l_a) . K grad(l_b) / mu (P1, eq. of
// physics/darcy/kernels.hpp integrated exactly), added into a local vector of any layout that
// shares dm_'s local section (dm_ or dmFree_).
PetscErrorCode DarcySolver::residualP1Local(Vec localSolution, Vec localResidual) const {
  const PetscScalar* p;
  PetscScalar* f;
  PetscFunctionBeginUser;
  PetscCall(VecGetArrayRead(localSolution, &p));
  PetscCall(VecGetArray(localResidual, &f));
  const double inv_mu = 1.0 / opts_.mu;
  const size_t nc = area_.size();
  for (size_t c = 0; c < nc; ++c) {
    const double* g = &grad_[6 * c];
    const double* K = &tensor_[3 * c];
    const PetscInt* dof = &localDof_[3 * c];
    // flux = K grad p / mu, grad p = sum_b p_b grad(l_b)
    const double gx = p[dof[0]] * g[0] + p[dof[1]] * g[2] + p[dof[2]] * g[4];
    const double gy = p[dof[0]] * g[1] + p[dof[1]] * g[3] + p[dof[2]] * g[5];
    const double qx = (K[0] * gx + K[2] * gy) * inv_mu * area_[c], qy = (K[2] * gx + K[1] * gy) * inv_mu * area_[c];
    for (int a = 0; a < 3; ++a) f[dof[a]] += qx * g[2 * a] + qy * g[2 * a + 1];
  }
  PetscCall(VecRestoreArray(localResidual, &f));
  PetscCall(VecRestoreArrayRead(localSolution, &p));
  PetscFunctionReturn(0);
}

PetscErrorCode DarcySolver::ResidualP1(SNES, Vec x, Vec f, void* ctx) {
  auto* self = static_cast<DarcySolver*>(ctx);
  Vec xl, fl;
  PetscFunctionBeginUser;
  PetscCall(DMGetLocalVector(self->dm_, &xl));
  PetscCall(DMGlobalToLocal(self->dm_, x, INSERT_VALUES, xl));
  PetscScalar* a;
  PetscCall(VecGetArray(xl, &a));
  for (size_t i = 0; i < self->dirichletOffset_.size(); ++i) a[self->dirichletOffset_[i]] = self->dirichletValue_[i];
  PetscCall(VecRestoreArray(xl, &a));
  PetscCall(DMGetLocalVector(self->dm_, &fl));
  PetscCall(VecZeroEntries(fl));
  PetscCall(self->residualP1Local(xl, fl));
  PetscCall(VecZeroEntries(f));
  PetscCall(DMLocalToGlobal(self->dm_, fl, ADD_VALUES, f));  // drops the Dirichlet rows
  PetscCall(DMRestoreLocalVector(self->dm_, &fl));
  PetscCall(DMRestoreLocalVector(self->dm_, &xl));
  PetscFunctionReturn(0);
}

PetscErrorCode DarcySolver::JacobianP1(SNES, Vec, Mat, Mat P, void* ctx) {
  auto* self = static_cast<DarcySolver*>(ctx);
  PetscFunctionBeginUser;
  const double inv_mu = 1.0 / self->opts_.mu;
  const size_t nc = self->area_.size();
  PetscScalar* v = self->cooValues_.data();
  PetscCall(PetscLogEventBegin(Events().darcyAssemble, 0, 0, 0, 0));
  for (size_t c = 0; c < nc; ++c) {
    const double* g = &self->grad_[6 * c];
    const double* K = &self->tensor_[3 * c];
    const double s = self->area_[c] * inv_mu;
    for (int a = 0; a < 3; ++a) {
      const double kx = (K[0] * g[2 * a] + K[2] * g[2 * a + 1]) * s, ky = (K[2] * g[2 * a] + K[1] * g[2 * a + 1]) * s;
      for (int b = 0; b < 3; ++b) v[9 * c + 3 * a + b] = kx * g[2 * b] + ky * g[2 * b + 1];
    }
  }
  PetscCall(MatSetValuesCOO(P, v, INSERT_VALUES));
  PetscCall(PetscLogEventEnd(Events().darcyAssemble, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

PetscErrorCode DarcySolver::labelSum(DM dm, Vec globalResidual, const char* name, double& sum) {
  DMLabel label;
  PetscSection s;
  Vec maskLocal, mask;
  PetscFunctionBeginUser;
  sum = 0;
  PetscCall(DMGetLabel(dm, name, &label));
  if (!label) PetscFunctionReturn(0);
  PetscCall(DMGetLocalSection(dm, &s));
  PetscCall(DMGetLocalVector(dm, &maskLocal));
  PetscCall(VecZeroEntries(maskLocal));
  PetscScalar* m;
  PetscCall(VecGetArray(maskLocal, &m));
  IS values;
  PetscInt nv;
  const PetscInt* v;
  PetscCall(DMLabelGetValueIS(label, &values));
  PetscCall(ISGetLocalSize(values, &nv));
  PetscCall(ISGetIndices(values, &v));
  for (PetscInt i = 0; i < nv; ++i) {
    IS points;
    PetscInt np;
    const PetscInt* pts;
    PetscCall(DMLabelGetStratumIS(label, v[i], &points));
    if (!points) continue;
    PetscCall(ISGetLocalSize(points, &np));
    PetscCall(ISGetIndices(points, &pts));
    for (PetscInt j = 0; j < np; ++j) {
      PetscInt dof, off;
      PetscCall(PetscSectionGetDof(s, pts[j], &dof));
      PetscCall(PetscSectionGetOffset(s, pts[j], &off));
      for (PetscInt d = 0; d < dof; ++d) m[off + d] = 1.0;
    }
    PetscCall(ISRestoreIndices(points, &pts));
    PetscCall(ISDestroy(&points));
  }
  PetscCall(ISRestoreIndices(values, &v));
  PetscCall(ISDestroy(&values));
  PetscCall(VecRestoreArray(maskLocal, &m));
  PetscCall(DMGetGlobalVector(dm, &mask));
  PetscCall(VecZeroEntries(mask));
  PetscCall(DMLocalToGlobal(dm, maskLocal, INSERT_VALUES, mask));
  PetscScalar dot;
  PetscCall(VecDot(globalResidual, mask, &dot));

  sum = PetscRealPart(dot);
  PetscCall(DMRestoreGlobalVector(dm, &mask));
  PetscCall(DMRestoreLocalVector(dm, &maskLocal));
  PetscFunctionReturn(0);
}

// Consistent (residual-based) fluxes: the residual of the problem without Dirichlet conditions,
// evaluated at the solution, is zero at free nodes; at a Dirichlet node it is the flux through
// its share of the boundary. Summed over a label this is the flow rate through it, which
// converges faster than the gradient of p and balances exactly (up to the solver tolerance).
PetscErrorCode DarcySolver::computeFluxes(DarcyFluxes& f) {
  Vec loc, Floc, F;
  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(Events().darcyFluxes, 0, 0, 0, 0));
  PetscCall(DMGetLocalVector(dm_, &loc));
  PetscCall(DMGlobalToLocal(dm_, solution_, INSERT_VALUES, loc));
  PetscCall(DMPlexInsertBoundaryValues(dm_, PETSC_TRUE, loc, 0.0, nullptr, nullptr, nullptr));
  PetscCall(DMGetLocalVector(dmFree_, &Floc));
  PetscCall(VecZeroEntries(Floc));
  if (p1_) PetscCall(residualP1Local(loc, Floc));
  else PetscCall(DMPlexSNESComputeResidualFEM(dmFree_, loc, Floc, nullptr));
  PetscCall(DMGetGlobalVector(dmFree_, &F));
  PetscCall(VecZeroEntries(F));
  PetscCall(DMLocalToGlobal(dmFree_, Floc, ADD_VALUES, F));
  double well = 0, outer = 0;
  PetscCall(labelSum(dmFree_, F, "well", well));
  PetscCall(labelSum(dmFree_, F, "outer", outer));
  // F_i = int K grad p/mu . grad phi_i - int_G q phi_i. Summed over a Dirichlet label this is
  // int_G (K grad p/mu).n = -int_G v.n with n the outward normal of the rock.
  f.intoWell = opts_.fluxLabel == "well" ? 0.0 : -well;
  f.inOuter = opts_.fluxLabel == "outer" ? 0.0 : outer;
  f.inNeumann = 0;
  if (!opts_.fluxLabel.empty()) {
    // The prescribed inflow q |G|, with |G| the length of the label's (straight) edges.
    DMLabel label;
    PetscInt eStart, eEnd, vStart, vEnd;
    PetscCall(DMGetLabel(dm_, opts_.fluxLabel.c_str(), &label));
    PetscCall(DMPlexGetDepthStratum(dm_, 1, &eStart, &eEnd));
    PetscCall(DMPlexGetDepthStratum(dm_, 0, &vStart, &vEnd));
    PetscSF sf;
    const PetscInt* ghosts = nullptr;
    PetscInt nghost = 0;
    PetscCall(DMGetPointSF(dm_, &sf));
    PetscCall(PetscSFGetGraph(sf, nullptr, &nghost, &ghosts, nullptr));
    std::vector<char> isGhost(eEnd, 0);
    for (PetscInt i = 0; i < nghost && ghosts; ++i)
      if (ghosts[i] >= eStart && ghosts[i] < eEnd) isGhost[ghosts[i]] = 1;
    double length = 0;
    for (PetscInt e = eStart; e < eEnd; ++e) {
      PetscInt value;
      PetscCall(DMLabelGetValue(label, e, &value));
      if (value < 0 || isGhost[e]) continue;
      const PetscInt* cone;
      PetscCall(DMPlexGetCone(dm_, e, &cone));
      const double* a = &mesh_->vertexXY[2 * (cone[0] - vStart)];
      const double* b = &mesh_->vertexXY[2 * (cone[1] - vStart)];
      length += std::hypot(b[0] - a[0], b[1] - a[1]);
    }
    double total = 0;
    PetscCallMPI(MPI_Allreduce(&length, &total, 1, MPI_DOUBLE, MPI_SUM, PetscObjectComm((PetscObject)dm_)));
    f.inNeumann = opts_.flux * total;
  }
  // What flows out through the well minus what flows in elsewhere: the residual summed over the
  // free nodes, zero up to the solver tolerance (the sum over all nodes is -q|G| identically).
  f.net = f.intoWell - f.inOuter - f.inNeumann;
  const double inflow = std::max({std::fabs(f.intoWell), std::fabs(f.inOuter), std::fabs(f.inNeumann), 1e-300});
  f.massBalance = std::fabs(f.net) / inflow;
  PetscCall(DMRestoreGlobalVector(dmFree_, &F));
  PetscCall(DMRestoreLocalVector(dmFree_, &Floc));
  PetscCall(DMRestoreLocalVector(dm_, &loc));
  PetscCall(PetscLogEventEnd(Events().darcyFluxes, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

PetscErrorCode DarcySolver::cellVelocity(std::vector<double>& v) {
  PetscInt cStart, cEnd;
  Vec loc;
  PetscQuadrature centroid;
  PetscTabulation T;
  PetscFunctionBeginUser;
  PetscCall(DMPlexGetHeightStratum(dm_, 0, &cStart, &cEnd));
  v.assign(2 * (cEnd - cStart), 0.0);
  PetscCall(DMGetLocalVector(dm_, &loc));
  PetscCall(DMGlobalToLocal(dm_, solution_, INSERT_VALUES, loc));
  PetscCall(DMPlexInsertBoundaryValues(dm_, PETSC_TRUE, loc, 0.0, nullptr, nullptr, nullptr));
  // One point at the reference centroid: basis gradients there, and the geometry there.
  const PetscReal xi[2] = {-1.0 / 3.0, -1.0 / 3.0}, w[1] = {2.0};
  PetscReal* points;
  PetscReal* weights;
  PetscCall(PetscMalloc1(2, &points));
  PetscCall(PetscMalloc1(1, &weights));
  points[0] = xi[0], points[1] = xi[1], weights[0] = w[0];
  PetscCall(PetscQuadratureCreate(PETSC_COMM_SELF, &centroid));
  PetscCall(PetscQuadratureSetData(centroid, 2, 1, 1, points, weights));
  PetscCall(PetscFECreateTabulation(fe_, 1, 1, xi, 1, &T));
  PetscInt nb;
  PetscCall(PetscFEGetDimension(fe_, &nb));
  for (PetscInt c = cStart; c < cEnd; ++c) {
    PetscReal v0[2], J[4], invJ[4], detJ;
    PetscScalar* vals = nullptr;
    PetscInt n;
    PetscCall(DMPlexComputeCellGeometryFEM(dm_, c, centroid, v0, J, invJ, &detJ));
    PetscCall(DMPlexVecGetClosure(dm_, nullptr, loc, c, &n, &vals));
    PetscReal gref[2] = {0, 0};
    for (PetscInt i = 0; i < nb; ++i)
      for (int d = 0; d < 2; ++d) gref[d] += PetscRealPart(vals[i]) * T->T[1][i * 2 + d];
    PetscCall(DMPlexVecRestoreClosure(dm_, nullptr, loc, c, &n, &vals));
    const PetscReal g[2] = {invJ[0] * gref[0] + invJ[2] * gref[1], invJ[1] * gref[0] + invJ[3] * gref[1]};
    darcy::Velocity(&tensor_[3 * (c - cStart)], opts_.mu, g, &v[2 * (c - cStart)]);
  }
  PetscCall(PetscTabulationDestroy(&T));
  PetscCall(PetscQuadratureDestroy(&centroid));
  PetscCall(DMRestoreLocalVector(dm_, &loc));
  PetscFunctionReturn(0);
}

PetscErrorCode DarcySolver::vertexPressure(std::vector<double>& p) {
  PetscInt vStart, vEnd;
  PetscSection s;
  Vec loc;
  const PetscScalar* a;
  PetscFunctionBeginUser;
  PetscCall(DMPlexGetDepthStratum(dm_, 0, &vStart, &vEnd));
  PetscCall(DMGetLocalSection(dm_, &s));
  PetscCall(DMGetLocalVector(dm_, &loc));
  PetscCall(DMGlobalToLocal(dm_, solution_, INSERT_VALUES, loc));
  if (p1_) {  // the Dirichlet values cached by setupP1: DMPlexInsertBoundaryValues cost as much as a solve
    PetscScalar* w;
    PetscCall(VecGetArray(loc, &w));
    for (size_t i = 0; i < dirichletOffset_.size(); ++i) w[dirichletOffset_[i]] = dirichletValue_[i];
    PetscCall(VecRestoreArray(loc, &w));
  } else {
    PetscCall(DMPlexInsertBoundaryValues(dm_, PETSC_TRUE, loc, 0.0, nullptr, nullptr, nullptr));
  }
  PetscCall(VecGetArrayRead(loc, &a));
  p.resize(vEnd - vStart);
  for (PetscInt v = vStart; v < vEnd; ++v) {
    PetscInt off;
    PetscCall(PetscSectionGetOffset(s, v, &off));
    p[v - vStart] = PetscRealPart(a[off]);
  }
  PetscCall(VecRestoreArrayRead(loc, &a));
  PetscCall(DMRestoreLocalVector(dm_, &loc));
  PetscFunctionReturn(0);
}

PetscErrorCode DarcySolver::evaluate(const std::vector<double>& xy, const std::vector<PetscInt>& cells,
                                     std::vector<double>& p) {
  Vec loc;
  PetscFunctionBeginUser;
  PetscCall(DMGetLocalVector(dm_, &loc));
  PetscCall(DMGlobalToLocal(dm_, solution_, INSERT_VALUES, loc));
  PetscCall(DMPlexInsertBoundaryValues(dm_, PETSC_TRUE, loc, 0.0, nullptr, nullptr, nullptr));
  p.assign(cells.size(), 0.0);
  PetscInt nb;
  PetscCall(PetscFEGetDimension(fe_, &nb));
  for (size_t i = 0; i < cells.size(); ++i) {
    if (cells[i] < 0) continue;
    PetscReal xi[2];
    PetscTabulation T;
    PetscCall(ReferenceCoordinates(dm_, cells[i], &xy[2 * i], xi));
    PetscCall(PetscFECreateTabulation(fe_, 1, 1, xi, 0, &T));
    PetscScalar* vals = nullptr;
    PetscInt n;
    PetscCall(DMPlexVecGetClosure(dm_, nullptr, loc, cells[i], &n, &vals));
    double value = 0;
    for (PetscInt b = 0; b < nb; ++b) value += PetscRealPart(vals[b]) * T->T[0][b];
    PetscCall(DMPlexVecRestoreClosure(dm_, nullptr, loc, cells[i], &n, &vals));
    PetscCall(PetscTabulationDestroy(&T));
    p[i] = value;
  }
  PetscCall(DMRestoreLocalVector(dm_, &loc));
  PetscFunctionReturn(0);
}

PetscErrorCode DarcySolver::l2Error(PointFunction exact, void* ctx, double& relError, double& normExact) {
  return RelativeL2Error(dm_, dmFree_, exact, ctx, solution_, relError, normExact);
}

}  // namespace breakout
