// Contact between triangles for the explicit FDEM (docs/design.md "Contact" and "Time step"):
// Munjiza's potential-based distributed contact force (Munjiza & Andrews 2000; Munjiza 2004,
// "The Combined Finite-Discrete Element Method", ch. 2) with a Coulomb stick-slip spring, and a
// linear-time broad phase (a uniform grid in the spirit of Munjiza's NBS). Plain header code over
// the contiguous arrays of system.hpp: positions x[2n], velocities v[2n], forces f[2n],
// triangles conn[3e] counter-clockwise. Nothing here allocates per step once warmed up.
//
// ---- Potential and force (narrow phase) ---------------------------------------------------
// Each triangle T carries a potential phi_T(P) = 3 min(l_0, l_1, l_2), l_m the barycentric
// coordinates of P in T: 1 at the centroid, 0 on the boundary, linear in each of the three
// sub-triangles (centroid, edge) (Munjiza 2004 ch. 2: phi = min_i 3 A_i / A, A_i the area of the
// triangle formed by P and edge i). The overlap of a
// contactor C and a target T costs the energy p_c \int_{C∩T} phi_T dA; its (rigid-motion) gradient
// by the divergence theorem is an integral over the contactor's boundary inside the target only
// (phi_T = 0 on the target's boundary):
//     f_C = -p_c \int_{dC ∩ T} phi_T n_C dGamma      (n_C outward normal of the contactor edge),
// and the target takes -f_C. phi_T is linear along each piece of a contactor edge inside one
// sub-triangle, so each piece is integrated exactly (trapezoid for the force, Simpson for its first
// moment). The force of an edge acts at the centroid s of its phi-distribution; the edge's two
// nodes take (1-s, s) of it (exactly the consistent nodal forces \int N_i q dGamma, since N_i is
// linear), the target's nodes take -l_m(s) of it (the sub-triangle's barycentric weights with the
// centroid's share split equally are exactly the big triangle's l_m). Both sets of weights
// reproduce the point of application, so the nodal forces of a pair sum to zero and their moment
// vanishes (equal, opposite, collinear). As Munjiza does, every pair is evaluated both ways (A as
// contactor on B, then B on A): the pair's total is the gradient of
//     W_AB = p_c \int_{A∩B} (phi_A + phi_B) dA          (contactPotential, "normal energy")
// for every rigid motion of A or B (tested); for a deformation of the target the barycentric
// distribution differs from the exact gradient by the self-equilibrated p_c \int phi_T grad l_m dA,
// relative size O(penetration/h): Munjiza's force is conservative to that order.
// Hand results (tested): a right-angled vertex of A (sides of half-width s) pushed into an edge of
// B by d gives 3 p_c d^2 (1/a_B + 1/(2s)), growing as d^2; a flat edge of length L at depth d gives
// p_c d L (3/a_A + 3/a_B) less O(d^2) corner terms (a_A, a_B the altitudes over the touching edges).
// Cost (PairForces): after the exact box test a pair is tested for separation along the 6 edge
// normals, with the barycentric coordinates of each triangle's vertices in the other, which the
// clipping then reuses; only overlapping pairs clip their edges. ContactModel::forces clips the
// edges of a chunk of overlapping pairs together, in vector lanes (EdgeIntegralsBatch: the same
// branch-free code as one edge at a time, to the same bits), and then applies them pair by pair
// in the list's order. bench/contact_bench.cpp measures it.
//
// ---- Penalty and time step ------------------------------------------------------------------
// Rule: p_c = p_n of the joints (docs/design.md "Contact": the report's p_n = 2.35e11 Pa for
// E = 4.7 GPa, i.e. about 50 E), or 10 E where a scene has no joints (DefaultContactPenalty); a run
// uses the joint-matched p_n a/(6h) of physics/fdem/rules.hpp instead. Under a stress sigma a
// flat contact penetrates d = sigma / (p_c (3/a_A + 3/a_B)) ~ sigma a / (6 p_c): with p_c >= 10 E
// that is < 1.7e-2 (sigma/E) a, far below the element size for any stress the rock survives.
// Stiffness: a flat contact edge of length L at a node gives the row sum (diagonal + the coupling
// to the other body) 3 p_c L (1/a_A + 1/a_B) per edge; a free-surface node has two edges, so
// ContactNodeStiffness = 12 p_c L_max / a_min (+ 4 k_t with friction, two stuck pairs per node).
// For a lone equilateral triangle (m = rho A/3) that gives dt_crit = 0.2 L sqrt(rho/p_c), the
// 0.15-0.2 h sqrt(rho/p_max) measured with the Y-code (docs/design.md "Time step"). Combine it
// with the elements' step by CriticalTimeStepWithContact: omega^2 <= omega_el^2 + k_c/m_min.
//
// ---- Friction --------------------------------------------------------------------------------
// Coulomb, with a penalty stick spring per pair (a linear spring-slider, as in DEM codes): the
// pair's normal force F_n (the resultant of the potential force on the lower-numbered element) sets
// the normal n = F_n/|F_n| and tangent t; the relative tangential displacement at the contact point
// (the force-weighted mean of the application points, a point of A∩B) accumulates while the pair
// touches, u_t += (v_A - v_B).t dt (v dt = the displacement since the last call: pass the half-step
// velocity of the central-difference scheme); F_t = -k_t u_t, capped at mu |F_n|: past the cap the
// pair slips and the spring is reset to the cap (return mapping). Booked as dissipated: the work
// the integrator's force does over the step's slip less the spring's gain (mu |F_n| times the slip
// while a pair slides steadily; see forces()), and the spring's energy when a pair stops touching,
// so the ledger closes. The friction force acts on both triangles at the contact point through their barycentric
// weights (so it too is balanced in force and moment). The spring is stored per pair (2-vector,
// projected on the current tangent each step) and reset when the pair stops touching. Default k_t =
// p_c [N/m per m of thickness per m of slip = Pa]: the elastic slip before sliding is
// mu |F_n| / k_t, about mu sigma_n h / p_c, negligible against h.
// History survives a new search: the pair lists are sorted (a, b), so the old list is merged with
// the new one in one pass (no hash map).
//
// ---- Broad phase and the search rule ------------------------------------------------------------
// Candidates (the caller's list: elements next to a broken joint or a free surface) are binned by
// the centre of their bounding box on a uniform grid of cell D_max + b (D_max the largest box
// extent of the candidates, b the buffer): two boxes inflated by b/2 that overlap have centres
// within one cell per axis, so each cell is checked against itself and half of its neighbours
// ((+1,0), (-1,+1), (0,+1), (+1,+1)) and every pair is seen once. Counting sort by cell (prefix
// sums), the pair list sorted by a counting sort on a: O(n) per search. Pairs that share a node (the same
// continuum piece) and pairs the caller's predicate excludes (still bonded) are dropped.
// Search rule: the list holds every pair whose boxes, each inflated by b/2, overlap. A box moves
// or grows per axis by no more than its nodes' largest displacement component, so the list stays
// complete (no overlapping pair missing) until some candidate node has moved by b/2 in x or y since
// the search: needsSearch(x) checks exactly that, O(candidate nodes). Call invalidate() when the
// candidate list changes. When only the exclusions change (a joint broke or was damaged), readmit()
// re-asks the caller's predicate for the pairs it excluded at the search, only for those with an
// element the caller marks, and merges the pairs no longer excluded into the list: the list a
// search at the same positions would give, without the search (a fracturing UCS re-searched every
// 5 steps when every break invalidated the list).
// Buffer rule: b = 0.2 h (h the mean element size, DefaultContactBuffer). An explicit step moves a
// node by v dt, typically < 1e-3 h (v well below the P-wave speed, dt ~ 0.2 h/c), so a search comes
// at most every ~100 steps; the grid cell grows to (D_max + 0.2 h) and the pair list by about
// (1 + 0.2)^2, whose extra pairs cost one box test per step each. Larger buffers trade searches for
// more pairs per step; the caller measures it.
// Limitation: the cell follows the largest candidate, so candidates of very different sizes (a
// graded mesh) crowd the cells of the small ones; keep the candidate list to the fracture zone
// (and the ring of continuum elements touching it, FdemSystem).
#pragma once
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

namespace breakout::fdem {

// ------------------------------------------------------------------------------- parameters

struct ContactParameters {
  double penalty = 0;            // p_c [Pa] (DefaultContactPenalty)
  double friction = 0;           // Coulomb mu; 0: frictionless (no history kept)
  double tangentialPenalty = 0;  // k_t [Pa] of the stick spring of a pair; <= 0: = penalty
  double tangentialStiffness() const { return tangentialPenalty > 0 ? tangentialPenalty : penalty; }
};

// p_c: the joints' normal penalty where there are joints, else 10 E.
inline double DefaultContactPenalty(double jointNormalPenalty, double youngModulus) {
  return jointNormalPenalty > 0 ? jointNormalPenalty : 10.0 * youngModulus;
}
inline double DefaultContactBuffer(double meanElementSize) { return 0.2 * meanElementSize; }

// Bound on the contact stiffness of one node [N/m per m of thickness], for the stable step:
// maxEdge the longest edge and minAltitude the smallest altitude of the candidate triangles.
inline double ContactNodeStiffness(const ContactParameters& p, double maxEdge, double minAltitude) {
  return 12.0 * p.penalty * maxEdge / minAltitude + (p.friction > 0 ? 4.0 * p.tangentialStiffness() : 0.0);
}
// dt_crit with contact: omega^2 = (2/dt_el)^2 + k_c/m_min (dtElements <= 0: no element bound).
inline double CriticalTimeStepWithContact(double dtElements, double contactNodeStiffness, double minNodeMass) {
  const double we = dtElements > 0 ? 2.0 / dtElements : 0.0;
  return 2.0 / std::sqrt(we * we + contactNodeStiffness / minNodeMass);
}

// ------------------------------------------------------------------------------- narrow phase

namespace contact_detail {

// Resultant of the potential force on the pair's first triangle, and the force-weighted sum of
// the points of application (the contact point for friction).
struct Accumulator {
  double rx = 0, ry = 0, w = 0, wx = 0, wy = 0;
};

// Barycentric coordinates of (px, py) in triangle t (6 coordinates), l[2] = 1 - l[0] - l[1].
// inv = 1/(2 area).
inline void Barycentric(const double* t, double inv, double px, double py, double* l) {
  l[0] = ((t[2] - px) * (t[5] - py) - (t[4] - px) * (t[3] - py)) * inv;
  l[1] = ((t[4] - px) * (t[1] - py) - (t[0] - px) * (t[5] - py)) * inv;
  l[2] = 1.0 - l[0] - l[1];
}
inline double TwiceArea(const double* t) { return (t[2] - t[0]) * (t[5] - t[1]) - (t[4] - t[0]) * (t[3] - t[1]); }

// phi along an edge: 3 min_m l_m(s), l_m(s) = (1-s) a_m + s b_m.
inline double EdgePhi(const double* a, const double* b, double s) {
  const double r = 1.0 - s;
  const double m = std::min(std::min(r * a[0] + s * b[0], r * a[1] + s * b[1]), r * a[2] + s * b[2]);
  // = m > 0 ? 3m : 0 bit for bit (m + |m| is exactly 2m or 0), but without a branch: GCC compiles
  // the conditional, and 3 * std::max(0.0, m) too, to a jump, and at the ends of a clipped edge m
  // is a round-off-sized number of either sign, so that jump is mispredicted about half the time.
  return 1.5 * (m + std::fabs(m));
}

// l[v][m]: l_m of the target t (inv = 1/(2 area), area > 0) at vertex v of the contactor c.
inline void VertexBarycentrics(const double* c, const double* t, double inv, double (*l)[3]) {
  for (int v = 0; v < 3; ++v) Barycentric(t, inv, c[2 * v], c[2 * v + 1], l[v]);
}

// Separating-axis test on the target's three edge lines: true if all contactor vertices lie on or
// outside one of them (l_m <= 0 at each). Two convex polygons whose interiors do not meet are
// separated along an edge normal of one of them, so this test on both triangles (6 axes) catches
// every pair without an overlap of positive area, before any clipping. Such a pair has no force
// either way: the contactor edges meet the other triangle at most on its boundary, where phi = 0
// (touching exactly, at zero overlap, gives zero force; clipping it would integrate a round-off-
// sized phi at most).
// Returns the edge line m of the target that separates (l_m <= 0 at every contactor vertex), or -1.
inline int SeparatingEdge(const double (*l)[3]) {
  for (int m = 0; m < 3; ++m)
    if (std::max(std::max(l[0][m], l[1][m]), l[2][m]) <= 0) return m;
  return -1;
}

// The same test on one edge line m of the target t (inv = 1/(2 area)), computing l_m as
// Barycentric does, so it agrees with SeparatingEdge on that axis to the bit.
inline bool SeparatedAlong(const double* c, const double* t, double inv, int m) {
  double d = -INFINITY;
  for (int v = 0; v < 3; ++v) {
    const double px = c[2 * v], py = c[2 * v + 1];
    double lm;
    if (m == 2) {
      double l[3];
      Barycentric(t, inv, px, py, l);
      lm = l[2];
    } else {
      lm = m == 0 ? ((t[2] - px) * (t[5] - py) - (t[4] - px) * (t[3] - py)) * inv
                  : ((t[4] - px) * (t[1] - py) - (t[0] - px) * (t[5] - py)) * inv;
    }
    d = std::max(d, lm);
  }
  return d <= 0;
}

inline void SortThree(double& x, double& y, double& z) {  // a sorting network: min/max, no branches
  const double a = std::min(x, y), b = std::max(x, y);
  const double c = std::min(b, z);
  z = std::max(b, z), x = std::min(a, c), y = std::max(a, c);
}

// The part of one contactor edge inside the target, and the integrals of phi over it. a, b: the
// barycentric coordinates in the target of the edge's start and end. Out: Q = 2 \int phi ds and
// M = 6 \int s phi ds over the part inside (s in [0, 1] along the edge). True if that part
// carries a potential (Q > 0); false also for an edge on or outside one line l_m = 0 of the
// target, which has phi = 0 all along it.
// The clipping, the break points and phi are computed without data-dependent branches (selects,
// min/max, a sorting network), and every edge does the same work: in a contact of neighbours
// across a broken joint whether an end of an edge lies inside, or on which side of a sub-triangle
// boundary, depends on offsets of the size of the jitter, so branches would be mispredicted about
// half the time. The same code runs one edge at a time (EdgeForces) and in vector lanes over a
// batch of edges (EdgeIntegralsBatch, ContactModel::forces), to the same bits.
// phi at s on the edge, as EdgePhi, from the six coordinates as scalars.
inline double EdgePhiAt(double a0, double a1, double a2, double b0, double b1, double b2, double s) {
  const double r = 1.0 - s;
  const double m = std::min(std::min(r * a0 + s * b0, r * a1 + s * b1), r * a2 + s * b2);
  return 1.5 * (m + std::fabs(m));
}
// (The coordinates as scalars, not arrays, so that the compiler keeps them in vector registers
// when the batch runs it in lanes.)
inline bool EdgeIntegrals(double a0, double a1, double a2, double b0, double b1, double b2, double& Qout,
                          double& Mout) {
  // About a third of the edges of the overlapping pairs of a jittered block lie outside a line.
  const bool outside = std::min(std::min(std::max(a0, b0), std::max(a1, b1)), std::max(a2, b2)) <= 0;
  // Clip P(s) = c_v + s (c_w - c_v) to the target: all l_m(s) >= 0. For an edge not outside, an
  // end with l_m < 0 has l_m > 0 at the other, so the crossing a_m / (a_m - b_m) it selects is
  // finite (where it is not selected it may be inf or NaN, and is dropped).
  const double r0 = a0 / (a0 - b0), r1 = a1 / (a1 - b1), r2 = a2 / (a2 - b2);
  const double in0 = a0 < 0 ? r0 : 0.0, in1 = a1 < 0 ? r1 : 0.0, in2 = a2 < 0 ? r2 : 0.0;
  const double out0 = b0 < 0 ? r0 : 1.0, out1 = b1 < 0 ? r1 : 1.0, out2 = b2 < 0 ? r2 : 1.0;
  const double lo = std::max(std::max(in0, in1), in2), hi = std::min(std::min(out0, out1), out2);
  // Break points where the edge crosses from one sub-triangle to another (l_i = l_j, j = i + 1
  // mod 3), clamped to [lo, hi]. l_i - l_j changes sign on the edge exactly where r = da / (da -
  // db) lies in (0, 1); otherwise r is outside [0, 1] (or NaN, da = db = 0, which the max takes to
  // lo). A clamped point gives a piece of length zero: an exact zero in the sums below.
  const double d0a = a0 - a1, d0b = b0 - b1, d1a = a1 - a2, d1b = b1 - b2, d2a = a2 - a0, d2b = b2 - b0;
  double s1 = std::min(std::max(lo, d0a / (d0a - d0b)), hi);  // this order: min/max, not branches
  double s2 = std::min(std::max(lo, d1a / (d1a - d1b)), hi);
  double s3 = std::min(std::max(lo, d2a / (d2a - d2b)), hi);
  SortThree(s1, s2, s3);
  // phi is linear on each piece: exact integrals of phi and s phi over [lo, hi] (2Q and 6M).
  const double s[5] = {lo, s1, s2, s3, hi};
  double Q = 0, M = 0, sa = s[0], pa = EdgePhiAt(a0, a1, a2, b0, b1, b2, sa);
  for (int k = 1; k < 5; ++k) {
    const double sb = s[k], pb = EdgePhiAt(a0, a1, a2, b0, b1, b2, sb), ds = sb - sa;
    Q += ds * (pa + pb);
    M += ds * (sa * (2 * pa + pb) + sb * (pa + 2 * pb));
    sa = sb, pa = pb;
  }
  const bool inside = !outside && hi > lo && Q > 0;
  Qout = inside ? Q : 0.0, Mout = inside ? M : 0.0;
  return inside;
}
inline bool EdgeIntegrals(const double* a, const double* b, double& Q, double& M) {
  return EdgeIntegrals(a[0], a[1], a[2], b[0], b[1], b[2], Q, M);
}

// EdgeIntegrals over n edges in structure-of-arrays form (a0[i], a1[i], a2[i]: the start's
// coordinates, b0..b2 the end's), in vector lanes: the six divisions of an edge are most of its
// cost, and a vector divides 4-8 of them at once. Q[i] = 0 where the edge carries nothing.
inline void EdgeIntegralsBatch(std::size_t n, const double* a0, const double* a1, const double* a2, const double* b0,
                               const double* b1, const double* b2, double* Q, double* M) {
#pragma omp simd
  for (std::size_t i = 0; i < n; ++i) {
    double q, m;
    EdgeIntegrals(a0[i], a1[i], a2[i], b0[i], b1[i], b2[i], q, m);
    Q[i] = q, M[i] = m;
  }
}

// The force of the contactor edge v -> w (counter-clockwise; c the contactor's 6 coordinates, a
// and b its ends' barycentric coordinates in the target, Q and M from EdgeIntegrals, Q > 0):
// adds the nodal forces to fc (contactor) and ft (target); acc, if given, collects it with
// sign (+1 if c is the pair's first triangle, -1 if the second).
inline void EdgeForce(const double* c, int v, int w, const double* a, const double* b, double Q, double M, double pc,
                      double* fc, double* ft, double sign, Accumulator* acc) {
  // Outward normal times length of the edge v -> w: (dy, -dx). The edge's force F = -p_c
  // (\int phi ds) m acts at sbar = \int s phi / \int phi: node w takes G = sbar F = -p_c
  // (\int s phi ds) m and node v the rest (no division for sbar).
  const double mx = c[2 * w + 1] - c[2 * v + 1], my = c[2 * v] - c[2 * w];
  const double q = -pc * (0.5 * Q), g = -pc * (M * (1.0 / 6.0));
  const double Fx = q * mx, Fy = q * my, Gx = g * mx, Gy = g * my;
  fc[2 * v] += Fx - Gx, fc[2 * v + 1] += Fy - Gy;
  fc[2 * w] += Gx, fc[2 * w + 1] += Gy;
  for (int m = 0; m < 3; ++m) {  // the target's weights l_m at sbar: (1 - sbar) a_m + sbar b_m
    ft[2 * m] -= a[m] * (Fx - Gx) + b[m] * Gx, ft[2 * m + 1] -= a[m] * (Fy - Gy) + b[m] * Gy;
  }
  if (acc) {  // |F| and |F| times the point of application c_v + sbar (c_w - c_v)
    const double L = std::sqrt(mx * mx + my * my), F = -q * L, G = -g * L;
    acc->rx += sign * Fx, acc->ry += sign * Fy;
    acc->w += F;
    acc->wx += F * c[2 * v] + G * (c[2 * w] - c[2 * v]), acc->wy += F * c[2 * v + 1] + G * (c[2 * w + 1] - c[2 * v + 1]);
  }
}

// One way: the contactor c (its vertices' barycentric coordinates l in the target, as
// VertexBarycentrics gives them) pushed out of the target's potential. Adds the nodal forces to fc
// (contactor) and ft (target), 6 each; sign = +1 if c is the pair's first triangle (acc, if given,
// collects the force on it and the contact point), -1 if it is the second. True if some edge of c
// has a part inside the target.
inline bool EdgeForces(const double* c, const double (*l)[3], double pc, double* fc, double* ft, double sign,
                       Accumulator* acc) {
  bool any = false;
  for (int v = 0; v < 3; ++v) {
    const int w = v == 2 ? 0 : v + 1;
    const double* a = l[v];
    const double* b = l[w];
    // One edge at a time, an edge outside a line l_m = 0 is skipped before any division (the
    // batch does the whole clipping for every edge instead: in lanes that is cheaper).
    if (std::min(std::min(std::max(a[0], b[0]), std::max(a[1], b[1])), std::max(a[2], b[2])) <= 0) continue;
    double Q, M;
    if (!EdgeIntegrals(a, b, Q, M)) continue;
    EdgeForce(c, v, w, l[v], l[w], Q, M, pc, fc, ft, sign, acc);
    any = true;
  }
  return any;
}

// The pair both ways, a as contactor on b, then b on a (Munjiza): adds to fa and fb (6 each); acc,
// if given, collects the resultant on a and the contact point. A2a, A2b: TwiceArea of a and b (a
// degenerate or inverted triangle has no potential: it is only a contactor). The barycentric
// coordinates of each triangle's vertices in the other are computed once and serve both the
// separating-axis test and the clipping; a pair separated along any of the 6 edge normals returns
// before either direction clips an edge. True if the pair overlaps.
// invA2a, invA2b: 1/A2a and 1/A2b where positive (the caller may hold them per element).
// axis: in, the separating axis found last time for this pair (0-2 an edge of b, 3-5 of a; other
// values none), tested first; out, the axis found now (or 6). Temporal coherence: a pair that
// stays apart stays apart along the same edge, and one edge line costs 3 cross products where
// the full test costs up to 12. The hint changes no result: a pair separated along it is
// separated for the full test too.
// The separating-axis part of PairForces: true if the pair is separated (axis set to the axis
// found); else axis = 6 and la (if A2b > 0: a's vertices in b) and lb (if A2a > 0: b's in a) hold
// the barycentric coordinates the clipping needs.
inline bool PairSeparated(const double* a, const double* b, double A2a, double A2b, double invA2a, double invA2b,
                          double (*la)[3], double (*lb)[3], std::uint8_t& axis) {
  const bool ta = A2a > 0, tb = A2b > 0;
  if (axis < 3 ? tb && SeparatedAlong(a, b, invA2b, axis) : axis < 6 && ta && SeparatedAlong(b, a, invA2a, axis - 3))
    return true;
  if (tb) {
    VertexBarycentrics(a, b, invA2b, la);
    const int m = SeparatingEdge(la);
    if (m >= 0) return axis = static_cast<std::uint8_t>(m), true;
  }
  if (ta) {
    VertexBarycentrics(b, a, invA2a, lb);
    const int m = SeparatingEdge(lb);
    if (m >= 0) return axis = static_cast<std::uint8_t>(3 + m), true;
  }
  axis = 6;
  return false;
}

inline bool PairForces(const double* a, const double* b, double A2a, double A2b, double invA2a, double invA2b,
                       double pc, double* fa, double* fb, Accumulator* acc, std::uint8_t& axis) {
  double la[3][3], lb[3][3];  // la: a's vertices in b, lb: b's vertices in a
  if (PairSeparated(a, b, A2a, A2b, invA2a, invA2b, la, lb, axis)) return false;
  bool any = false;
  if (A2b > 0) any = EdgeForces(a, la, pc, fa, fb, +1.0, acc);
  if (A2a > 0) any = EdgeForces(b, lb, pc, fb, fa, -1.0, acc) || any;
  return any;
}
inline bool PairForces(const double* a, const double* b, double A2a, double A2b, double pc, double* fa, double* fb,
                       Accumulator* acc) {
  std::uint8_t axis = 6;
  return PairForces(a, b, A2a, A2b, A2a > 0 ? 1.0 / A2a : 0.0, A2b > 0 ? 1.0 / A2b : 0.0, pc, fa, fb, acc, axis);
}

// \int_{c ∩ t} phi_t dA, by clipping the contactor against each sub-triangle of t (Sutherland-
// Hodgman in barycentric coordinates) and integrating the linear phi there exactly.
inline double OneWayPotential(const double* c, const double* t) {
  const double A2 = TwiceArea(t);
  if (!(A2 > 0)) return 0.0;
  const double inv = 1.0 / A2;
  struct V {
    double x, y, l[3];
  };
  V tri[3];
  for (int v = 0; v < 3; ++v) {
    tri[v].x = c[2 * v], tri[v].y = c[2 * v + 1];
    Barycentric(t, inv, tri[v].x, tri[v].y, tri[v].l);
  }
  double W = 0;
  for (int i = 0; i < 3; ++i) {  // sub-triangle i: l_i >= 0, l_j - l_i >= 0, l_k - l_i >= 0
    V buf[2][9];
    int n = 3;
    for (int v = 0; v < 3; ++v) buf[0][v] = tri[v];
    int cur = 0;
    for (int h = 0; h < 3 && n >= 3; ++h) {
      auto g = [&](const V& p) { return h == 0 ? p.l[i] : p.l[(i + h) % 3] - p.l[i]; };
      const V* in = buf[cur];
      V* out = buf[1 - cur];
      int no = 0;
      for (int k = 0; k < n; ++k) {
        const V& P = in[k];
        const V& R = in[k + 1 == n ? 0 : k + 1];
        const double gp = g(P), gr = g(R);
        if (gp >= 0) out[no++] = P;
        if ((gp >= 0) != (gr >= 0)) {
          const double s = gp / (gp - gr);
          V X;
          X.x = P.x + s * (R.x - P.x), X.y = P.y + s * (R.y - P.y);
          for (int m = 0; m < 3; ++m) X.l[m] = P.l[m] + s * (R.l[m] - P.l[m]);
          out[no++] = X;
        }
      }
      n = no, cur = 1 - cur;
    }
    const V* p = buf[cur];
    for (int k = 1; k + 1 < n; ++k) {
      const double area = 0.5 * ((p[k].x - p[0].x) * (p[k + 1].y - p[0].y) - (p[k + 1].x - p[0].x) * (p[k].y - p[0].y));
      W += area * (p[0].l[i] + p[k].l[i] + p[k + 1].l[i]);  // area * 3 * mean(l_i) = area * mean(phi)
    }
  }
  return W;
}

}  // namespace contact_detail

// Potential contact forces of triangles a and b (6 coordinates each, counter-clockwise), both
// ways; adds to fa and fb (6 each). True if they overlap. If given, point[2] receives the contact
// point and normal[2] the potential force on a (zero when they do not touch).
inline bool ContactPairForces(const double* a, const double* b, double pc, double* fa, double* fb,
                              double* point = nullptr, double* normal = nullptr) {
  contact_detail::Accumulator acc;
  const bool touch =
      contact_detail::PairForces(a, b, contact_detail::TwiceArea(a), contact_detail::TwiceArea(b), pc, fa, fb, &acc);
  if (point) point[0] = acc.w > 0 ? acc.wx / acc.w : 0.0, point[1] = acc.w > 0 ? acc.wy / acc.w : 0.0;
  if (normal) normal[0] = acc.rx, normal[1] = acc.ry;
  return touch;
}

// W_AB = p_c \int_{A∩B} (phi_A + phi_B) dA: the elastic energy of the pair's potential force.
inline double ContactPairPotential(const double* a, const double* b, double pc) {
  return pc * (contact_detail::OneWayPotential(a, b) + contact_detail::OneWayPotential(b, a));
}

// ------------------------------------------------------------------------------- broad phase

struct ContactPair {
  std::int32_t a, b;  // element indices, a < b
  bool operator==(const ContactPair& o) const { return a == o.a && b == o.b; }
  bool operator<(const ContactPair& o) const { return a < o.a || (a == o.a && b < o.b); }
};

// Caller's exclusion (e.g. the pair is still bonded by an intact joint); a < b.
using ContactExcludedFn = bool (*)(std::int32_t a, std::int32_t b, const void* ctx);

class ContactSearch {
 public:
  explicit ContactSearch(double buffer = 0) : buffer_(buffer) {}
  void setBuffer(double b) { buffer_ = b, valid_ = false; }
  double buffer() const { return buffer_; }
  void invalidate() { valid_ = false; }
  std::size_t searches() const { return searches_; }
  // Sorted by (a, b), no duplicates: every candidate pair whose boxes inflated by b/2 overlap,
  // sharing no node and not excluded.
  const std::vector<ContactPair>& pairs() const { return pairs_; }
  // The candidates of the last search, in the caller's order.
  const std::vector<std::int32_t>& members() const { return members_; }
  std::int32_t maxMember() const { return maxMember_; }  // largest candidate index (-1: none)
  template <class Ar>
  void archive(Ar& ar) {  // checkpoint and restart (breakout/archive.hpp): the search's whole state
    ar(buffer_, valid_, searches_, box_, sbox_, xs_, cellOf_, start_, cursor_, selem_, snode_, tracked_, members_,
       stamp_, count_, stampId_, maxMember_, keys_, tmp_, pairs_, heldKeys_);
  }
  bool valid() const { return valid_; }

  // The pairs the last search found but the predicate excluded: those with an element e marked
  // (marked[e] != 0; marked covers every candidate index) are asked again, and the ones no longer
  // excluded join the list, in its (a, b) order. isNew[k] (resized to the list) says which entries
  // of the merged list are new. Returns how many joined. The list is then what search() at the
  // last search's positions would have returned with the predicate as it is now, provided that the
  // predicate changed only for pairs with a marked element and only from excluded to not (joints
  // break, they do not heal).
  std::size_t readmit(const std::uint8_t* marked, ContactExcludedFn excluded, const void* ctx,
                      std::vector<std::uint8_t>& isNew) {
    admitted_.clear();
    std::size_t kept = 0;
    for (std::size_t k = 0; k < heldKeys_.size(); ++k) {
      const std::uint64_t key = heldKeys_[k];
      const std::int32_t a = static_cast<std::int32_t>(key >> 32), b = static_cast<std::int32_t>(key & 0xffffffffu);
      if ((marked[a] || marked[b]) && !(excluded && excluded(a, b, ctx))) admitted_.push_back({a, b});
      else heldKeys_[kept++] = key;
    }
    heldKeys_.resize(kept);
    isNew.assign(pairs_.size() + admitted_.size(), 0);
    if (admitted_.empty()) return 0;
    std::sort(admitted_.begin(), admitted_.end());
    merged_.resize(pairs_.size() + admitted_.size());
    std::size_t i = 0, j = 0, m = 0;
    while (i < pairs_.size() || j < admitted_.size()) {
      const bool takeNew = i == pairs_.size() || (j < admitted_.size() && admitted_[j] < pairs_[i]);
      if (takeNew) isNew[m] = 1, merged_[m++] = admitted_[j++];
      else merged_[m++] = pairs_[i++];
    }
    pairs_.swap(merged_);
    return admitted_.size();
  }

  // True if the list may be incomplete: never searched, invalidated, or a candidate node moved by
  // b/2 or more in x or y since the last search.
  bool needsSearch(const double* x) const {
    if (!valid_) return true;
    const double lim = 0.5 * buffer_;
    const std::size_t n = tracked_.size();
    for (std::size_t k = 0; k < n; ++k) {
      const std::int32_t i = tracked_[k];
      if (std::fabs(x[2 * i] - xs_[2 * k]) >= lim || std::fabs(x[2 * i + 1] - xs_[2 * k + 1]) >= lim) return true;
    }
    return false;
  }
  // Largest displacement component of a candidate node since the last search.
  double maxDisplacement(const double* x) const {
    double d = 0;
    for (std::size_t k = 0; k < tracked_.size(); ++k) {
      const std::int32_t i = tracked_[k];
      d = std::max(d, std::max(std::fabs(x[2 * i] - xs_[2 * k]), std::fabs(x[2 * i + 1] - xs_[2 * k + 1])));
    }
    return d;
  }

  // candidates: element indices, each at most once.
  void search(const std::int32_t* candidates, std::size_t nc, const std::int32_t* conn, const double* x,
              ContactExcludedFn excluded = nullptr, const void* ctx = nullptr) {
    ++searches_;
    valid_ = true;
    pairs_.clear();
    keys_.clear();
    heldKeys_.clear();
    members_.assign(candidates, candidates + nc);
    maxMember_ = nc ? *std::max_element(candidates, candidates + nc) : -1;
    trackNodes(candidates, nc, conn, x);
    if (nc < 2) return;
    // Inflated boxes, their centres and the largest raw extent.
    const double hb = 0.5 * buffer_;
    box_.resize(4 * nc);
    double dmax = 0, cx0 = std::numeric_limits<double>::max(), cy0 = cx0, cx1 = -cx0, cy1 = -cx0;
    for (std::size_t k = 0; k < nc; ++k) {
      const std::int32_t* nd = conn + 3 * candidates[k];
      const double x0 = x[2 * nd[0]], x1 = x[2 * nd[1]], x2 = x[2 * nd[2]];
      const double y0 = x[2 * nd[0] + 1], y1 = x[2 * nd[1] + 1], y2 = x[2 * nd[2] + 1];
      const double xl = std::min(std::min(x0, x1), x2), xh = std::max(std::max(x0, x1), x2);
      const double yl = std::min(std::min(y0, y1), y2), yh = std::max(std::max(y0, y1), y2);
      dmax = std::max(dmax, std::max(xh - xl, yh - yl));
      double* B = &box_[4 * k];
      B[0] = xl - hb, B[1] = xh + hb, B[2] = yl - hb, B[3] = yh + hb;
      const double cx = 0.5 * (xl + xh), cy = 0.5 * (yl + yh);
      cx0 = std::min(cx0, cx), cx1 = std::max(cx1, cx), cy0 = std::min(cy0, cy), cy1 = std::max(cy1, cy);
    }
    // Grid: cell D_max + b, enlarged if the centres are spread so thinly that the cells would
    // outnumber the candidates by far (a larger cell stays correct).
    double cell = (dmax + buffer_) * (1.0 + 1e-9);  // margin: a rounded centre never skips a cell
    if (!(cell > 0)) cell = 1.0;
    const double limit = 4.0 * static_cast<double>(nc) + 16.0;
    for (;;) {
      const double gx = std::floor((cx1 - cx0) / cell) + 1, gy = std::floor((cy1 - cy0) / cell) + 1;
      if (gx * gy <= limit) break;
      cell *= std::max(1.01, std::sqrt(gx * gy / limit));
    }
    const double ic = 1.0 / cell;
    const int nx = static_cast<int>(std::floor((cx1 - cx0) * ic)) + 1;
    const int ny = static_cast<int>(std::floor((cy1 - cy0) * ic)) + 1;
    const std::size_t ncell = static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny);
    // Counting sort of the candidates by cell.
    cellOf_.resize(nc);
    start_.assign(ncell + 1, 0);
    for (std::size_t k = 0; k < nc; ++k) {
      const double* B = &box_[4 * k];
      const int ix = std::min(nx - 1, static_cast<int>((0.5 * (B[0] + B[1]) - cx0) * ic));
      const int iy = std::min(ny - 1, static_cast<int>((0.5 * (B[2] + B[3]) - cy0) * ic));
      cellOf_[k] = static_cast<std::int32_t>(static_cast<std::size_t>(iy) * nx + ix);
      ++start_[cellOf_[k] + 1];
    }
    for (std::size_t c = 0; c < ncell; ++c) start_[c + 1] += start_[c];
    cursor_.assign(start_.begin(), start_.end() - 1);
    sbox_.resize(4 * nc), selem_.resize(nc), snode_.resize(3 * nc);
    for (std::size_t k = 0; k < nc; ++k) {
      const std::int32_t slot = cursor_[cellOf_[k]]++;
      for (int q = 0; q < 4; ++q) sbox_[4 * slot + q] = box_[4 * k + q];
      selem_[slot] = candidates[k];
      for (int q = 0; q < 3; ++q) snode_[3 * slot + q] = conn[3 * candidates[k] + q];
    }
    // Each cell against itself and its half-neighbourhood.
    for (int iy = 0; iy < ny; ++iy)
      for (int ix = 0; ix < nx; ++ix) {
        const std::size_t c = static_cast<std::size_t>(iy) * nx + ix;
        const std::int32_t b0 = start_[c], b1 = start_[c + 1];
        if (b0 == b1) continue;
        for (std::int32_t i = b0; i < b1; ++i)
          for (std::int32_t j = i + 1; j < b1; ++j) test(i, j, excluded, ctx);
        const int nb[4][2] = {{1, 0}, {-1, 1}, {0, 1}, {1, 1}};
        for (const auto& o : nb) {
          const int jx = ix + o[0], jy = iy + o[1];
          if (jx < 0 || jx >= nx || jy >= ny) continue;
          const std::size_t d = static_cast<std::size_t>(jy) * nx + jx;
          const std::int32_t e0 = start_[d], e1 = start_[d + 1];
          for (std::int32_t i = b0; i < b1; ++i)
            for (std::int32_t j = e0; j < e1; ++j) test(i, j, excluded, ctx);
        }
      }
    sortKeys();  // (heldKeys_ stays in sweep order: readmit sorts what it admits)
    pairs_.resize(keys_.size());
    for (std::size_t k = 0; k < keys_.size(); ++k)
      pairs_[k] = {static_cast<std::int32_t>(keys_[k] >> 32), static_cast<std::int32_t>(keys_[k] & 0xffffffffu)};
  }

 private:
  void trackNodes(const std::int32_t* candidates, std::size_t nc, const std::int32_t* conn, const double* x) {
    tracked_.clear(), xs_.clear();
    if (++stampId_ == 0) std::fill(stamp_.begin(), stamp_.end(), 0u), stampId_ = 1;
    for (std::size_t k = 0; k < nc; ++k)
      for (int q = 0; q < 3; ++q) {
        const std::int32_t n = conn[3 * candidates[k] + q];
        if (static_cast<std::size_t>(n) >= stamp_.size()) stamp_.resize(2 * static_cast<std::size_t>(n) + 16, 0u);
        if (stamp_[n] == stampId_) continue;
        stamp_[n] = stampId_;
        tracked_.push_back(n);
        xs_.push_back(x[2 * n]), xs_.push_back(x[2 * n + 1]);
      }
  }
  void test(std::int32_t i, std::int32_t j, ContactExcludedFn excluded, const void* ctx) {
    const double* bi = &sbox_[4 * i];
    const double* bj = &sbox_[4 * j];
    if (bi[0] > bj[1] || bj[0] > bi[1] || bi[2] > bj[3] || bj[2] > bi[3]) return;
    const std::int32_t* ni = &snode_[3 * i];
    const std::int32_t* nj = &snode_[3 * j];
    for (int p = 0; p < 3; ++p)
      if (ni[p] == nj[0] || ni[p] == nj[1] || ni[p] == nj[2]) return;
    std::int32_t a = selem_[i], b = selem_[j];
    if (a > b) std::swap(a, b);
    const std::uint64_t key = (static_cast<std::uint64_t>(a) << 32) | static_cast<std::uint32_t>(b);
    if (excluded && excluded(a, b, ctx)) {
      heldKeys_.push_back(key);  // may join later (readmit)
      return;
    }
    keys_.push_back(key);
  }
  // Sorted by (a, b) in one scatter: a counting sort by a (one bucket per element index, the
  // buckets in a's order), then an insertion sort by b inside each bucket (a handful of pairs per
  // element). The keys come out of the cell sweep nearly in a's order wherever element indices
  // follow space (a mesh generator's numbering), so the scatter writes close to where it reads;
  // an LSD radix sort over the 64-bit keys made four scattered passes instead, the cost that grew
  // fastest from 1e4 to 1e6 triangles once the keys no longer fit in the cache (contact_bench).
  void sortKeys() {
    const std::size_t n = keys_.size();
    if (n < 4096) {
      std::sort(keys_.begin(), keys_.end());
      return;
    }
    std::uint32_t amax = 0;
    for (std::size_t k = 0; k < n; ++k) amax = std::max(amax, static_cast<std::uint32_t>(keys_[k] >> 32));
    count_.assign(static_cast<std::size_t>(amax) + 2, 0u);
    for (std::size_t k = 0; k < n; ++k) ++count_[(keys_[k] >> 32) + 1];
    for (std::size_t a = 0; a + 1 < count_.size(); ++a) count_[a + 1] += count_[a];
    tmp_.resize(n);
    for (std::size_t k = 0; k < n; ++k) tmp_[count_[keys_[k] >> 32]++] = keys_[k];
    keys_.swap(tmp_);
    // count_[a] is now the end of bucket a (and the start of a + 1).
    std::size_t begin = 0;
    for (std::size_t a = 0; a <= amax; ++a) {
      const std::size_t end = count_[a];
      for (std::size_t i = begin + 1; i < end; ++i) {
        const std::uint64_t key = keys_[i];
        std::size_t j = i;
        for (; j > begin && keys_[j - 1] > key; --j) keys_[j] = keys_[j - 1];
        keys_[j] = key;
      }
      begin = end;
    }
  }

  double buffer_;
  bool valid_ = false;
  std::size_t searches_ = 0;
  std::vector<double> box_, sbox_, xs_;
  std::vector<std::int32_t> cellOf_, start_, cursor_, selem_, snode_, tracked_, members_;
  std::vector<std::uint32_t> stamp_, count_;
  std::uint32_t stampId_ = 0;
  std::int32_t maxMember_ = -1;
  std::vector<std::uint64_t> keys_, tmp_;
  std::vector<std::uint64_t> heldKeys_;  // the last search's pairs that the predicate excluded
  std::vector<ContactPair> pairs_;
  std::vector<ContactPair> admitted_, merged_;  // readmit's scratch (not state)
};

// ------------------------------------------------------------------------------- the contact model

// What one call of ContactModel::forces did.
struct ContactStep {
  std::size_t pairs = 0;          // candidate pairs checked
  std::size_t touching = 0;       // pairs that overlap
  double normalEnergy = 0;        // sum of W_AB (only when asked: it clips polygons)
  double tangentialEnergy = 0;    // sum of k_t u_t^2 / 2 of the stick springs after the call
  double dissipation = 0;         // frictional work of this call, mu |F_n| times the slip
  double potentialEnergy() const { return normalEnergy + tangentialEnergy; }
};

// Broad phase + narrow phase + per-pair friction history. Typical step:
//   contact.update(cand.data(), cand.size(), conn, x, excluded, ctx);   // searches only if needed
//   contact.forces(conn, x, v_half, dt, f);                              // adds to f
class ContactModel {
 public:
  ContactModel() = default;
  ContactModel(const ContactParameters& p, double buffer) : par_(p), search_(buffer) {}
  void setParameters(const ContactParameters& p) { par_ = p; }
  const ContactParameters& parameters() const { return par_; }
  void setBuffer(double b) { search_.setBuffer(b); }
  void invalidate() { search_.invalidate(); }  // the candidate list changed

  // Only the exclusions changed, for pairs with an element marked (ContactSearch::readmit): the
  // pairs they no longer exclude join the list, with no friction history and no separating axis.
  // Without a valid list (never searched, invalidated) nothing is done: the next update searches.
  std::size_t readmit(const std::uint8_t* marked, ContactExcludedFn excluded, const void* ctx) {
    if (!search_.valid()) return 0;
    const std::size_t added = search_.readmit(marked, excluded, ctx, isNew_);
    if (!added) return 0;
    const std::size_t n = search_.pairs().size();
    hist_.resize(n - added), axis_.resize(n - added, 6);
    newHist_.resize(n), newAxis_.resize(n);
    for (std::size_t k = 0, old = 0; k < n; ++k) {
      if (isNew_[k]) newHist_[k] = Spring{}, newAxis_[k] = 6;
      else newHist_[k] = hist_[old], newAxis_[k] = axis_[old], ++old;
    }
    hist_.swap(newHist_), axis_.swap(newAxis_);
    return added;
  }
  const ContactSearch& search() const { return search_; }
  const std::vector<ContactPair>& pairs() const { return search_.pairs(); }
  template <class Ar>
  void archive(Ar& ar) {  // checkpoint and restart: the search, the pairs' history (parameters: the options)
    ar(search_, old_, hist_, newHist_, box_, area_, axis_);
  }

  // Several ranks (partition.hpp): the pairs whose first element is flagged are this rank's to
  // book: the friction dissipated (ContactStep::dissipation), the springs' and overlaps' energies
  // (forces with energy, potentialEnergy) count only those. Empty (the default): every pair. The
  // forces themselves are not affected.
  void setBooked(std::vector<std::uint8_t> elements) { booked_ = std::move(elements); }

  // Runs the broad phase if the search rule asks for it (or always, if force); carries the
  // friction history of the pairs that remain. True if it searched.
  bool update(const std::int32_t* candidates, std::size_t nc, const std::int32_t* conn, const double* x,
              ContactExcludedFn excluded = nullptr, const void* ctx = nullptr, bool force = false) {
    if (!force && !search_.needsSearch(x)) return false;
    old_.assign(search_.pairs().begin(), search_.pairs().end());
    search_.search(candidates, nc, conn, x, excluded, ctx);
    const auto& P = search_.pairs();
    axis_.assign(P.size(), 6);  // no separating axis known for the new list
    newHist_.assign(P.size(), Spring{});
    if (par_.friction > 0 && !hist_.empty()) {  // merge of two sorted lists
      std::size_t i = 0;
      for (std::size_t k = 0; k < P.size() && i < old_.size(); ++k) {
        while (i < old_.size() && old_[i] < P[k]) ++i;
        if (i < old_.size() && old_[i] == P[k]) newHist_[k] = hist_[i];
      }
    }
    hist_.swap(newHist_);
    return true;
  }

  // Adds the contact forces at positions x to f. v dt is the displacement since the last call
  // (friction); dt = 0 adds no slip. energy: also sum the pairs' W_AB (costs a polygon clip).
  ContactStep forces(const std::int32_t* conn, const double* x, const double* v, double dt, double* f,
                     bool energy = false) {
    ContactStep st;
    // The sums run in locals: st is the caller's return slot, which f might alias, so sums kept
    // in it would be stored and reloaded for every pair (a chain through memory).
    std::size_t touching = 0;
    double dissipation = 0, tangentialEnergy = 0, normalEnergy = 0;
    const auto& P = search_.pairs();
    hist_.resize(P.size());
    axis_.resize(P.size(), 6);  // (reset to none by a search)
    st.pairs = P.size();
    const double pc = par_.penalty, mu = par_.friction, kt = par_.tangentialStiffness();
    // Exact boxes first: most pairs of the buffered list do not touch. Each member's box (and
    // twice its area, with the inverse) is computed once per call, in the members' order, so the
    // test of a pair reads two boxes instead of gathering its six nodes (a pair's nodes are
    // gathered only when the boxes overlap), and no pair divides by an area.
    const auto& members = search_.members();
    box_.resize(4 * static_cast<std::size_t>(search_.maxMember() + 1));  // no reallocation once grown
    area_.resize(2 * static_cast<std::size_t>(search_.maxMember() + 1));
    for (const std::int32_t e : members) {
      const std::int32_t* n = conn + 3 * e;
      const double x0 = x[2 * n[0]], x1 = x[2 * n[1]], x2 = x[2 * n[2]];
      const double y0 = x[2 * n[0] + 1], y1 = x[2 * n[1] + 1], y2 = x[2 * n[2] + 1];
      double* B = &box_[4 * e];
      B[0] = std::min(std::min(x0, x1), x2), B[1] = std::max(std::max(x0, x1), x2);
      B[2] = std::min(std::min(y0, y1), y2), B[3] = std::max(std::max(y0, y1), y2);
      const double t[6] = {x0, y0, x1, y1, x2, y2};
      const double A2 = contact_detail::TwiceArea(t);
      area_[2 * e] = A2, area_[2 * e + 1] = A2 > 0 ? 1.0 / A2 : 0.0;
    }
    // A pair that stops touching releases its spring (booked as dissipated); most have none.
    auto books = [&](std::size_t k) { return booked_.empty() || booked_[P[k].a]; };
    auto release = [&](std::size_t k) {
      Spring& h = hist_[k];
      if (h.ux != 0 || h.uy != 0) {
        const double d = releaseSpring(h, kt);
        if (books(k)) dissipation += d;
      }
    };
    // A pair that touches: its friction and the scatter of its forces into f.
    auto touched = [&](std::size_t k, const double* a, const double* b, const std::int32_t* na, const std::int32_t* nb,
                       double A2a, double A2b, double invA2a, double invA2b, double* fa, double* fb,
                       const contact_detail::Accumulator& acc) {
      ++touching;
      const bool booked = books(k);
      if (energy && booked) normalEnergy += ContactPairPotential(a, b, pc);
      const double Fn = std::sqrt(acc.rx * acc.rx + acc.ry * acc.ry);
      if (mu > 0 && Fn > 0 && acc.w > 0 && A2a > 0 && A2b > 0) {
        const double invFn = 1.0 / Fn, invW = 1.0 / acc.w;  // two divisions, not four
        const double nx = acc.rx * invFn, ny = acc.ry * invFn, tx = -ny, ty = nx;
        const double px = acc.wx * invW, py = acc.wy * invW;
        double wa[3], wb[3];
        contact_detail::Barycentric(a, invA2a, px, py, wa);
        contact_detail::Barycentric(b, invA2b, px, py, wb);
        double vt = 0;
        for (int q = 0; q < 3; ++q)
          vt += wa[q] * (v[2 * na[q]] * tx + v[2 * na[q] + 1] * ty) - wb[q] * (v[2 * nb[q]] * tx + v[2 * nb[q] + 1] * ty);
        const double u0 = hist_[k].ux * tx + hist_[k].uy * ty;
        double us = u0 + vt * dt;
        const double cap = mu * Fn;
        if (kt * std::fabs(us) > cap) {  // slip: back to the cap
          // Dissipated: the work of the pair's force over this step's slip minus the spring's
          // gain. The central-difference update does the work of the mean of the forces before
          // and after the step, -k_t (u0 + uc)/2 per unit of slip (us - u0), so the step
          // dissipates k_t (u0 + uc)(us - u0)/2 - k_t (uc^2 - u0^2)/2 = k_t (u0 + uc)(us - uc)/2:
          // mu |F_n| times the slip while the pair slides at a steady cap (u0 = uc), and what
          // the integrator does, not the continuum's slider, at the first slip of a pair, when
          // the cap falls, and at a reversal (counted as mu |F_n| x slip the booking missed up
          // to 5 % of the friction work in an impact test, Fracture.ElementOnTheZoneEdge...).
          const double uc = std::copysign(cap / kt, us);
          if (booked) dissipation += 0.5 * kt * (u0 + uc) * (us - uc);
          us = uc;
        }
        hist_[k].ux = us * tx, hist_[k].uy = us * ty;
        if (booked) tangentialEnergy += 0.5 * kt * us * us;
        const double Fx = -kt * us * tx, Fy = -kt * us * ty;  // on a, at the contact point
        for (int q = 0; q < 3; ++q) {
          fa[2 * q] += wa[q] * Fx, fa[2 * q + 1] += wa[q] * Fy;
          fb[2 * q] -= wb[q] * Fx, fb[2 * q + 1] -= wb[q] * Fy;
        }
      } else {
        release(k);
      }
      for (int q = 0; q < 3; ++q) {
        f[2 * na[q]] += fa[2 * q], f[2 * na[q] + 1] += fa[2 * q + 1];
        f[2 * nb[q]] += fb[2 * q], f[2 * nb[q] + 1] += fb[2 * q + 1];
      }
    };
    // The narrow phase runs in chunks of the list, in three passes: (1) the exact box and the
    // separating-axis tests, the edges of the pairs that overlap written out in structure-of-arrays
    // form; (2) their clipping and integrals in vector lanes (EdgeIntegralsBatch); (3) in the
    // list's order, the edge forces, friction and the scatter into f. Pass 3 does what PairForces
    // does pair by pair, with the same operations in the same order: the same bits.
    if constexpr (kBatchedNarrowPhase) {
      const std::size_t chunk = kChunk;
      slot_.resize(chunk), overlap_.resize(chunk);
      for (auto* col : {&ea0_, &ea1_, &ea2_, &eb0_, &eb1_, &eb2_, &eq_, &em_}) col->resize(6 * chunk);
      for (std::size_t k0 = 0; k0 < P.size(); k0 += chunk) {
        const std::size_t k1 = std::min(P.size(), k0 + chunk);
        std::size_t no = 0, ne = 0;
        auto addEdges = [&](const double (*l)[3]) {
          for (int v = 0; v < 3; ++v, ++ne) {
            const double* s0 = l[v];
            const double* s1 = l[v == 2 ? 0 : v + 1];
            ea0_[ne] = s0[0], ea1_[ne] = s0[1], ea2_[ne] = s0[2];
            eb0_[ne] = s1[0], eb1_[ne] = s1[1], eb2_[ne] = s1[2];
          }
        };
        for (std::size_t k = k0; k < k1; ++k) {
          slot_[k - k0] = -1;
          const double* Ba = &box_[4 * P[k].a];
          const double* Bb = &box_[4 * P[k].b];
          if (Ba[1] < Bb[0] || Bb[1] < Ba[0] || Ba[3] < Bb[2] || Bb[3] < Ba[2]) continue;
          Overlap& o = overlap_[no];
          const std::int32_t* na = conn + 3 * P[k].a;
          const std::int32_t* nb = conn + 3 * P[k].b;
          for (int q = 0; q < 3; ++q) {
            o.a[2 * q] = x[2 * na[q]], o.a[2 * q + 1] = x[2 * na[q] + 1];
            o.b[2 * q] = x[2 * nb[q]], o.b[2 * q + 1] = x[2 * nb[q] + 1];
          }
          const double A2a = area_[2 * P[k].a], A2b = area_[2 * P[k].b];
          if (contact_detail::PairSeparated(o.a, o.b, A2a, A2b, area_[2 * P[k].a + 1], area_[2 * P[k].b + 1], o.la, o.lb,
                                            axis_[k]))
            continue;
          o.edge = ne;
          if (A2b > 0) addEdges(o.la);
          if (A2a > 0) addEdges(o.lb);
          slot_[k - k0] = static_cast<std::int32_t>(no++);
        }
        contact_detail::EdgeIntegralsBatch(ne, ea0_.data(), ea1_.data(), ea2_.data(), eb0_.data(), eb1_.data(),
                                           eb2_.data(), eq_.data(), em_.data());
        for (std::size_t k = k0; k < k1; ++k) {
          if (slot_[k - k0] < 0) {
            release(k);
            continue;
          }
          const Overlap& o = overlap_[slot_[k - k0]];
          const double* a = o.a;
          const double* b = o.b;
          const std::int32_t* na = conn + 3 * P[k].a;
          const std::int32_t* nb = conn + 3 * P[k].b;
          const double A2a = area_[2 * P[k].a], A2b = area_[2 * P[k].b];
          const double invA2a = area_[2 * P[k].a + 1], invA2b = area_[2 * P[k].b + 1];
          double fa[6] = {0, 0, 0, 0, 0, 0}, fb[6] = {0, 0, 0, 0, 0, 0};
          contact_detail::Accumulator acc;  // the resultant and contact point: only friction needs them
          contact_detail::Accumulator* accp = mu > 0 ? &acc : nullptr;
          bool any = false;
          std::size_t e = o.edge;
          auto oneWay = [&](const double* c, const double (*l)[3], double* fc, double* ft, double sign) {
            for (int v = 0; v < 3; ++v, ++e) {
              if (!(eq_[e] > 0)) continue;
              const int w = v == 2 ? 0 : v + 1;
              contact_detail::EdgeForce(c, v, w, l[v], l[w], eq_[e], em_[e], pc, fc, ft, sign, accp);
              any = true;
            }
          };
          if (A2b > 0) oneWay(a, o.la, fa, fb, +1.0);
          if (A2a > 0) oneWay(b, o.lb, fb, fa, -1.0);
          if (!any) {
            release(k);
            continue;
          }
          touched(k, a, b, na, nb, A2a, A2b, invA2a, invA2b, fa, fb, acc);
        }
      }
    } else {  // one pair at a time (PairForces): the same bits
      for (std::size_t k = 0; k < P.size(); ++k) {
        const double* Ba = &box_[4 * P[k].a];
        const double* Bb = &box_[4 * P[k].b];
        if (Ba[1] < Bb[0] || Bb[1] < Ba[0] || Ba[3] < Bb[2] || Bb[3] < Ba[2]) {
          release(k);
          continue;
        }
        const std::int32_t* na = conn + 3 * P[k].a;
        const std::int32_t* nb = conn + 3 * P[k].b;
        double a[6], b[6];
        for (int q = 0; q < 3; ++q) {
          a[2 * q] = x[2 * na[q]], a[2 * q + 1] = x[2 * na[q] + 1];
          b[2 * q] = x[2 * nb[q]], b[2 * q + 1] = x[2 * nb[q] + 1];
        }
        double fa[6] = {0, 0, 0, 0, 0, 0}, fb[6] = {0, 0, 0, 0, 0, 0};
        const double A2a = area_[2 * P[k].a], A2b = area_[2 * P[k].b];
        const double invA2a = area_[2 * P[k].a + 1], invA2b = area_[2 * P[k].b + 1];
        contact_detail::Accumulator acc;
        if (!contact_detail::PairForces(a, b, A2a, A2b, invA2a, invA2b, pc, fa, fb, mu > 0 ? &acc : nullptr, axis_[k])) {
          release(k);
          continue;
        }
        touched(k, a, b, na, nb, A2a, A2b, invA2a, invA2b, fa, fb, acc);
      }
    }
    st.touching = touching, st.dissipation = dissipation;
    st.tangentialEnergy = tangentialEnergy, st.normalEnergy = normalEnergy;
    return st;
  }

  // Elastic energy at x without touching the history: sum of W_AB plus the stored springs. The
  // polygon clip of W_AB runs only for the pairs that overlap: a pair whose boxes are apart, or
  // which the separating-axis test (the forces' own) finds apart, has no common area. Most pairs
  // in the list are apart, and the clip costs several times a pair's force.
  double potentialEnergy(const std::int32_t* conn, const double* x) const {
    double W = 0;
    const auto& P = search_.pairs();
    const double kt = par_.tangentialStiffness();
    for (std::size_t k = 0; k < P.size(); ++k) {
      if (!booked_.empty() && !booked_[P[k].a]) continue;
      W += overlapPotential(conn, x, P[k]);
      if (k < hist_.size()) W += 0.5 * kt * (hist_[k].ux * hist_[k].ux + hist_[k].uy * hist_[k].uy);
    }
    return W;
  }

 private:
  std::vector<std::uint8_t> booked_;  // setBooked (empty: every pair)
  double overlapPotential(const std::int32_t* conn, const double* x, const ContactPair& p) const {
    double a[6], b[6];
    for (int q = 0; q < 3; ++q) {
      const std::int32_t i = conn[3 * p.a + q], j = conn[3 * p.b + q];
      a[2 * q] = x[2 * i], a[2 * q + 1] = x[2 * i + 1], b[2 * q] = x[2 * j], b[2 * q + 1] = x[2 * j + 1];
    }
    if (std::max(std::max(a[0], a[2]), a[4]) < std::min(std::min(b[0], b[2]), b[4]) ||
        std::max(std::max(b[0], b[2]), b[4]) < std::min(std::min(a[0], a[2]), a[4]) ||
        std::max(std::max(a[1], a[3]), a[5]) < std::min(std::min(b[1], b[3]), b[5]) ||
        std::max(std::max(b[1], b[3]), b[5]) < std::min(std::min(a[1], a[3]), a[5]))
      return 0.0;
    const double A2a = contact_detail::TwiceArea(a), A2b = contact_detail::TwiceArea(b);
    double la[3][3], lb[3][3];
    std::uint8_t axis = 6;
    if (contact_detail::PairSeparated(a, b, A2a, A2b, A2a > 0 ? 1.0 / A2a : 0.0, A2b > 0 ? 1.0 / A2b : 0.0, la, lb,
                                      axis))
      return 0.0;
    return ContactPairPotential(a, b, par_.penalty);
  }

  struct Spring {
    double ux = 0, uy = 0;  // stick spring: relative tangential displacement of a against b
  };
  // A pair that stops touching loses its stick spring: its energy k u^2 / 2 (part of the stored
  // contact energy until now) is dissipated, so the ledger keeps it.
  static double releaseSpring(Spring& s, double kt) {
    const double W = 0.5 * kt * (s.ux * s.ux + s.uy * s.uy);
    s = Spring{};
    return W;
  }
  ContactParameters par_;
  ContactSearch search_;
  std::vector<ContactPair> old_;
  std::vector<Spring> hist_, newHist_;
  std::vector<double> box_;   // per element index: the exact box at the last forces() call
  std::vector<double> area_;  // per element index: twice its area there, and the inverse (0 if <= 0)
  std::vector<std::uint8_t> axis_;  // per pair: the separating axis of its last test (PairForces)
  std::vector<std::uint8_t> isNew_, newAxis_;  // readmit's scratch
  // forces()'s scratch (not state): per chunk of the pair list, each pair's slot among the
  // overlapping ones (-1: apart), their coordinates and barycentrics, and their edges in columns.
  static constexpr std::size_t kChunk = 128;
  // The batch pays where a vector holds 4 or more doubles: on a target with no AVX (2 lanes) every
  // edge doing the whole clipping cost 1.20-1.27 times the one-pair path (contact_bench), so that
  // path runs there. Both give the same bits (ContactForce.ChunkedNarrowPhaseEqualsPairByPairBitForBit).
#if defined(__AVX__)
  static constexpr bool kBatchedNarrowPhase = true;
#else
  static constexpr bool kBatchedNarrowPhase = false;
#endif
  struct Overlap {
    double a[6], b[6], la[3][3], lb[3][3];
    std::size_t edge;  // the first of its edges in the columns
  };
  std::vector<std::int32_t> slot_;
  std::vector<Overlap> overlap_;
  std::vector<double> ea0_, ea1_, ea2_, eb0_, eb1_, eb2_, eq_, em_;
};

}  // namespace breakout::fdem
