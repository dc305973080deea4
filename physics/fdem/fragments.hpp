// Fragments: the pieces the fracture has cut loose from the rock (issue 18, item 3).
//
// Two elements belong to one piece when an unbroken joint holds them (a joint not fully broken,
// JointState::broken != 3), or when they share a node (the bonded continuum; tied copies count as
// one node). The pieces are the connected components of that graph (a union-find). The rock is
// every piece that holds an anchored element (outside the fracture zone, with a fixed node, or on
// the confined outer boundary: a crack across the whole specimen does not make its smaller side a
// fragment), or, where nothing is anchored, the largest piece by area: a fragment is any other
// piece still in place. Removed elements belong to none.
//
// "Produced", by transport: a fragment is produced when at least half of its area (its elements
// by their current centroids) is inside the hole (|x - centre| < R_w). It got there by the
// seepage force -alpha grad p, which pushes a loose piece at the wall into the hole (the pore
// pressure rises away from it), and by its own dynamics (stress release, contact); in the
// laboratory the flow through the hole then carries it out. The rule names no element size: a
// fragment of any size counts once half of it has crossed the wall, and only a fragment counts,
// never an element still held by the rock. (Its centre of mass would not do: a ring or a long
// curved slab cut loose at the wall has its centre in the hole before it moves.) The report's
// removal circle (an element whose centroid enters a circle of diameter d_r < 2 R_w) is the other
// definition (FdemSystem::removeElementsWithin).
#pragma once
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace breakout::fdem {

// The mesh and state the search reads: plain arrays, the system's own (FdemSystem::fragments).
struct FragmentInput {
  std::size_t elements = 0, nodes = 0, joints = 0;
  const std::int32_t* triangles = nullptr;      // 3 node ids per element
  const std::int32_t* jointElements = nullptr;  // 2 per joint
  const std::uint8_t* jointBroken = nullptr;    // per joint: 3 fully broken
  const std::uint8_t* removed = nullptr;        // per element
  const std::uint8_t* anchored = nullptr;       // per element: part of the rock whatever its joints
  const std::int32_t* nodeKey = nullptr;        // per node: the node it moves with (tied copies), or null
  const double* area = nullptr;                 // per element, reference [m^2] (mass / rho)
  const double* x = nullptr;                    // current positions, 2 per node
  const double* v = nullptr;                    // current velocities, 2 per node
};

// The fragments at one instant. Fragment f holds elements[start[f] .. start[f + 1]).
struct FragmentCensus {
  std::vector<std::int32_t> start{0}, elements;
  std::vector<double> area, cx, cy, vx, vy;  // per fragment: area, centre of mass, its velocity
  std::size_t rockElements = 0;              // elements of the rock (every piece that is not a fragment)
  std::size_t count() const { return area.size(); }
  double speed(std::size_t f) const { return std::hypot(vx[f], vy[f]); }
};

// The scratch the search reuses from call to call (no allocation once sized).
struct FragmentScratch {
  std::vector<std::int32_t> parent, nodeOwner, fragmentOf, count;
  std::vector<double> pieceArea;
  std::vector<std::uint8_t> rock;
};

// Fills `census` from the state (see the file's comment for the rules).
inline void FindFragments(const FragmentInput& in, FragmentCensus& census, FragmentScratch& s) {
  const std::size_t ne = in.elements;
  s.parent.resize(ne);
  for (std::size_t e = 0; e < ne; ++e) s.parent[e] = static_cast<std::int32_t>(e);
  auto root = [&](std::int32_t i) {
    while (s.parent[i] != i) i = s.parent[i] = s.parent[s.parent[i]];
    return i;
  };
  auto unite = [&](std::int32_t a, std::int32_t b) {
    a = root(a), b = root(b);
    if (a != b) s.parent[std::max(a, b)] = std::min(a, b);
  };
  // Shared (or tied) nodes.
  s.nodeOwner.assign(in.nodes, -1);
  for (std::size_t e = 0; e < ne; ++e) {
    if (in.removed[e]) continue;
    for (int k = 0; k < 3; ++k) {
      std::int32_t n = in.triangles[3 * e + k];
      if (in.nodeKey) n = in.nodeKey[n];
      if (s.nodeOwner[n] < 0)
        s.nodeOwner[n] = static_cast<std::int32_t>(e);
      else
        unite(s.nodeOwner[n], static_cast<std::int32_t>(e));
    }
  }
  // Unbroken joints.
  for (std::size_t j = 0; j < in.joints; ++j) {
    const std::int32_t a = in.jointElements[2 * j], b = in.jointElements[2 * j + 1];
    if (in.jointBroken[j] == 3 || a < 0 || b < 0 || in.removed[a] || in.removed[b]) continue;
    unite(a, b);
  }
  // The rock: anchored pieces and the largest.
  s.pieceArea.assign(ne, 0.0);
  s.rock.assign(ne, 0);
  std::int32_t largest = -1;
  bool anyAnchored = false;
  for (std::size_t e = 0; e < ne; ++e) {
    if (in.removed[e]) continue;
    const std::int32_t r = root(static_cast<std::int32_t>(e));
    s.pieceArea[r] += in.area[e];
    if (in.anchored && in.anchored[e]) s.rock[r] = 1, anyAnchored = true;
  }
  for (std::size_t e = 0; e < ne; ++e)
    if (!in.removed[e] && s.parent[e] == static_cast<std::int32_t>(e) && (largest < 0 || s.pieceArea[e] > s.pieceArea[largest]))
      largest = static_cast<std::int32_t>(e);
  if (largest >= 0 && !anyAnchored) s.rock[largest] = 1;  // nothing anchored: the largest piece is the rock
  // The fragments, numbered by their smallest element.
  census.start.assign(1, 0);
  census.elements.clear(), census.area.clear(), census.cx.clear(), census.cy.clear(), census.vx.clear(), census.vy.clear();
  census.rockElements = 0;
  s.fragmentOf.assign(ne, -1);
  std::vector<std::int32_t>& count = s.count;  // elements per fragment
  count.clear();
  for (std::size_t e = 0; e < ne; ++e) {
    if (in.removed[e]) continue;
    const std::int32_t r = root(static_cast<std::int32_t>(e));
    if (s.rock[r]) {
      ++census.rockElements;
      continue;
    }
    if (s.fragmentOf[r] < 0) {
      s.fragmentOf[r] = static_cast<std::int32_t>(census.area.size());
      census.area.push_back(0), census.cx.push_back(0), census.cy.push_back(0), census.vx.push_back(0), census.vy.push_back(0);
      count.push_back(0);
    }
    const std::int32_t f = s.fragmentOf[r];
    ++count[f];
    // The element's centre of mass and mean velocity (lumped masses: a third of its mass per node).
    const std::int32_t* t = &in.triangles[3 * e];
    double gx = 0, gy = 0, ux = 0, uy = 0;
    for (int k = 0; k < 3; ++k)
      gx += in.x[2 * t[k]] / 3, gy += in.x[2 * t[k] + 1] / 3, ux += in.v[2 * t[k]] / 3, uy += in.v[2 * t[k] + 1] / 3;
    const double A = in.area[e];
    census.area[f] += A, census.cx[f] += A * gx, census.cy[f] += A * gy, census.vx[f] += A * ux, census.vy[f] += A * uy;
  }
  const std::size_t nf = census.area.size();
  for (std::size_t f = 0; f < nf; ++f) {
    census.cx[f] /= census.area[f], census.cy[f] /= census.area[f];
    census.vx[f] /= census.area[f], census.vy[f] /= census.area[f];
    census.start.push_back(census.start.back() + count[f]);
  }
  census.elements.resize(census.start.back());
  for (std::size_t f = 0; f < nf; ++f) count[f] = census.start[f];
  for (std::size_t e = 0; e < ne; ++e) {
    if (in.removed[e]) continue;
    const std::int32_t r = root(static_cast<std::int32_t>(e));
    if (!s.rock[r]) census.elements[count[s.fragmentOf[r]]++] = static_cast<std::int32_t>(e);
  }
}

// The area of fragment f whose elements' current centroids lie within R of (x0, y0).
inline double FragmentAreaWithin(const FragmentInput& in, const FragmentCensus& c, std::size_t f, double x0, double y0,
                                 double R) {
  double inside = 0;
  for (std::int32_t i = c.start[f]; i < c.start[f + 1]; ++i) {
    const std::int32_t e = c.elements[i];
    const std::int32_t* t = &in.triangles[3 * e];
    const double gx = (in.x[2 * t[0]] + in.x[2 * t[1]] + in.x[2 * t[2]]) / 3 - x0;
    const double gy = (in.x[2 * t[0] + 1] + in.x[2 * t[1] + 1] + in.x[2 * t[2] + 1]) / 3 - y0;
    if (gx * gx + gy * gy < R * R) inside += in.area[e];
  }
  return inside;
}

// Is fragment f in the hole of radius R centred at (x0, y0): half of its area or more inside?
inline bool FragmentInHole(const FragmentInput& in, const FragmentCensus& c, std::size_t f, double x0, double y0,
                           double R) {
  return FragmentAreaWithin(in, c, f, x0, y0, R) >= 0.5 * c.area[f];
}

}  // namespace breakout::fdem
