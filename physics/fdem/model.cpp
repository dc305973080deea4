#include "physics/fdem/model.hpp"

#include <petscdmplex.h>

#include <algorithm>
#include <cmath>

namespace breakout::fdem {

namespace {
const std::vector<BoundarySegment> kNoSegments;
const std::vector<std::int32_t> kNoNodes;
}  // namespace

const std::vector<BoundarySegment>& FdemMesh::segmentsOf(const std::string& label) const {
  for (const auto& [name, s] : segments)
    if (name == label) return s;
  return kNoSegments;
}

const std::vector<std::int32_t>& FdemMesh::nodesOf(const std::string& label) const {
  for (const auto& [name, n] : labelNodes)
    if (name == label) return n;
  return kNoNodes;
}

namespace {

// The mesh's cells, edges and vertices as DMPlex point ranges [start, end).
struct Strata {
  PetscInt cStart, cEnd, eStart, eEnd, vStart, vEnd;
};

PetscErrorCode GetStrata(DM dm, Strata& s) {
  PetscFunctionBeginUser;
  PetscCall(DMPlexGetHeightStratum(dm, 0, &s.cStart, &s.cEnd));
  PetscCall(DMPlexGetHeightStratum(dm, 1, &s.eStart, &s.eEnd));
  PetscCall(DMPlexGetDepthStratum(dm, 0, &s.vStart, &s.vEnd));
  PetscFunctionReturn(0);
}

// Position of vertex v in element c's counter-clockwise vertices (-1 if not there).
int LocalIndex(const std::vector<PetscInt>& ccw, PetscInt c, PetscInt v) {
  for (int k = 0; k < 3; ++k)
    if (ccw[3 * c + k] == v) return k;
  return -1;
}

double CellArea(const double* X, const std::vector<PetscInt>& ccw, PetscInt c) {
  const PetscInt* v = &ccw[3 * c];
  return 0.5 * ((X[2 * v[1]] - X[2 * v[0]]) * (X[2 * v[2] + 1] - X[2 * v[0] + 1]) -
                (X[2 * v[2]] - X[2 * v[0]]) * (X[2 * v[1] + 1] - X[2 * v[0] + 1]));
}

// Each element's vertices counter-clockwise (ccw, 3 per element), and its zone.
void OrientAndZone(const Mesh& mesh, PetscInt nc, double fractureRadius, std::vector<PetscInt>& ccw, FdemMesh& out) {
  const double* X = mesh.vertexXY.data();
  out.fractureZone.resize(nc);
  ccw.resize(3 * nc);
  for (PetscInt c = 0; c < nc; ++c) {
    PetscInt v[3] = {mesh.cellVertices[3 * c], mesh.cellVertices[3 * c + 1], mesh.cellVertices[3 * c + 2]};
    const double det = (X[2 * v[1]] - X[2 * v[0]]) * (X[2 * v[2] + 1] - X[2 * v[0] + 1]) -
                       (X[2 * v[2]] - X[2 * v[0]]) * (X[2 * v[1] + 1] - X[2 * v[0] + 1]);
    if (det < 0) std::swap(v[1], v[2]);
    std::copy(v, v + 3, &ccw[3 * c]);
    const double cx = (X[2 * v[0]] + X[2 * v[1]] + X[2 * v[2]]) / 3, cy = (X[2 * v[0] + 1] + X[2 * v[1] + 1] + X[2 * v[2] + 1]) / 3;
    out.fractureZone[c] = fractureRadius < 0 || std::hypot(cx, cy) < fractureRadius;
  }
}

// Nodes: one shared node per vertex of the continuum zone, three own nodes per fracture-zone
// element (every element, split everywhere). elementNode[3c + k] is the node of element c at its
// k-th (ccw) vertex.
void NumberNodes(const double* X, PetscInt nc, PetscInt nv, const std::vector<PetscInt>& ccw, bool splitEverywhere,
                 FdemMesh& out, std::vector<std::int32_t>& elementNode) {
  std::vector<std::int32_t> shared(nv, -1);
  elementNode.assign(3 * nc, -1);
  auto newNode = [&](PetscInt v) {
    out.x0.push_back(X[2 * v]);
    out.x0.push_back(X[2 * v + 1]);
    out.nodeVertex.push_back(static_cast<std::int32_t>(v));
    return static_cast<std::int32_t>(out.nodeVertex.size() - 1);
  };
  // Split everywhere with a continuum left (the zone's growth): the continuum's copies at a vertex
  // move as one node, led by the first of them (FdemSystem), so each vertex's first continuum copy
  // is numbered first, in the order the fixed-zone model numbers its shared nodes, and every other
  // copy after them, element by element. The step then moves a contiguous block of leaders and the
  // zone's copies, and skips the followers, as a mesh with shared nodes would.
  const bool leadersFirst = splitEverywhere && std::find(out.fractureZone.begin(), out.fractureZone.end(), 0) !=
                                                   out.fractureZone.end();
  if (leadersFirst)
    for (PetscInt c = 0; c < nc; ++c)
      for (int k = 0; k < 3 && !out.fractureZone[c]; ++k) {
        const PetscInt v = ccw[3 * c + k];
        if (shared[v] < 0) shared[v] = elementNode[3 * c + k] = newNode(v);
      }
  for (PetscInt c = 0; c < nc; ++c)
    for (int k = 0; k < 3; ++k) {
      const PetscInt v = ccw[3 * c + k];
      if (leadersFirst) {
        if (elementNode[3 * c + k] < 0) elementNode[3 * c + k] = newNode(v);
      } else if (out.fractureZone[c] || splitEverywhere) {
        elementNode[3 * c + k] = newNode(v);
      } else {
        if (shared[v] < 0) shared[v] = newNode(v);
        elementNode[3 * c + k] = shared[v];
      }
    }
}

// Joints on the interior edges that touch the fracture zone (every interior edge, split everywhere).
PetscErrorCode AddJoints(const Mesh& mesh, const Strata& st, const std::vector<PetscInt>& ccw,
                         const std::vector<std::int32_t>& elementNode, bool splitEverywhere, FdemMesh& out) {
  DM dm = mesh.dm;
  const PetscInt cStart = st.cStart, eStart = st.eStart, eEnd = st.eEnd, vStart = st.vStart;
  PetscFunctionBeginUser;
  const double* X = mesh.vertexXY.data();
  for (PetscInt e = eStart; e < eEnd; ++e) {
    PetscInt ns;
    const PetscInt *support, *cone;
    PetscCall(DMPlexGetSupportSize(dm, e, &ns));
    if (ns != 2) continue;
    PetscCall(DMPlexGetSupport(dm, e, &support));
    PetscCall(DMPlexGetCone(dm, e, &cone));
    const PetscInt c1 = support[0] - cStart, c2 = support[1] - cStart;
    if (!out.fractureZone[c1] && !out.fractureZone[c2] && !splitEverywhere) continue;
    PetscInt va = cone[0] - vStart, vb = cone[1] - vStart;
    int ka = LocalIndex(ccw, c1, va), kb = LocalIndex(ccw, c1, vb);
    if ((ka + 1) % 3 != kb) std::swap(va, vb), std::swap(ka, kb);  // a -> b counter-clockwise in c1
    const double h = 0.5 * (std::sqrt(2 * CellArea(X, ccw, c1)) + std::sqrt(2 * CellArea(X, ccw, c2)));
    out.joints.push_back({elementNode[3 * c1 + ka], elementNode[3 * c1 + kb], elementNode[3 * c2 + LocalIndex(ccw, c2, va)],
                          elementNode[3 * c2 + LocalIndex(ccw, c2, vb)], h});
    out.jointElements.push_back(static_cast<std::int32_t>(c1));
    out.jointElements.push_back(static_cast<std::int32_t>(c2));
  }
  PetscFunctionReturn(0);
}

// Per label: its boundary segments (edges on one element) and every node at its vertices.
PetscErrorCode AddLabelSets(const Mesh& mesh, const Strata& st, const std::vector<std::string>& labels,
                            const std::vector<PetscInt>& ccw, const std::vector<std::int32_t>& elementNode,
                            FdemMesh& out) {
  DM dm = mesh.dm;
  const PetscInt cStart = st.cStart, eStart = st.eStart, eEnd = st.eEnd, vStart = st.vStart, vEnd = st.vEnd;
  PetscFunctionBeginUser;
  const PetscInt nv = vEnd - vStart;
  // Vertex -> nodes (CSR).
  std::vector<std::int32_t> first(nv + 1, 0), list(out.nodes());
  for (std::int32_t v : out.nodeVertex) ++first[v + 1];
  for (PetscInt v = 0; v < nv; ++v) first[v + 1] += first[v];
  {
    std::vector<std::int32_t> fill(first.begin(), first.end() - 1);
    for (std::size_t n = 0; n < out.nodes(); ++n) list[fill[out.nodeVertex[n]]++] = static_cast<std::int32_t>(n);
  }
  for (const auto& name : labels) {
    DMLabel label;
    PetscCall(DMGetLabel(dm, name.c_str(), &label));
    std::vector<BoundarySegment> segs;
    std::vector<std::uint8_t> onLabel(nv, 0);
    for (PetscInt e = eStart; e < eEnd; ++e) {
      PetscInt value;
      PetscCall(DMLabelGetValue(label, e, &value));
      if (value < 0) continue;
      PetscInt ns;
      const PetscInt *support, *cone;
      PetscCall(DMPlexGetCone(dm, e, &cone));
      onLabel[cone[0] - vStart] = onLabel[cone[1] - vStart] = 1;
      PetscCall(DMPlexGetSupportSize(dm, e, &ns));
      if (ns != 1) continue;  // an interior edge in a boundary label carries no traction
      PetscCall(DMPlexGetSupport(dm, e, &support));
      const PetscInt c = support[0] - cStart;
      int ka = LocalIndex(ccw, c, cone[0] - vStart), kb = LocalIndex(ccw, c, cone[1] - vStart);
      if ((ka + 1) % 3 != kb) std::swap(ka, kb);
      segs.push_back({elementNode[3 * c + ka], elementNode[3 * c + kb], static_cast<std::int32_t>(c)});
    }
    for (PetscInt v = vStart; v < vEnd; ++v) {
      PetscInt value;
      PetscCall(DMLabelGetValue(label, v, &value));
      if (value >= 0) onLabel[v - vStart] = 1;
    }
    std::vector<std::int32_t> nodes;
    for (PetscInt v = 0; v < nv; ++v)
      if (onLabel[v])
        for (std::int32_t i = first[v]; i < first[v + 1]; ++i) nodes.push_back(list[i]);
    out.segments.emplace_back(name, std::move(segs));
    out.labelNodes.emplace_back(name, std::move(nodes));
  }
  PetscFunctionReturn(0);
}

}  // namespace

PetscErrorCode BuildFdemMesh(const Mesh& mesh, double fractureRadius, const std::vector<std::string>& labels,
                             FdemMesh& out, bool splitEverywhere) {
  DM dm = mesh.dm;
  MPI_Comm comm = PetscObjectComm((PetscObject)dm);
  PetscMPIInt size;
  Strata st;
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_size(comm, &size));
  PetscCheck(size == 1, comm, PETSC_ERR_SUP,
             "the FDEM mechanics runs on one rank in this version (got %d ranks); use -mech fe for the parallel "
             "static solve",
             size);
  PetscCheck(mesh.geometryOrder == 1, comm, PETSC_ERR_USER_INPUT,
             "the FDEM triangles are straight: use -mesh_order 1 (got curved cells of order %d)", mesh.geometryOrder);
  for (const auto& l : labels) PetscCall(RequireLabel(mesh, l, "a mechanical load or constraint"));
  PetscCall(GetStrata(dm, st));
  out = FdemMesh{};
  out.splitEverywhere = splitEverywhere;
  std::vector<PetscInt> ccw;
  std::vector<std::int32_t> elementNode;
  OrientAndZone(mesh, st.cEnd - st.cStart, fractureRadius, ccw, out);
  NumberNodes(mesh.vertexXY.data(), st.cEnd - st.cStart, st.vEnd - st.vStart, ccw, splitEverywhere, out, elementNode);
  out.triangles = elementNode;
  PetscCall(AddJoints(mesh, st, ccw, elementNode, splitEverywhere, out));
  PetscCall(AddLabelSets(mesh, st, labels, ccw, elementNode, out));
  PetscFunctionReturn(0);
}

}  // namespace breakout::fdem
