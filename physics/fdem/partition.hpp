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
// a joint is counted by the rank that owns its first element. The halo also holds the elements
// across a joint from every element that carries an owned node (a broken joint there undamps the
// node under the damping scope "bonded").
//
// The cost of the rule: the halo's elements and joints are computed twice (on their owner and
// as a halo), a surface-to-volume share of the work; in exchange no force is reduced across ranks
// and the state after any number of steps is that of one rank, whatever the partition (tested),
// given the same time step (the whole mesh's: a part's own critical step sees partial masses).
// A failure on one rank (an inverted element) fails StepPartition on every rank.
//
// Contact: the halo also holds every element that can touch (the zone's, and those at a vertex of
// the zone) whose box lies within the contact reach of the box of an owned element or of an element
// carrying an owned node (in the reference configuration), each with its own vertex neighbours (so
// that its joints, its contact region and the exclusions at its vertices are the one-rank ones).
// Every rank's candidates are then its held elements of the contact region, in the global order,
// and the pair list, sorted by element, keeps its order on any subset; the search rule is voted by
// all ranks at once (FdemSystem::setSearchVote), so that the lists and their friction history are
// the one-rank ones. The halo holds while no node has moved more than (reach - buffer)/2 from its
// reference position in x or y: two elements farther apart than the reach at the start cannot both
// be within the buffer of each other at a search before then. StepPartition checks it at every
// search and fails with a message when it no longer holds (re-partitioning as the fragments move is
// a later step).
//
// The global mesh is built on every rank and partitioned there (the same cut on every rank,
// checked): a memory cost of O(mesh) per rank that a later step (the partition read from a
// distributed DMPlex) removes. Not yet partitioned: the zone's growth (tied copies);
// PartitionUnsupported says so. Each rank books its owned share of the energy ledger, the
// energies and the removal and friction counters (AttachPartition); a caller sums them over the
// ranks (MPI_Allreduce). Not booked by share: the counts of broken joints and ends and of contact
// pairs (a caller counts the owned joints: ownsJoint).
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
  PetscSF ghosts = nullptr;     // roots: the owned nodes' x and v; leaves: the ghost copies' (one broadcast)
  MPI_Datatype nodeUnit = MPI_DATATYPE_NULL;  // two doubles (a node's x, y or vx, vy)
  // Contact (AttachPartition): the reach the halo was built with, the buffer of the search, the
  // system the search vote reads, and the largest displacement seen at a search that broke the
  // halo's condition (0 while it holds).
  double contactReach = 0, contactBuffer = 0;
  const FdemSystem* system = nullptr;
  double haloBrokenBy = 0;
  FdemPartition() = default;
  FdemPartition(const FdemPartition&) = delete;
  FdemPartition& operator=(const FdemPartition&) = delete;
  ~FdemPartition();
  std::size_t ghostNodes() const { return local.nodes() - ownedNodes; }
  std::size_t haloElements() const { return local.elements() - ownedElements; }
};

// Builds this rank's part from the global mesh and the owners (PartitionElements). contactReach
// > 0: the halo also holds the elements within that reach of an owned one (above). Collective.
PetscErrorCode BuildPartition(MPI_Comm comm, const FdemMesh& global, const std::vector<int>& owner, FdemPartition& part,
                              double contactReach = 0);

// The contact buffer FdemSystem::init chooses for the whole mesh (p.contactBuffer, or
// DefaultContactBuffer of the mean element size, summed as init sums it): a part must search with
// the whole mesh's buffer, not with its own mean.
double WholeMeshContactBuffer(const FdemMesh& global, const FdemParameters& p);
// The halo's reach for contact: the buffer and four mean element sizes of the fracture zone, so
// that the halo holds until a node has moved two of the zone's element sizes (fragments flying
// farther need a new partition).
double DefaultContactReach(const FdemMesh& global, double buffer);

// After FdemSystem::init of the part (with the whole mesh's contact buffer): the bookkeeping of
// the owned share (FdemSystem::setBookkeeping: the ledger, the energies, the removal and friction
// counters summed over the ranks are the one-rank ones), the search vote, and with contact the
// check of the halo's condition. Keep part and sys alive together.
PetscErrorCode AttachPartition(FdemPartition& part, FdemSystem& sys);

// One step of the part and the ghost exchange. *ok: false if the step failed on any rank (an
// inverted element, a NaN), the same on every rank. Fails, naming the displacement and the limit,
// when a contact search found the halo's condition broken. Collective.
PetscErrorCode StepPartition(FdemPartition& part, FdemSystem& sys, double dt, double lambda, bool* ok);

// Empty, or why this mesh cannot run partitioned (split everywhere with a zone smaller than the
// mesh: the zone's growth).
std::string PartitionUnsupported(const FdemMesh& mesh);

// The ghost copies take their owners' x and v (state = [x (2n) | v (2n)] of the local nodes).
// Collective.
PetscErrorCode ExchangeGhosts(const FdemPartition& part, double* state);

}  // namespace breakout::fdem
