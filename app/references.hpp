// What the static FE and the FDEM runs share: the analytic references of a scene (the poroelastic
// thick-walled cylinder, Kirsch) from the boundary-value problem, and the pore pressure of a cell.
#pragma once
#include <cstddef>

#include "app/mechanics.hpp"
#include "physics/analytic/elasticity.hpp"

namespace breakout {

analytic::PoroCylinder PoroReference(const ElasticityProblem& p);
analytic::Kirsch KirschReference(const ElasticityProblem& p);
// The pore pressure at cell c's centroid: the vertex field's mean, else the Thiem field, else 0.
double CellPressure(const Mesh& mesh, const ElasticityProblem& p, std::size_t c);

}  // namespace breakout
