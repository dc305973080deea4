// Loads and constraints of the FDEM system, from the same problem description as the static FE
// path (physics/elasticity/static_fe.hpp), so both solve the same boundary-value problem:
//  * boundary tractions, integrated with 2-point Gauss on each boundary segment (consistent nodal
//    forces, in the reference configuration): the pressures on 'well' and 'outer' under the
//    traction convention, or on 'outer' the exact Kirsch traction or the far-field sigma . n;
//  * the seepage force f_p = -alpha grad p per element (docs/design.md "Governing equations",
//    the corrected eq. 1.3.1.10): its integral over the element, -alpha \oint p n ds with the
//    analytic Thiem pressure (exact) or -alpha A grad p_h with the Darcy P1 pressure, shared
//    equally by the three nodes;
//  * rollers, driven velocities and fixed points as constrained components.
// Pressures, stresses and their errors against the analytic solutions, per element.
#pragma once
#include <petscsys.h>

#include <array>
#include <functional>
#include <vector>

#include "physics/elasticity/static_fe.hpp"
#include "physics/fdem/model.hpp"
#include "physics/fdem/system.hpp"

namespace breakout::fdem {

// Boundary loads at load factor 1 into sys.externalForce(), the seepage force (not scaled by the
// load factor: the flow is established first, as in the TWC tests) into sys.constantForce(),
// constraints into sys.
PetscErrorCode ApplyLoads(const Mesh& mesh, const FdemMesh& fm, const ElasticityProblem& p, FdemSystem& sys);

// The pressure the skeleton sees on the well wall (docs/design.md "Conventions"): the well
// pressure, less alpha P_w under the `total` convention (the pore pressure carries that part).
inline double WellSkeletonPressure(const ElasticityProblem& p) {
  return p.wellPressure - (p.convention == analytic::TractionConvention::Total ? p.alpha * p.flow.P_w : 0.0);
}

// The seepage force f_p = -alpha grad p of every element still in place into sys.constantForce()
// (ApplyLoads calls it; the two-way coupling again after each flow solve).
PetscErrorCode SeepageForce(const Mesh& mesh, const FdemMesh& fm, const ElasticityProblem& p, FdemSystem& sys);

// Adds the consistent nodal forces of a uniform pressure (compression positive, acting against
// each segment's outward normal) on the segments to f.
void AddPressureOnSegments(const std::vector<double>& x0, const std::vector<BoundarySegment>& segments, double pressure,
                           double* f);

// Pore pressure at a point of element e (Thiem at the point, or the Darcy P1 interpolant).
double PorePressure(const Mesh& mesh, const FdemMesh& fm, const ElasticityProblem& p, std::size_t e, double x,
                    double y);

// Effective Cauchy stress (xx, yy, xy) of every element at the current state, elastic part.
void ElementStresses(const FdemSystem& sys, std::vector<double>& stress);

// Relative L2 errors of the displacement (P1 interpolation of the element's own nodes, a
// degree-4 rule) and of the element-constant hoop effective stress (edge midpoints, as the FE
// path) against an exact solution. exactU(x, y) -> (u_x, u_y); exactHoop(x, y) -> s'_tt.
void FdemErrors(const FdemSystem& sys, const std::function<std::array<double, 2>(double, double)>& exactU,
                const std::function<double(double, double)>& exactHoop, double& uError, double& hoopError);

}  // namespace breakout::fdem
