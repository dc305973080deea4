// Static plane-strain elasticity with PetscFE and SNES on the DMPlex (the FE path of the
// mechanics, `-mech fe` once the driver has it): P1 or P2 displacement, boundary pressures on
// 'well' and 'outer' under the chosen traction convention, rollers on symmetry labels, the
// analytic Thiem seepage force. The cross-check of the FDEM and the fast path to equilibrium.
#pragma once
#include <petscdmplex.h>
#include <petscsnes.h>

#include <string>
#include <utility>
#include <vector>

#include "breakout/mesh.hpp"
#include "physics/analytic/elasticity.hpp"

namespace breakout {

struct ElasticityProblem {
  analytic::Elastic material;
  double alpha = 1.0;                 // Biot coefficient
  analytic::Thiem flow;               // pore pressure (R_w, R_o, P_w, P_o); P_o = P_w = 0: dry
  double wellPressure = 0.0;          // mechanical pressure on 'well' [Pa]
  double confinement = 0.0;           // pressure on 'outer' [Pa]
  analytic::TractionConvention convention = analytic::TractionConvention::Effective;
  std::vector<std::pair<std::string, int>> rollers;  // label, fixed displacement component
  // What acts on 'outer': the confinement pressure, the exact Kirsch traction (a finite plate
  // that reproduces the infinite one), or far-field stresses S_x, S_y as side tractions.
  enum class OuterLoad { Pressure, KirschExact, FarField } outerLoad = OuterLoad::Pressure;
  double S_x = 0, S_y = 0;  // far-field stresses, tension-positive [Pa]
};

class StaticElasticity {
 public:
  StaticElasticity() = default;
  StaticElasticity(const StaticElasticity&) = delete;
  StaticElasticity& operator=(const StaticElasticity&) = delete;
  ~StaticElasticity();

  PetscErrorCode setup(const Mesh& mesh, int degree, const ElasticityProblem& problem);
  PetscErrorCode solve();
  // Relative L2 errors against the poroelastic-cylinder solution of the same problem: the
  // displacement, and (straight P1 cells) the hoop effective stress s'_tt.
  PetscErrorCode errors(const analytic::PoroCylinder& exact, double& uError, double& hoopError);
  PetscErrorCode errors(const analytic::Kirsch& exact, double& uError, double& hoopError);
  PetscInt globalDofs() const;

 private:
  using DisplacementFn = PetscErrorCode (*)(PetscInt, PetscReal, const PetscReal[], PetscInt, PetscScalar*, void*);
  using HoopFn = double (*)(double x, double y, const void* ctx);
  PetscErrorCode computeErrors(DisplacementFn u, HoopFn hoop, const void* ctx, double& uError, double& hoopError);
  const Mesh* mesh_ = nullptr;
  int degree_ = 1;
  ElasticityProblem problem_;
  DM dm_ = nullptr, dmFree_ = nullptr;
  PetscFE fe_ = nullptr;
  Vec solution_ = nullptr;
  SNES snes_ = nullptr;
};

}  // namespace breakout
