// Shared FDEM fixtures for the suites that build an FdemSystem by hand (test_fracture,
// test_zone_growth): the TWC rock and joints, and the report's TWC disc with its loads.
#pragma once
#include "app/mechanics.hpp"
#include "physics/fdem/laws/munjiza_mixed.hpp"
#include "physics/fdem/system.hpp"

namespace breakout::test {

// Table 3.2.3.1 rock and joints, the munjiza-mixed law, contact by the rule of physics/fdem/rules.hpp.
inline fdem::FdemParameters TwcRockParameters(fdem::Damping damping, bool contact) {
  analytic::Elastic e;  // E 4.7 GPa, nu 0.26
  fdem::FdemParameters p;
  p.cst.G = e.G();
  p.cst.lambda = e.lambda();
  p.rho = 2580;
  p.joint = {2.35e11, 2.35e12, 0.81e6};
  p.jointLaw = fdem::JointLawChoice::Of<fdem::MunjizaMixedLaw>({});  // its defaults: the TWC rock
  p.contact = contact;
  p.contactParameters.penalty = 2.35e11 * 0.87 / 6;  // JointMatchedContactPenalty, p_n a/(6h), for near-equilateral cells
  p.contactParameters.friction = 0.39;
  p.damping = damping;
  return p;
}

// The report's TWC disc (hole 19 mm, disc 95 mm) at element size h at the hole, 2h outside.
inline MeshOptions TwcDiscMesh(double h) {
  MeshOptions mo;
  mo.kind = SceneKind::Disc;
  mo.R_w = 9.5e-3;
  mo.R_o = 47.5e-3;
  mo.h_well = h;
  mo.h_outer = 2 * h;
  return mo;
}

// Its loads: the report's boundary pore pressure 0.12 MPa (Thiem to 0 at the hole), effective
// confinement P.
inline ElasticityProblem TwcProblem(double confinement) {
  ElasticityProblem p;
  p.flow.R_w = 9.5e-3, p.flow.R_o = 47.5e-3, p.flow.P_w = 0, p.flow.P_o = 0.12e6;
  p.confinement = confinement;
  p.convention = analytic::TractionConvention::Effective;
  return p;
}

}  // namespace breakout::test
