// The FDEM mesh split among ranks, owner computes with a full halo (partition.hpp).
#include "physics/fdem/partition.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <tuple>

namespace breakout::fdem {

namespace {

// The mesh vertex of every node (a mesh built by hand without one: every node its own vertex).
std::vector<std::int32_t> NodeVertices(const FdemMesh& mesh) {
  if (mesh.nodeVertex.size() == mesh.nodes()) return mesh.nodeVertex;
  std::vector<std::int32_t> v(mesh.nodes());
  std::iota(v.begin(), v.end(), 0);
  return v;
}

// Weighted recursive coordinate bisection of the elements [first, last) of `order` into `parts`
// parts numbered from `part0`: cut across the longer extent of their centroids where the cost to
// one side reaches its parts' share, and recurse. Ties in the coordinate fall to the element
// index, so the cut is a function of the mesh alone.
void Bisect(std::vector<std::int32_t>& order, std::size_t first, std::size_t last, int part0, int parts,
            const std::vector<double>& centroid, const std::vector<long>& cost, std::vector<int>& owner) {
  if (parts == 1 || last - first <= 1) {
    for (std::size_t i = first; i < last; ++i) owner[order[i]] = part0;
    return;
  }
  double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
  long total = 0;
  for (std::size_t i = first; i < last; ++i)
    for (int k = 0; k < 2; ++k) {
      lo[k] = std::min(lo[k], centroid[2 * order[i] + k]), hi[k] = std::max(hi[k], centroid[2 * order[i] + k]);
      if (k == 0) total += cost[order[i]];
    }
  const int axis = hi[1] - lo[1] > hi[0] - lo[0] ? 1 : 0;
  std::sort(order.begin() + first, order.begin() + last, [&](std::int32_t a, std::int32_t b) {
    const double ca = centroid[2 * a + axis], cb = centroid[2 * b + axis];
    return ca < cb || (ca == cb && a < b);
  });
  const int left = parts / 2;
  const double share = static_cast<double>(total) * left / parts;
  std::size_t cut = first;
  long below = 0;
  while (cut < last - 1 && below + cost[order[cut]] / 2.0 < share) below += cost[order[cut++]];
  Bisect(order, first, cut, part0, left, centroid, cost, owner);
  Bisect(order, cut, last, part0 + left, parts - left, centroid, cost, owner);
}

}  // namespace

PetscErrorCode PartitionElements(MPI_Comm comm, const FdemMesh& mesh, std::vector<int>& owner) {
  PetscFunctionBeginUser;
  int size;
  PetscCallMPI(MPI_Comm_size(comm, &size));
  const std::size_t ne = mesh.elements();
  owner.assign(ne, 0);
  if (size == 1 || ne == 0) PetscFunctionReturn(0);
  std::vector<double> centroid(2 * ne);
  for (std::size_t e = 0; e < ne; ++e)
    for (int k = 0; k < 2; ++k)
      centroid[2 * e + k] = (mesh.x0[2 * mesh.triangles[3 * e] + k] + mesh.x0[2 * mesh.triangles[3 * e + 1] + k] +
                             mesh.x0[2 * mesh.triangles[3 * e + 2] + k]) / 3;
  std::vector<long> cost(ne, kElementCost);
  for (const std::int32_t e : mesh.jointElements)
    if (e >= 0) cost[e] += kJointSideCost;
  std::vector<std::int32_t> order(ne);
  std::iota(order.begin(), order.end(), 0);
  Bisect(order, 0, ne, 0, size, centroid, cost, owner);
  PetscFunctionReturn(0);
}

FdemPartition::~FdemPartition() {
  if (ghosts) (void)PetscSFDestroy(&ghosts);
  if (nodeUnit != MPI_DATATYPE_NULL) MPI_Type_free(&nodeUnit);
}

PetscErrorCode BuildPartition(MPI_Comm comm, const FdemMesh& global, const std::vector<int>& owner, FdemPartition& part,
                              double contactReach) {
  PetscFunctionBeginUser;
  int rank, size;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscCallMPI(MPI_Comm_size(comm, &size));
  const std::size_t nn = global.nodes(), ne = global.elements(), nj = global.joints.size();
  PetscCheck(owner.size() == ne, comm, PETSC_ERR_ARG_SIZ, "BuildPartition: %zu owners for %zu elements", owner.size(), ne);
  part.comm = comm;
  {  // every rank must cut the same partition (the same mesh, the same owners)
    unsigned long h = 1469598103934665603ul;
    for (const int o : owner) h = (h ^ static_cast<unsigned long>(o)) * 1099511628211ul;
    for (const std::int32_t t : global.triangles) h = (h ^ static_cast<unsigned long>(t)) * 1099511628211ul;
    unsigned long lo = h, hi = h;
    PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &lo, 1, MPI_UNSIGNED_LONG, MPI_MIN, comm));
    PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &hi, 1, MPI_UNSIGNED_LONG, MPI_MAX, comm));
    PetscCheck(lo == hi, comm, PETSC_ERR_ARG_INCOMP, "BuildPartition: the ranks hold different meshes or owners");
  }
  const std::vector<std::int32_t> vertex = NodeVertices(global);
  const std::size_t nv = vertex.empty() ? 0 : static_cast<std::size_t>(*std::max_element(vertex.begin(), vertex.end())) + 1;
  // The elements at each mesh vertex (CSR).
  std::vector<std::int32_t> at(nv + 1, 0), atElements(3 * ne);
  for (std::size_t k = 0; k < 3 * ne; ++k) ++at[vertex[global.triangles[k]] + 1];
  for (std::size_t v = 0; v < nv; ++v) at[v + 1] += at[v];
  {
    std::vector<std::int32_t> fill(at.begin(), at.end() - 1);
    for (std::size_t k = 0; k < 3 * ne; ++k) atElements[fill[vertex[global.triangles[k]]]++] = static_cast<std::int32_t>(k / 3);
  }
  // Flags every element that shares a mesh vertex with element e (e included).
  auto markAround = [&](std::size_t e, std::vector<std::uint8_t>& flag) {
    for (int k = 0; k < 3; ++k) {
      const std::int32_t v = vertex[global.triangles[3 * e + k]];
      for (std::int32_t i = at[v]; i < at[v + 1]; ++i) flag[atElements[i]] = 1;
    }
  };
  // A node belongs to the owner of its first element (in the global order); every element at
  // the node shares its vertex, so the owner holds them all and sums the node's whole force.
  std::vector<std::int32_t> firstElement(nn, -1);
  for (std::size_t k = 0; k < 3 * ne; ++k)
    if (firstElement[global.triangles[k]] < 0) firstElement[global.triangles[k]] = static_cast<std::int32_t>(k / 3);
  std::vector<int> nodeOwner(nn, -1);
  std::vector<PetscInt> ownedIndex(nn, -1), ownedCount(size, 0);
  for (std::size_t n = 0; n < nn; ++n) {
    if (firstElement[n] < 0) continue;  // (a node of no element: nobody moves it)
    nodeOwner[n] = owner[firstElement[n]];
    ownedIndex[n] = ownedCount[nodeOwner[n]]++;
  }
  // The elements that carry an owned node (the owned ones, and in the continuum the others at an
  // owned node's vertex): whatever acts on them reaches an owned node.
  std::vector<std::uint8_t> carries(ne, 0);
  for (std::size_t k = 0; k < 3 * ne; ++k)
    if (nodeOwner[global.triangles[k]] == rank) carries[k / 3] = 1;
  // Held: every element sharing a mesh vertex with an owned element (the owned ones included),
  // and the elements across a joint from one that carries an owned node: a broken joint there
  // changes that node's damping (the damping scope "bonded", FdemSystem::refreshNodeDamping).
  std::vector<std::uint8_t> held(ne, 0);
  for (std::size_t e = 0; e < ne; ++e)
    if (owner[e] == rank) markAround(e, held);
  for (std::size_t j = 0; j < nj; ++j) {
    const std::int32_t e1 = global.jointElements[2 * j], e2 = global.jointElements[2 * j + 1];
    if (e1 < 0 || e2 < 0) continue;
    if (carries[e1]) held[e2] = 1;
    if (carries[e2]) held[e1] = 1;
  }
  if (contactReach > 0) {
    // The elements whose reference box lies within the reach of a source's box (the sources are
    // below; the gap in x or y, whichever is larger: the search's boxes move by a node's
    // displacement in each), found through a grid of cells of the reach plus the largest box.
    std::vector<double> box(4 * ne);
    double extent = 0;
    for (std::size_t e = 0; e < ne; ++e) {
      double* b = &box[4 * e];
      b[0] = b[1] = INFINITY, b[2] = b[3] = -INFINITY;
      for (int k = 0; k < 3; ++k)
        for (int c = 0; c < 2; ++c) {
          const double xc = global.x0[2 * global.triangles[3 * e + k] + c];
          b[c] = std::min(b[c], xc), b[2 + c] = std::max(b[2 + c], xc);
        }
      extent = std::max({extent, b[2] - b[0], b[3] - b[1]});
    }
    const double cell = contactReach + extent;
    auto cellOf = [&](std::size_t e, int c) { return static_cast<long>(std::floor(0.5 * (box[4 * e + c] + box[4 * e + 2 + c]) / cell)); };
    std::vector<std::tuple<long, long, std::int32_t>> cells(ne);
    for (std::size_t e = 0; e < ne; ++e) cells[e] = {cellOf(e, 0), cellOf(e, 1), static_cast<std::int32_t>(e)};
    std::sort(cells.begin(), cells.end());
    auto gap = [&](std::size_t a, std::size_t b) {
      return std::max({box[4 * b] - box[4 * a + 2], box[4 * a] - box[4 * b + 2], box[4 * b + 1] - box[4 * a + 3],
                       box[4 * a + 1] - box[4 * b + 3]});
    };
    // Only elements that can take part in contact: the zone's and those at a vertex of the zone
    // (a superset of FdemSystem's contact region); the rest of the continuum never touches.
    std::vector<std::uint8_t> capable(ne, 0);
    for (std::size_t e = 0; e < ne; ++e)
      if (global.fractureZone.empty() || global.fractureZone[e]) markAround(e, capable);
    // From every element that carries an owned node (a contact force on it reaches that node) or
    // is owned (its owner books its pairs: ContactModel::setBooked), every element within the
    // reach, held already or not: each brings its vertex neighbours, so that its joints, its
    // contact region and the exclusions at its vertices are the one-rank ones.
    std::vector<std::uint8_t> nearby(ne, 0);
    for (std::size_t o = 0; o < ne; ++o) {
      if (!(carries[o] || owner[o] == rank) || !capable[o]) continue;  // (an owned element books its pairs)
      const long ci = cellOf(o, 0), cj = cellOf(o, 1);
      for (long di = -1; di <= 1; ++di)
        for (long dj = -1; dj <= 1; ++dj) {
          auto it = std::lower_bound(cells.begin(), cells.end(), std::make_tuple(ci + di, cj + dj, std::int32_t{-1}));
          for (; it != cells.end() && std::get<0>(*it) == ci + di && std::get<1>(*it) == cj + dj; ++it) {
            const std::int32_t e = std::get<2>(*it);
            if (capable[e] && !nearby[e] && gap(o, e) < contactReach) nearby[e] = 1;
          }
        }
    }
    for (std::size_t e = 0; e < ne; ++e)
      if (nearby[e]) markAround(e, held);
  }
  std::vector<std::uint8_t> used(nn, 0);
  for (std::size_t e = 0; e < ne; ++e)
    if (held[e])
      for (int k = 0; k < 3; ++k) used[global.triangles[3 * e + k]] = 1;
  // Local numbering: the owned nodes in the global order, then the ghosts in the global order.
  std::vector<std::int32_t> localNode(nn, -1);
  part.globalNode.clear();
  for (int pass = 0; pass < 2; ++pass)
    for (std::size_t n = 0; n < nn; ++n)
      if (used[n] && (nodeOwner[n] == rank) == (pass == 0)) {
        localNode[n] = static_cast<std::int32_t>(part.globalNode.size());
        part.globalNode.push_back(static_cast<std::int32_t>(n));
      }
  part.ownedNodes = static_cast<std::size_t>(ownedCount[rank]);
  FdemMesh& m = part.local;
  m = FdemMesh();
  m.splitEverywhere = global.splitEverywhere;
  std::vector<std::int32_t> localVertex(nv, -1);
  {  // the mesh vertices the part touches, numbered in the global order
    std::vector<std::uint8_t> touched(nv, 0);
    for (const std::int32_t g : part.globalNode) touched[vertex[g]] = 1;
    std::int32_t next = 0;
    for (std::size_t v = 0; v < nv; ++v)
      if (touched[v]) localVertex[v] = next++;
  }
  for (const std::int32_t g : part.globalNode) {
    m.x0.push_back(global.x0[2 * g]), m.x0.push_back(global.x0[2 * g + 1]);
    m.nodeVertex.push_back(localVertex[vertex[g]]);
  }
  std::vector<std::int32_t> localElement(ne, -1);
  part.globalElement.clear(), part.ownsElement.clear();
  for (std::size_t e = 0; e < ne; ++e) {
    if (!held[e]) continue;
    localElement[e] = static_cast<std::int32_t>(part.globalElement.size());
    part.globalElement.push_back(static_cast<std::int32_t>(e));
    part.ownsElement.push_back(owner[e] == rank);
    for (int k = 0; k < 3; ++k) m.triangles.push_back(localNode[global.triangles[3 * e + k]]);
    m.fractureZone.push_back(global.fractureZone.empty() ? 1 : global.fractureZone[e]);
  }
  part.ownedElements = static_cast<std::size_t>(std::count(owner.begin(), owner.end(), rank));
  // The joints whose two elements the part holds, in the global order.
  part.globalJoint.clear(), part.ownsJoint.clear();
  for (std::size_t j = 0; j < nj; ++j) {
    const std::int32_t e1 = global.jointElements[2 * j], e2 = global.jointElements[2 * j + 1];
    if (e1 < 0 || e2 < 0 || !held[e1] || !held[e2]) continue;
    const Joint& J = global.joints[j];
    m.joints.push_back({localNode[J.a1], localNode[J.b1], localNode[J.a2], localNode[J.b2], J.h});
    m.jointElements.push_back(localElement[e1]), m.jointElements.push_back(localElement[e2]);
    part.globalJoint.push_back(static_cast<std::int32_t>(j));
    part.ownsJoint.push_back(owner[e1] == rank);
  }
  part.ownedJoints = static_cast<std::size_t>(std::count(part.ownsJoint.begin(), part.ownsJoint.end(), 1));
  for (const auto& [label, segments] : global.segments) {
    std::vector<BoundarySegment> mine;
    for (const BoundarySegment& s : segments)
      if (held[s.element]) mine.push_back({localNode[s.a], localNode[s.b], localElement[s.element]});
    m.segments.emplace_back(label, std::move(mine));
  }
  for (const auto& [label, nodes] : global.labelNodes) {
    std::vector<std::int32_t> mine;
    for (const std::int32_t n : nodes)
      if (localNode[n] >= 0) mine.push_back(localNode[n]);
    m.labelNodes.emplace_back(label, std::move(mine));
  }
  // The ghost exchange, one broadcast for x and v: the state [x (2n) | v (2n)] is 2n units of two
  // doubles, and each ghost copy's x and v are leaves of its owner's (root index: the node's place
  // among its owner's owned nodes, which are the owner's first local nodes; for v, the owner's
  // local node count further on).
  const std::size_t ghosts = part.ghostNodes(), nl = m.nodes();
  std::vector<long> localNodes(size);
  const long mine = static_cast<long>(nl);
  PetscCallMPI(MPI_Allgather(&mine, 1, MPI_LONG, localNodes.data(), 1, MPI_LONG, comm));
  std::vector<PetscInt> leaves(2 * ghosts);
  std::vector<PetscSFNode> remote(2 * ghosts);
  for (std::size_t i = 0; i < ghosts; ++i) {
    const std::int32_t g = part.globalNode[part.ownedNodes + i];
    const int r = nodeOwner[g];
    leaves[2 * i] = static_cast<PetscInt>(part.ownedNodes + i);
    leaves[2 * i + 1] = static_cast<PetscInt>(nl + part.ownedNodes + i);
    remote[2 * i].rank = remote[2 * i + 1].rank = r;
    remote[2 * i].index = ownedIndex[g];
    remote[2 * i + 1].index = static_cast<PetscInt>(localNodes[r]) + ownedIndex[g];
  }
  if (part.ghosts) PetscCall(PetscSFDestroy(&part.ghosts));
  PetscCall(PetscSFCreate(comm, &part.ghosts));
  PetscCall(PetscSFSetGraph(part.ghosts, static_cast<PetscInt>(2 * nl), static_cast<PetscInt>(2 * ghosts), leaves.data(),
                            PETSC_COPY_VALUES, remote.data(), PETSC_COPY_VALUES));
  PetscCall(PetscSFSetUp(part.ghosts));
  part.contactReach = contactReach;
  if (part.nodeUnit == MPI_DATATYPE_NULL) {
    PetscCallMPI(MPI_Type_contiguous(2, MPI_DOUBLE, &part.nodeUnit));
    PetscCallMPI(MPI_Type_commit(&part.nodeUnit));
  }
  PetscFunctionReturn(0);
}

namespace {

// FdemSystem::init's mean element size (the edge of a right isosceles triangle of each area): the
// same terms in the same order, so the same double. zoneOnly: over the fracture zone's elements
// (all of them if it has none).
double MeanElementSize(const FdemMesh& global, bool zoneOnly = false) {
  const std::size_t ne = global.elements();
  const bool anyZone = std::find(global.fractureZone.begin(), global.fractureZone.end(), 1) != global.fractureZone.end();
  const bool filter = zoneOnly && anyZone && global.fractureZone.size() == ne;
  double h = 0;
  std::size_t count = 0;
  for (std::size_t e = 0; e < ne; ++e) {
    if (filter && !global.fractureZone[e]) continue;
    CstReference r;
    MakeReference(&global.x0[2 * global.triangles[3 * e]], &global.x0[2 * global.triangles[3 * e + 1]],
                  &global.x0[2 * global.triangles[3 * e + 2]], r);
    h += std::sqrt(2.0 * r.area0);
    ++count;
  }
  return h / std::max<std::size_t>(count, 1);
}

}  // namespace

double WholeMeshContactBuffer(const FdemMesh& global, const FdemParameters& p) {
  return p.contactBuffer > 0 ? p.contactBuffer : DefaultContactBuffer(MeanElementSize(global));
}

double DefaultContactReach(const FdemMesh& global, double buffer) {
  // The zone's mean element size (contact happens there): on a graded mesh the whole mesh's mean
  // is set by the coarse continuum and would make the halo several zone elements too deep.
  return buffer + 4 * MeanElementSize(global, true);
}

namespace {

// FdemSystem's search vote on several ranks: the logical or of the ranks' needs; at a search,
// the check of the halo's condition (the largest displacement of a node of an element in place).
int VoteSearch(int flags, void* ctx) {
  auto& part = *static_cast<FdemPartition*>(ctx);
  int any = flags;
  MPI_Allreduce(MPI_IN_PLACE, &any, 1, MPI_INT, MPI_BOR, part.comm);
  if (any == FdemSystem::kVoteSearch && part.contactReach > 0 && part.system) {
    const FdemSystem& sys = *part.system;
    const double* X = sys.x();
    const std::vector<double>& X0 = sys.x0();
    double moved = 0;
    for (std::size_t e = 0; e < sys.elements(); ++e) {
      if (sys.removed(e)) continue;  // (held still where it was removed)
      for (int k = 0; k < 3; ++k) {
        const std::size_t n = sys.triangles()[3 * e + k];
        moved = std::max({moved, std::fabs(X[2 * n] - X0[2 * n]), std::fabs(X[2 * n + 1] - X0[2 * n + 1])});
      }
    }
    MPI_Allreduce(MPI_IN_PLACE, &moved, 1, MPI_DOUBLE, MPI_MAX, part.comm);
    if (moved >= 0.5 * (part.contactReach - part.contactBuffer)) part.haloBrokenBy = std::max(part.haloBrokenBy, moved);
  }
  return any;
}

}  // namespace

PetscErrorCode AttachPartition(FdemPartition& part, FdemSystem& sys) {
  PetscFunctionBeginUser;
  part.system = &sys;
  part.contactBuffer = sys.parameters().contactBuffer;
  PetscCheck(sys.elements() == part.ownsElement.size() && sys.joints() == part.ownsJoint.size() && !sys.growable(),
             part.comm, PETSC_ERR_ARG_WRONGSTATE,
             "AttachPartition: the system must be initialised from this part's mesh, without the zone's growth");
  sys.setBookkeeping(part.ownedNodes, part.ownsElement, part.ownsJoint);  // each rank books what it owns
  if (sys.parameters().contact) {
    PetscCheck(part.contactBuffer > 0, part.comm, PETSC_ERR_ARG_WRONGSTATE,
               "AttachPartition: the part must search with the whole mesh's contact buffer "
               "(FdemParameters::contactBuffer = WholeMeshContactBuffer), not its own default");
    sys.setSearchVote(VoteSearch, &part);
  }
  PetscFunctionReturn(0);
}

PetscErrorCode StepPartition(FdemPartition& part, FdemSystem& sys, double dt, double lambda, bool* ok) {
  PetscFunctionBeginUser;
  std::size_t bad;
  bool nonFinite;
  int good = sys.step(dt, lambda, &bad, &nonFinite);
  PetscCall(ExchangeGhosts(part, sys.state()));
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &good, 1, MPI_INT, MPI_LAND, part.comm));  // every rank stops together
  *ok = good != 0;
  PetscCheck(part.haloBrokenBy == 0, part.comm, PETSC_ERR_NOT_CONVERGED,
             "a node has moved %g m from its reference position, more than the partition's contact halo allows "
             "((reach %g m - buffer %g m) / 2): pairs beyond the halo could be missed. Run on one rank, or with a "
             "larger reach (re-partitioning as fragments move is not done yet: issue 17)",
             part.haloBrokenBy, part.contactReach, part.contactBuffer);
  PetscFunctionReturn(0);
}

std::string PartitionUnsupported(const FdemMesh& mesh) {
  if (mesh.splitEverywhere && std::find(mesh.fractureZone.begin(), mesh.fractureZone.end(), 0) != mesh.fractureZone.end())
    return "the zone's growth (tied node copies) is not partitioned yet (issue 17): run -fdem_zone_growth on one rank";
  return "";
}

PetscErrorCode ExchangeGhosts(const FdemPartition& part, double* state) {
  PetscFunctionBeginUser;
  // The owned nodes come first in each block, the ghosts after them: roots and leaves of the one
  // array never overlap.
  PetscCall(PetscSFBcastBegin(part.ghosts, part.nodeUnit, state, state, MPI_REPLACE));
  PetscCall(PetscSFBcastEnd(part.ghosts, part.nodeUnit, state, state, MPI_REPLACE));
  PetscFunctionReturn(0);
}

}  // namespace breakout::fdem
