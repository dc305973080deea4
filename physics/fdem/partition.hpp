// The FDEM on several ranks (issue 17, first part): each rank steps the elements it owns and a
// halo around them, and after every step receives its ghost nodes' state from their owners.
//
// The rule that makes the result independent of the partition ("owner computes, with a full
// halo"): a rank holds every element that shares a mesh vertex with one it owns, and every joint
// whose two elements it holds, all in the global order. The force on a node is then summed on its
// owner from the same contributions, in the same order, as on one rank (the force loops add the
// elements in their order, then the joints in theirs: cst.hpp, joint.hpp), so the owner's update
// is the one-rank update bit for bit. The halo's own nodes get incomplete forces (an element of
// theirs may lie beyond the halo), and their state is overwritten after the step by the owner's
// (PetscSF from the owned nodes to the ghost copies). Joints between halo elements see the same
// node states as on one rank, so their damage evolves the same on every rank that holds them:
// a joint is counted by the rank that owns its first element.
//
// The cost of the rule: the halo's elements and joints are computed twice (on their owner and
// as a halo), a surface-to-volume share of the work; in exchange no force is reduced across ranks
// and the state after any number of steps is that of one rank, whatever the partition (tested).
//
// The global mesh is built on every rank and partitioned there (the same cut on every rank): a
// memory cost of O(mesh) per rank that a later step (the partition read from
// a distributed DMPlex) removes. Not yet partitioned: contact, the zone's growth (tied copies);
// PartitionFdem refuses them.
#pragma once
#include <petscsf.h>

#include <cstdint>
#include <string>
#include <vector>

#include "physics/fdem/model.hpp"
#include "physics/fdem/system.hpp"

namespace breakout::fdem {

// The cost of an element in the force loop, for the load balance, in units of 0.1 CST: measured
// with fdem_bench at 1e5 triangles (docs/fdem.md, Throughput), the CST loop alone runs at
// 1.7e8 triangles/s and the bonded step with 1.5 joints per triangle at 4.8e7, so a joint costs
// about 1.7 CST, shared by its two elements.
constexpr int kElementCost = 10, kJointSideCost = 9;

// Which rank owns each element: a recursive coordinate bisection of the element centroids,
// weighted by kElementCost + kJointSideCost per joint, computed alike on every rank from the
// same mesh. Not PetscPartitioner: PT-Scotch, the graph partitioner of Debian's PETSc, gave
// another partition of the same mesh from run to run (its generator is seeded from the clock),
// and a partition that repeats makes timings and per-rank counts repeat. For a compact 2D mesh a
// straight cut costs a few per cent more ghosts than a graph cut (docs/fdem.md).
PetscErrorCode PartitionElements(MPI_Comm comm, const FdemMesh& mesh, std::vector<int>& owner);  // (comm: its size)

// One rank's part of a partitioned FDEM mesh.
struct FdemPartition {
  MPI_Comm comm = MPI_COMM_NULL;
  FdemMesh local;  // the owned elements and their halo; owned nodes first, then the ghosts
  std::size_t ownedNodes = 0, ownedElements = 0, ownedJoints = 0;
  std::vector<std::int32_t> globalElement, globalNode, globalJoint;  // local -> global
  std::vector<std::uint8_t> ownsElement, ownsJoint;                  // per local element, joint
  std::vector<int> ghostOwner;  // per ghost node (local index - ownedNodes): its owner's rank
  PetscSF ghosts = nullptr;     // roots: the owned nodes; leaves: the ghost copies
  MPI_Datatype nodeUnit = MPI_DATATYPE_NULL;  // two doubles (a node's x, y or vx, vy)
  FdemPartition() = default;
  FdemPartition(const FdemPartition&) = delete;
  FdemPartition& operator=(const FdemPartition&) = delete;
  ~FdemPartition();
  std::size_t ghostNodes() const { return local.nodes() - ownedNodes; }
  std::size_t haloElements() const { return local.elements() - ownedElements; }
};

// Builds this rank's part from the global mesh and the owners (PartitionElements). Collective.
PetscErrorCode BuildPartition(MPI_Comm comm, const FdemMesh& global, const std::vector<int>& owner, FdemPartition& part);

// Empty, or why these parameters cannot run partitioned (contact, the zone's growth).
std::string PartitionUnsupported(const FdemParameters& p, const FdemMesh& mesh);

// The ghost copies take their owners' x and v (state = [x (2n) | v (2n)] of the local nodes).
// Collective.
PetscErrorCode ExchangeGhosts(const FdemPartition& part, double* state);

}  // namespace breakout::fdem
