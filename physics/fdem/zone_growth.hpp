// The fracture zone that grows with the failure (issue 18, docs/prediction.md "The zone grows"):
// the pointwise rules, as plain functions.
//
// A scene starts with joints only where it asks for them (-fdem_fracture_radius); the rest is a
// bonded continuum. A fixed zone bounds the failure and its edge gathers damage: an interface
// joint between the penalty-compliant zone and the stiffer continuum carries about twice the
// shear demand of a zone joint at the same radius (measured, docs/prediction.md). So a continuum
// element joins the zone before its stress nears the failure envelope, with joints that start
// from the rock's current state (below), so that no compliance step forms at the new edge:
//
//   utilisation  eta = max( R / (c cos(phi) + p sin(phi)),  sigma_1 / f_t )
//
// of the element's in-plane stress (tension positive, principal sigma_1 >= sigma_2, centre
// s = (sigma_1 + sigma_2)/2, radius R = (sigma_1 - sigma_2)/2, mean compression p = -s): the
// Mohr circle's radius over its distance to the joints' Coulomb envelope tau = c + sigma_n tan(phi)
// (eta = 1 when the circle touches it: a joint in the worst orientation is at its shear peak), and
// the tensile cut-off of the joints' f_t. An element joins when eta >= the threshold (0.3 in the
// cases: well before the envelope, so an element has joined long before any of its joints can
// reach its peak), and every continuum neighbour of the elements of a damaged joint of the zone's
// last layer joins too, so that damage never reaches the edge.
//
// Joining splits nothing geometrically: the run's mesh holds every element's own nodes from the
// start (the whole-disc topology), and a continuum element's copies are tied to one point
// (system.hpp). A joint that starts to act in a loaded rock would carry no force at zero opening;
// it starts instead with the reference offsets whose intact tractions are the continuum's
// traction across its edge, (sigma, tau) = (n.T.n, u.T.n) with T the mean stress of the two
// elements, corrected so that every node keeps its force (system.cpp, joinZone: no force jump,
// tested). The offsets stay while the joint is intact: it then adds the penalty compliance E/p_n
// only to the load that comes after its insertion. Relaxing them to zero at once (or over a few
// hundred steps after insertion) would make the grown zone as compliant as a whole-disc jointed
// one, and the compliance step at the zone's edge would damage the edge as the fixed zone's does
// (measured: the 3 mm TWC's first damage at 2.2 MPa with that relaxation, 5.47 MPa without,
// 5.49 MPa whole disc). From its damage onset a joint's offsets relax to zero over
// -fdem_zone_growth_relax_steps (200 by default), so that at its breakage contact, which sees only
// the geometry, takes over a geometric closure. The energy the insertion puts in, and the
// relaxation's work, are booked
// (EnergyLedger::inserted).
#pragma once
#include <algorithm>
#include <cmath>
#include <limits>


namespace breakout::fdem {

// eta of the in-plane stress (sxx, syy, sxy), tension positive; infinity where the envelope is
// behind the circle's centre (c cos phi + p sin phi <= 0: tension beyond the apex).
inline double FailureUtilisation(double sxx, double syy, double sxy, double cohesion, double tanPhi, double ft) {
  const double s = 0.5 * (sxx + syy), R = std::hypot(0.5 * (sxx - syy), sxy);
  const double cosPhi = 1.0 / std::sqrt(1.0 + tanPhi * tanPhi), sinPhi = tanPhi * cosPhi;
  const double reach = cohesion * cosPhi - s * sinPhi;
  const double shear = reach > 0 ? R / reach : std::numeric_limits<double>::infinity();
  const double tension = ft > 0 ? (s + R) / ft : 0.0;
  return std::max(shear, tension);
}

}  // namespace breakout::fdem
