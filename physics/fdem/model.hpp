// The FDEM discretisation built once from the DMPlex triangles (report 3.4, docs/design.md
// "Governing equations"):
//
//  * fracture zone (cells whose centroid lies within -fdem_fracture_radius of the hole centre,
//    or every cell): each triangle has its own three nodes, and every interior edge that touches
//    the zone carries a joint element between the two coincident edges;
//  * continuum zone (the other cells): triangles share the nodes of their vertices and carry no
//    joints, so a scene pays for joints only where rock can break.
//
// On the interface edge between the zones the joint ties the fracture-zone triangle's own nodes
// to the continuum's shared nodes, the same law as inside the zone: the interface is consistent
// (a uniform strain passes it unchanged, tested).
//
// Everything lives in contiguous arrays indexed by element, node or joint; the loops over them
// are in cst.hpp and joint.hpp. A rank's part of a partitioned mesh (partition.hpp) is an
// FdemMesh too, with its owned nodes first and its ghost nodes after them.
#pragma once
#include <petscsys.h>

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "breakout/mesh.hpp"
#include "physics/fdem/cst.hpp"
#include "physics/fdem/joint.hpp"

namespace breakout::fdem {

// A boundary edge of one element: its nodes a -> b counter-clockwise in that element, so the
// outward normal times the length is (y_b - y_a, -(x_b - x_a)).
struct BoundarySegment {
  std::int32_t a, b, element;
};

struct FdemMesh {
  std::vector<double> x0;                 // reference node positions, 2 per node
  std::vector<std::int32_t> triangles;    // 3 nodes per element, counter-clockwise
  std::vector<std::int32_t> nodeVertex;   // node -> local DMPlex vertex (v - vStart)
  std::vector<std::uint8_t> fractureZone; // per element: 1 in the fracture zone
  // Every element has its own nodes and every interior edge a joint, whatever the zone (the
  // zone's growth: the continuum's copies are tied, FdemSystem).
  bool splitEverywhere = false;
  std::vector<Joint> joints;
  std::vector<std::int32_t> jointElements;  // 2 per joint: the elements on either side
  // Per label asked for: the boundary segments (edges on one element) and every node on it.
  std::vector<std::pair<std::string, std::vector<BoundarySegment>>> segments;
  std::vector<std::pair<std::string, std::vector<std::int32_t>>> labelNodes;
  std::size_t elements() const { return triangles.size() / 3; }
  std::size_t nodes() const { return x0.size() / 2; }
  const std::vector<BoundarySegment>& segmentsOf(const std::string& label) const;
  const std::vector<std::int32_t>& nodesOf(const std::string& label) const;
};

// fractureRadius < 0: every cell in the fracture zone; 0: none (a bonded continuum); > 0: the
// cells with centroid radius below it. `labels`: the boundary labels whose segments and nodes the
// loads need (each must exist on the mesh). Serial: the FDEM runs on one rank in this version.
// splitEverywhere: the whole mesh's topology (own nodes, a joint on every interior edge) with the
// zone still given by fractureRadius (the zone's growth).
PetscErrorCode BuildFdemMesh(const Mesh& mesh, double fractureRadius, const std::vector<std::string>& labels,
                             FdemMesh& out, bool splitEverywhere = false);

}  // namespace breakout::fdem
