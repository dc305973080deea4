// Static plane-strain elasticity with PetscFE and SNES on the DMPlex (the FE path of the
// mechanics, `-mech fe` once the driver has it): P1 or P2 displacement, boundary pressures on
// 'well' and 'outer' under the chosen traction convention, rollers on symmetry labels, the
// analytic Thiem seepage force or that of a Darcy pressure (auxiliary field). The cross-check of the FDEM and the fast path to equilibrium.
#pragma once
#include <petscdmplex.h>
#include <petscsnes.h>

#include <array>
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
  double rho = 2580;        // density [kg/m^3] (FDEM)
  // Pore pressure from a Darcy solve: one value per local DMPlex vertex (P1), replacing the
  // analytic Thiem field in the body force and the stresses when not empty. The boundary
  // pressures P_w and P_o (in `flow`) still set the traction convention's pressures.
  std::vector<double> vertexPressure;
  // Kinematic loads (FDEM): components of the nodes on a label driven at a velocity [m/s], and
  // points fixed in both components (the mesh node nearest to each).
  struct Velocity {
    std::string label;
    int component;
    double value;
  };
  std::vector<Velocity> velocities;
  std::vector<std::array<double, 2>> fixedPoints;
  // The labels the loads and constraints act on.
  std::vector<std::string> labels() const;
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
  // Displacement (u_x, u_y) at every local vertex (the vertex dofs of P1 and P2).
  PetscErrorCode vertexDisplacement(std::vector<double>& u) const;

 private:
  using DisplacementFn = PetscErrorCode (*)(PetscInt, PetscReal, const PetscReal[], PetscInt, PetscScalar*, void*);
  using HoopFn = double (*)(double x, double y, const void* ctx);
  PetscErrorCode computeErrors(DisplacementFn u, HoopFn hoop, const void* ctx, double& uError, double& hoopError);
  PetscErrorCode attachPressure(const Mesh& mesh, const std::vector<double>& vertexPressure);
  const Mesh* mesh_ = nullptr;
  int degree_ = 1;
  ElasticityProblem problem_;
  DM dm_ = nullptr, dmFree_ = nullptr;
  PetscFE fe_ = nullptr;
  Vec solution_ = nullptr;
  SNES snes_ = nullptr;
  DM dmAux_ = nullptr;       // the Darcy pressure (P1) as PETSc's auxiliary field
  PetscFE feAux_ = nullptr;
  Vec pressure_ = nullptr;
};

}  // namespace breakout
