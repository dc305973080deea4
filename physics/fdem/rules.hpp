// The FDEM's numerical rules that follow from the mesh and the penalties (docs/fdem.md,
// docs/fracture.md): the contact penalty that hands a broken joint over to contact without a
// force jump, the contact bound on the stable step, and selective mass scaling. Plain functions
// of the FDEM mesh and system, each with a unit test (tests/test_fdem_rules.cpp).
#pragma once
#include "physics/fdem/model.hpp"
#include "physics/fdem/system.hpp"

namespace breakout::fdem {

// The contact penalty p_c = p_n <a/h> / 6. A face that was held by a joint meets contact with the
// joint's closing overlap delta: contact pushes back with 6 p_c delta L / a (Munjiza's potential
// over a flat overlap, a the altitude onto the face), the joint with p_n delta L / h. The two are
// equal for p_c = p_n a / (6 h), so the hand-over neither jumps in force nor creates energy (with
// p_c = p_n it created 2e-3 J/m per joint in the TWC and broke the energy balance by 4 %). <a/h>
// is the mean over the mesh's joints of the altitude of the joint's first element onto the joint
// over the joint's h; 1 on a mesh without joints.
double JointMatchedContactPenalty(const FdemMesh& mesh, double pn);

// The contact bound on the stable step [s]: omega^2 = k_c / m_min with k_c the node stiffness
// bound of ContactNodeStiffness over the elements that may touch (the contact region, or every
// element of a mesh whose zone may grow), reduced by 1/sqrt(1 + a) under local damping as the
// elements' bound is (system.cpp). 0 when no element may touch.
double ContactTimeStepBound(const FdemSystem& sys, const FdemMesh& mesh);

// The elements' and the contact's bounds combined: 1/dt^2 = 1/dt_el^2 + 1/dt_c^2 (dtContact 0: none).
inline double CombinedTimeStep(double dtElements, double dtContact) {
  return dtContact > 0 ? 1.0 / std::sqrt(1.0 / (dtElements * dtElements) + 1.0 / (dtContact * dtContact)) : dtElements;
}

// Selective mass scaling to the step targetDt: each node's mass is raised to k dt^2 / 4 where its
// stiffness bound k (Gershgorin: the CST rows M sum|edge|^2 / (2 A) with M = lambda + 2G, and
// 2 max(p_n, p_t) L / (2 h) per joint end node) would need a smaller step (omega^2 <= k / m,
// dt <= 2 / omega). Returns the added mass over the total. Call sys.refreshMasses() after it.
double ScaleMassesToTimeStep(FdemSystem& sys, const FdemMesh& mesh, double pn, double pt, double targetDt);

}  // namespace breakout::fdem
