// Steady Darcy flow on the DMPlex with PetscFE (P1 default, P2 by option), a per-cell
// permeability tensor as auxiliary field, Dirichlet pressures on the 'well' and 'outer' labels,
// an optional inflow flux on a label, and SNES/KSP chosen by options (MUMPS LU by default).
#pragma once
#include <petscdmplex.h>
#include <petscds.h>
#include <petscsnes.h>

#include <string>
#include <vector>

#include "breakout/mesh.hpp"
#include "physics/darcy/permeability.hpp"

namespace breakout {

struct DarcyOptions {
  int degree = 1;           // -darcy_degree
  double mu = 1e-3;         // -darcy_mu [Pa s]
  double P_w = 0.0;         // -darcy_P_w [Pa], on 'well'
  double P_o = 1e6;         // -darcy_P_o [Pa], on 'outer'
  std::string fluxLabel;    // -darcy_flux_label: natural condition instead of / besides Dirichlet
  double flux = 0.0;        // -darcy_flux [m/s], inflow per unit area on fluxLabel
  std::string assembly = "auto";  // -darcy_assembly: auto | p1 | fem
};
PetscErrorCode DarcyOptionsFromOptions(MPI_Comm comm, DarcyOptions& opts);

// Signature of PETSc's pointwise boundary/exact functions.
using PointFunction = PetscErrorCode (*)(PetscInt dim, PetscReal t, const PetscReal x[], PetscInt Nc,
                                         PetscScalar* u, void* ctx);
using ResidualKernel = PetscPointFunc;  // f0(dim, Nf, NfAux, uOff, uOff_x, u, u_t, u_x, aOff, ..., x, ..., f0)

struct DarcyFluxes {
  double intoWell = 0;    // flow rate out of the rock into the well, per unit thickness [m^2/s]
  double inOuter = 0;     // flow rate in through 'outer' [m^2/s]
  double inNeumann = 0;   // prescribed inflow on -darcy_flux_label [m^2/s]
  double net = 0;         // intoWell - inOuter - inNeumann (zero up to the solver tolerance)
  double massBalance = 0; // |net| / largest of the three
};

struct DarcySolveInfo {
  PetscInt iterations = 0;
  KSPConvergedReason reason = KSP_CONVERGED_ITERATING;
  std::string kspType, pcType, factorPackage;
  double setupSeconds = 0, solveSeconds = 0;
};

class DarcySolver {
 public:
  DarcySolver() = default;
  DarcySolver(const DarcySolver&) = delete;
  DarcySolver& operator=(const DarcySolver&) = delete;
  ~DarcySolver();

  // Verification hooks, set before setup(): Dirichlet data as a function of x on both labels
  // (default: the constants P_w and P_o), and a volume source kernel f0 (default: none).
  void setDirichletFunction(PointFunction fn, void* ctx) { bcFunction_ = fn, bcContext_ = ctx; }
  void setSourceKernel(ResidualKernel f0) { source_ = f0; }
  // Replace the flux kernels (f1 and its Jacobian g3), e.g. by ones that evaluate a smooth k(x)
  // at the quadrature points instead of the per-cell auxiliary field (verification of P2).
  void setFluxKernels(PetscPointFunc f1, PetscPointJac g3) { flux_ = f1, fluxJacobian_ = g3; }

  PetscErrorCode setup(const Mesh& mesh, const DarcyOptions& opts, const PermeabilityField& k);
  // Replace the permeability (same mesh): the matrix structure and the solver are kept.
  PetscErrorCode setPermeability(const PermeabilityField& k);
  PetscErrorCode solve();
  // Rebuild everything on the same mesh, options and permeability after the Dirichlet labels
  // changed ('well' grew with the cavity): a new section, matrix and factorization. P1: the last
  // pressure is the next solve's first guess.
  PetscErrorCode rebuild();
  const std::vector<double>& permeabilityTensor() const { return tensor_; }

  PetscErrorCode computeFluxes(DarcyFluxes& fluxes);
  // Darcy velocity at the centroid of each local cell (2 per cell; exact per cell for P1).
  PetscErrorCode cellVelocity(std::vector<double>& v);
  // p at the local vertices (index v - vStart): the nodal values, for P1 and P2.
  PetscErrorCode vertexPressure(std::vector<double>& p);
  // p at points inside local cells: cells[i] a local cell containing point i (or -1 to skip).
  PetscErrorCode evaluate(const std::vector<double>& xy, const std::vector<PetscInt>& cells, std::vector<double>& p);
  // Relative L2 error against an exact solution, and the L2 norm of the exact solution.
  PetscErrorCode l2Error(PointFunction exact, void* ctx, double& relError, double& normExact);

  DM dm() const { return dm_; }
  Vec solution() const { return solution_; }
  SNES snes() const { return snes_; }
  const DarcySolveInfo& info() const { return info_; }
  PetscInt globalDofs() const;

 private:
  PetscErrorCode setupProblem(DM dm, bool essential);
  PetscErrorCode setupP1();
  PetscErrorCode residualP1Local(Vec localSolution, Vec localResidual) const;
  static PetscErrorCode ResidualP1(SNES, Vec x, Vec f, void* ctx);
  static PetscErrorCode JacobianP1(SNES, Vec x, Mat J, Mat P, void* ctx);
  PetscErrorCode localSolution(Vec& loc) const;  // caller returns it with DMRestoreLocalVector
  PetscErrorCode labelSum(DM dm, Vec globalResidual, const char* label, double& sum);
  PetscErrorCode destroy();

  const Mesh* mesh_ = nullptr;
  DarcyOptions opts_;
  DM dm_ = nullptr, dmFree_ = nullptr, dmAux_ = nullptr;  // dmFree_: same field, no essential BCs
  Vec solution_ = nullptr, aux_ = nullptr;
  SNES snes_ = nullptr;
  PetscFE fe_ = nullptr;
  PointFunction bcFunction_ = nullptr;
  void* bcContext_ = nullptr;
  ResidualKernel source_ = nullptr;
  PetscPointFunc flux_ = nullptr;
  PetscPointJac fluxJacobian_ = nullptr;
  double bcValues_[2] = {0, 0};
  DarcySolveInfo info_;
  std::vector<double> tensor_;  // local copy of the permeability tensor (3 per local cell)

  // P1 fast path (straight cells): per-cell geometry and dof maps built once, the matrix
  // preallocated once in COO form and refilled by MatSetValuesCOO at each assembly.
  bool p1_ = false;
  std::vector<double> grad_, area_;     // barycentric gradients (6 per cell), areas
  std::vector<PetscInt> localDof_;      // 3 per cell: offsets in the local vector
  std::vector<PetscScalar> cooValues_;  // 9 per cell
  // Dirichlet values at their local offsets, inserted by hand at each residual: PETSc's
  // DMPlexInsertBoundaryValues re-projects the boundary functions every call (~1 us per cell).
  std::vector<PetscInt> dirichletOffset_;
  std::vector<PetscScalar> dirichletValue_;
  Mat matrix_ = nullptr;
 public:
  bool usesP1Assembly() const { return p1_; }
  double matrixCreationSeconds() const { return matrixSeconds_; }
 private:
  double matrixSeconds_ = 0;
};

}  // namespace breakout
