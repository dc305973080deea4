// The assembled FDEM system: node state, masses, constraints, loads and the force loop over
// elements and joints, with the explicit central-difference update (velocities at half steps):
//
//   v_{n+1/2} = v_{n-1/2} + dt M^{-1} [f_int(x_n, v_{n-1/2}) + lambda(t_n) f_ext + f_damp]
//   x_{n+1}   = x_n + dt v_{n+1/2}
//
// Damping (quasi-static runs):
//   viscous: the report's 2 mu_d D in the element stress (eq. 1.3.1.6);
//   local:   Cundall's local non-viscous damping, f_damp,i = -a |f_i| sign(v_i) per component
//            (f the out-of-balance force; a = 0.8 by default, the value of Cundall's codes):
//            independent of frequency, so every mode is damped alike and equilibrium comes
//            after a few transits of the slowest wave whatever the mesh.
// The state is one contiguous buffer [x (2n) | v (2n)] that a PETSc Vec wraps without a copy.
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "physics/fdem/contact.hpp"
#include "physics/fdem/cst.hpp"
#include "physics/fdem/damping.hpp"
#include "physics/fdem/fragments.hpp"
#include "physics/fdem/joint.hpp"
#include "physics/fdem/joint_law.hpp"
#include "physics/fdem/model.hpp"

namespace breakout::fdem {

struct FdemParameters {
  CstMaterial cst;      // G, lambda, viscous damping mu_d
  JointMaterial joint;  // p_n, p_t, f_t
  double rho = 2580;
  Damping damping = Damping::Local;
  double localDamping = 0.8;
  // Local damping on every node (false), or only on the elements still bonded (true): once an
  // element has a fully broken joint its nodes move undamped, so a detached fragment's motion
  // is its dynamics (stress release, contact, friction), not the damping's drag. The damping
  // stands in for the quasi-static loading of the intact rock, which is what it is for.
  bool dampBondedOnly = false;
  // The joint law by its registry name with its own parameters (joint_law.hpp; laws/): "elastic"
  // (intact, never breaks) by default, or e.g. JointLawChoice::Of<MunjizaMixedLaw>(parameters).
  JointLawChoice jointLaw;
  // Contact (contact.hpp) among the fracture zone's elements and the continuum elements touching
  // the zone; pairs still held by their joints are excluded (heldTogether).
  bool contact = false;
  ContactParameters contactParameters;
  double contactBuffer = 0;  // 0: DefaultContactBuffer(mean element size)
};

// Energy booked over the steps [J per m of thickness] (trackEnergy): the work of the loads and
// constraints, and the energy dissipated by damping. With the stored energies the balance reads
//   initial + external - damping = kinetic + strain (elements, joints, contact) + fracture + friction
//   + removed
// (initial: the energy stored at the start, zero from rest).
struct EnergyLedger {
  double external = 0, damping = 0;
  double initial = 0;  // stored at the start (a run started from a loaded equilibrium)
  // Put in by joints that started to act in a loaded rock (the zone's growth): their stored
  // energy at insertion, and the work of their offsets' relaxation (zone_growth.hpp). It enters
  // the balance as the initial energy does.
  double inserted = 0;
};

// The zone's growth (zone_growth.hpp): the rule's threshold and the offsets' relaxation.
struct ZoneGrowth {
  double threshold = 0;        // eta at which a continuum element joins the zone (0: the zone is fixed)
  long relaxSteps = 200;       // steps over which a damaged inserted joint's offsets fall to zero (0: never)
  std::size_t converted = 0;   // elements that joined so far
  std::size_t events = 0;      // checks that converted some
  std::size_t clippedEnds = 0; // inserted ends whose continuum traction was at their peak (held below)
  std::size_t insertedEnds = 0, nearPeakEnds = 0;  // ends inserted; of them, at >= 0.9 of their peak
};

// What the fracture has done so far (counters and energies per metre of thickness).
struct FractureCounters {
  std::size_t brokenEnds = 0, brokenJoints = 0, removedElements = 0;
  double removedArea = 0, intactArea = 0;  // [m^2]
  double frictionDissipated = 0;           // [J/m]
  double removedEnergy = 0;                // kinetic + strain energy carried away by removed elements [J/m]
  double removedRadiusMax = 0;             // largest centroid distance from the circle's centre at removal [m]
  std::size_t contactPairs = 0, contactTouching = 0, contactSearches = 0;
};

class FdemSystem {
 public:
  // Builds the reference data and the lumped masses. Returns a message naming the first inverted
  // element and its coordinates, or empty. A mesh split everywhere (FdemMesh::splitEverywhere)
  // with a zone smaller than the mesh runs its continuum through tied node copies, and the zone
  // can grow (growZone).
  std::string init(const FdemMesh& mesh, const FdemParameters& p);

  std::size_t nodes() const { return mass_.size(); }
  std::size_t elements() const { return ref_.size(); }
  std::size_t joints() const { return joints_.size(); }
  // The joints that act (the mesh's, or those the zone holds so far: jointState() is indexed by them).
  const std::vector<Joint>& jointList() const { return joints_; }
  // The state of every node copy. A tied group's followers are brought up to their leader's
  // state when it is read (syncFollowers): the step moves the leaders only. A caller that writes
  // through these pointers writes leaders (and untied nodes); followers are overwritten.
  double* state() { return syncFollowers(), state_.data(); }  // [x | v]
  double* x() { return syncFollowers(), state_.data(); }
  double* v() { return syncFollowers(), state_.data() + 2 * nodes(); }
  const double* x() const { return syncFollowers(), state_.data(); }
  const double* v() const { return syncFollowers(), state_.data() + 2 * nodes(); }
  const std::vector<double>& x0() const { return x0_; }
  // The loads per node copy; a tied group moves under their sum (folded into its leader before
  // the next step: write them through the reference these return, before that step).
  std::vector<double>& externalForce() { return loadsFolded_ = false, fext_; }  // at load factor 1
  std::vector<double>& constantForce() { return loadsFolded_ = false, fconst_; }  // not scaled by the load factor (seepage)
  const std::vector<double>& externalForce() const { return fext_; }
  const std::vector<double>& constantForce() const { return fconst_; }
  std::vector<double>& masses() { return mass_; }
  const std::vector<double>& masses() const { return mass_; }
  void refreshMasses();  // after a change of masses() (mass scaling)
  const FdemParameters& parameters() const { return par_; }
  const std::vector<CstReference>& references() const { return ref_; }
  const std::vector<std::int32_t>& triangles() const { return conn_; }
  // A constrained component keeps its prescribed velocity (0 for a fixed one).
  // A tied copy's constraint holds its whole group (the group is one node).
  void constrain(std::size_t node, int component, double velocity = 0.0);
  bool constrained(std::size_t dof) const { return constrained_[dof] != 0; }
  void setViscousDamping(double muD) { par_.cst.damping = muD; }

  // Internal forces (elements, joints, contact) at state (x, v) into f. False if an element
  // inverts (index in *bad). `advance`: this is the step's evaluation, which moves the joints'
  // damage and the contact history on (once per step); otherwise they are read, not changed.
  bool internalForces(const double* x, const double* v, double* f, std::size_t* bad, bool advance = false);
  // Several ranks (partition.hpp): the contact search's decision is taken by all ranks at once.
  // vote(flags, ctx) returns every rank's flags or-ed (kVoteSearch: this rank's list may be
  // incomplete; kVoteFailed: its elements' forces failed, an inverted element) and is called once
  // per step's evaluation on every rank, whether it holds contact candidates or not, and whether
  // its forces failed or not: a failure anywhere fails the step everywhere. Null: this rank decides.
  static constexpr int kVoteSearch = 1, kVoteFailed = 2;
  // Several ranks: the share of the run's sums this rank books, its first `nodes` nodes and the
  // elements and joints flagged (the partition's owned ones). The energy ledger (the work of the
  // loads, the constraints and the damping), kineticEnergy, strainEnergy, fractureDissipated, the
  // friction dissipated and the removal counters (removedElements, removedArea, removedEnergy,
  // intactArea) then count those only, and their sums over the ranks are the one-rank values to
  // the rounding of that sum; balance() and maxSpeed() read the booked nodes only (a caller sums
  // the squares of the residuals it returns, and takes the largest speed; removedRadiusMax is a
  // maximum too). Call it after init (which resets it) and before bookInitialEnergy. The state and
  // the forces are not affected; removeElements still returns every element it removed here.
  // Not booked by share:
  // brokenEnds, brokenJoints and the contact counts (a caller counts the owned joints itself).
  void setBookkeeping(std::size_t nodes, std::vector<std::uint8_t> elements, std::vector<std::uint8_t> joints);
  using SearchVote = int (*)(int flags, void* ctx);
  void setSearchVote(SearchVote vote, void* ctx) { searchVote_ = vote, searchVoteCtx_ = ctx; }
  // Time of the state (failure times of joints).
  void setTime(double t) { time_ = t; }
  double time() const { return time_; }
  // Fracture: joints' state, counters, the fracture energy dissipated so far [J/m].
  const JointState& jointState() const { return jointState_; }
  // The forces of the last step, 2 per node (internal, contact and constant: what a driven
  // boundary must balance; a platen's reaction is minus their sum over its nodes, PlatenMeter).
  // A tied group's force is its leader's, its followers' are zero.
  const double* lastForces() const { return f_.data(); }
  const FractureCounters& fracture() const { return counters_; }
  void trackEnergy(bool on) { trackEnergy_ = on; }
  // A joint broken from the start (a pre-existing crack; benchmarks and tests): both ends broken,
  // damage 1; contact takes over at the next step.
  void breakJoint(std::size_t j) {
    jointState_.broken[j] = 3;
    jointState_.damage[2 * j] = jointState_.damage[2 * j + 1] = 1.0;
    contactDirty_ = par_.contact, bondsChanged_ = true;
    if (!nodeDamping_.empty()) refreshNodeDamping();
  }
  const EnergyLedger& energy() const { return energy_; }
  // Books the energy stored in the current state as the initial energy of the balance (after
  // the state was set to a loaded equilibrium).
  void bookInitialEnergy() {
    followersStale_ = true;  // (the caller may have moved the leaders: a perturbation)
    syncFollowers();
    energy_.initial = kineticEnergy() + strainEnergy();
  }
  double fractureDissipated() const;
  bool removed(std::size_t e) const { return removed_[e] != 0; }
  // Elements that take part in contact: the fracture zone and the continuum elements touching it.
  bool contactRegion(std::size_t e) const { return contactRegion_[e] != 0; }
  const ContactModel& contact() const { return contact_; }  // its pair list (tests, the partition's checks)
  const std::vector<std::int32_t>& jointElements() const { return jointElements_; }  // 2 per joint
  // The fracture zone's edge: the joints of the zone's elements that touch the bonded continuum
  // (through an interface joint); none when the zone is the whole mesh or empty. Damage there
  // (a joint end past its peak) means the fixed zone, not the rock, may bound the failure.
  const std::vector<std::int32_t>& zoneEdgeJoints() const { return zoneEdgeJoints_; }
  // The first damaged joint of the zone's edge, or -1; `radius`: its distance from the origin [m],
  // `interface`: it joins the zone to the continuum (else it lies inside the zone's last layer).
  long damagedZoneEdgeJoint(double& radius, bool& interface) const;
  // The most damaged joint (largest D_max of its ends; -1 if none), its distance from the origin
  // [m], and whether the zone's growth inserted it.
  long mostDamagedJoint(double& radius, bool& inserted) const;
  // Per element, for the output: the largest damage of its joints' ends, 1 if one of its joints
  // is broken, the failure mode of its joints (largest code: 1 I, 2 II, 3 mixed), removed or not.
  void elementFractureFields(std::vector<double>& damage, std::vector<double>& broken, std::vector<double>& mode,
                             std::vector<double>& removed) const;
  // Removes every fracture-zone element whose centroid lies within `radius` of (cx, cy)
  // (report 5.2.4): it stops carrying forces, its nodes are held still, its joints count as
  // broken, and its area is added to the removed area. Returns how many were removed.
  std::size_t removeElementsWithin(double cx, double cy, double radius);
  // Removes these elements as removeElementsWithin does (removedRadiusMax measured from
  // (cx, cy)). Returns how many were removed (those not removed already).
  std::size_t removeElements(const std::int32_t* elements, std::size_t n, double cx = 0, double cy = 0);
  // The fragments at the current state (fragments.hpp): the pieces no longer held by the rock.
  // The rock: every piece with an element outside the fracture zone, a fixed node (both
  // components constrained: a symmetry roller does not hold a piece) or an anchor node
  // (anchorNodes); the largest piece where none has one.
  void fragments(FragmentCensus& census);
  // Is fragment f of the census (at the current state) in the hole of radius R at (cx, cy)?
  bool fragmentInHole(const FragmentCensus& census, std::size_t f, double cx, double cy, double R) const {
    return FragmentInHole(fragmentInput(), census, f, cx, cy, R);
  }
  // Nodes that hold their piece to the rock whatever its joints: the loaded outer boundary (the
  // membrane of the TWC cell holds a piece that a crack cut off the rest of the specimen).
  void anchorNodes(const std::vector<std::int32_t>& nodes) {
    anchorNode_.assign(this->nodes(), 0);
    for (std::int32_t n : nodes) anchorNode_[n] = 1;
  }
  // Acceleration of every component at (x, v) under load factor lambda, damping included:
  // the momentum right-hand side. False as internalForces.
  bool acceleration(const double* x, const double* v, double lambda, double* a, std::size_t* bad);
  // One fused central-difference step on the state. False as internalForces, or if a value
  // became NaN/Inf (*bad is then an element touching the first bad node, *nonFinite set).
  bool step(double dt, double lambda, std::size_t* bad, bool* nonFinite);

  double kineticEnergy() const;
  double strainEnergy() const;  // elements (small-strain reading) + joints (+ contact if on)
  // |f_int + lambda f_ext| and |lambda f_ext| over the free components (l2), at the current
  // state, without damping: the out-of-balance force of the stop rule.
  void balance(double lambda, double& residual, double& external);
  double maxSpeed() const;
  // dt_crit = 2/omega_max (power iteration on the linearised elements and joints about the
  // reference state), reduced for viscous damping by (sqrt(1 + xi^2) - xi), xi = mu_d omega/(2G),
  // and for local damping a by 1/sqrt(1 + a) (see the .cpp).
  // A mesh split everywhere is bounded as if every joint acted (the whole-disc step): valid
  // whatever the zone grows to.
  double criticalTimeStep(int iterations = 400, double* omegaMax = nullptr);

  // ---- The zone's growth (zone_growth.hpp) ----
  // Continuum elements run as tied copies: each mesh vertex's copies of continuum elements move
  // as one node, the group's leader, which carries the group's mass and every force on the
  // group (the force loops address it in place of its followers: leadConn_, leadJoints_), as the
  // shared node of the fixed-zone model does.
  bool growable() const { return !allJoints_.empty(); }
  bool inZone(std::size_t e) const { return zone_[e] != 0; }
  std::size_t zoneElements() const { return static_cast<std::size_t>(std::count(zone_.begin(), zone_.end(), 1)); }
  // A node that follows another (a tied copy that is not its group's first): the perturbation of
  // an ensemble member leaves it alone.
  bool tiedFollower(std::size_t node) const { return !tieMaster_.empty() && tieMaster_[node] != static_cast<std::int32_t>(node); }
  void setZoneGrowth(double threshold, long relaxSteps) { growth_.threshold = threshold, growth_.relaxSteps = relaxSteps; }
  const ZoneGrowth& zoneGrowth() const { return growth_; }
  // The growth rule at the current state (load factor lambda): the continuum elements with
  // eta >= threshold and the continuum neighbours of zone-edge elements with a damaged joint join
  // the zone. Returns how many joined. (The fused step applies the second part itself after
  // every damage onset.)
  std::size_t growZone(double lambda = 0);
  // Makes these continuum elements zone elements: their copies untied, joints on their edges to
  // continuum elements inserted with offsets that keep every node's force (the loads at the load
  // factor lambda included): no force jumps. (lambda: the load factor of the state.)
  void joinZone(const std::vector<std::int32_t>& elements, double lambda = 0);
  // Per element, eta of its current stress (zone_growth.hpp); for the output and tests.
  double utilisation(std::size_t e) const;
  // Cauchy stress (xx, yy, xy) of element e at the current state, without viscous damping.
  std::array<double, 3> elementStress(std::size_t e) const;
  // The element holding node n (for messages).
  std::size_t elementOfNode(std::size_t n) const;

  // Checkpoint and restart (include/breakout/archive.hpp, docs/checkpoint.md): every member that
  // carries state from one step to the next, the derived maps included (so that a restarted run
  // repeats the straight run bit for bit). Not archived: the parameters (read from the options
  // again, and the options are checked to be the same), the law's kernel pointer, and the scratch
  // buffers, which are assigned before every use.
  template <class Ar>
  void archive(Ar& ar) {
    ar(relaxStart_, relaxing_, onsetsRelaxSeen_, onsetsGrowSeen_, anchored_, anchorNode_, elementArea_,
       vertexElementStart_, vertexElements_, nodeElement_, stepCount_, growth_, allJoints_, allJointElements_,
       activeJointOf_, elementJoints_, tieStart_, tieNodes_, tieMaster_, followersStale_, leadConn_,
       activeLeadConn_, leadJoints_, fextLead_, fconstLead_, loadsFolded_, invNodeMass_, movingRuns_, constraintsTied_, offset0_,
       insertStep_, time_, dt_, x0_, state_, f_, fext_, fconst_, mass_, invMass_, prescribed_, constrained_,
       constrainedList_, conn_, ref_, joints_, jointState_, jointElements_, zoneEdgeJoints_, zone_, removed_,
       contactRegion_, activeConn_, activeIds_, activeRef_, contact_, contactCandidates_, bondedPairs_, nodeVertex_,
       elementVertex_, vertexDamaged_, jointDamagedSeen_, exclusionVertex_, candidatesDirty_, contactDirty_,
       onsetsSeen_, fanStart_, fanJoints_,
       counters_, trackEnergy_, energy_, freeDof_, nodeDamping_, par_.cst.damping);
    bondsChanged_ = true;  // (not archived: the next refresh rebuilds the face pairs, the same list)
  }

 private:
  // perCopy: every node copy's own force (joinZone); else the force loops address the leaders.
  bool addForces(const double* x, const double* v, double* f, std::size_t* bad, bool advance, const CstMaterial& cst,
                 bool perCopy = false);
  void rebuildActive();
  std::string initJoints(const FdemMesh& mesh);  // init's parts
  struct NewJointEnd {  // joinZone: an end of a joint it inserts, its geometry and target force
    std::int32_t joint, end, vertex;
    double nx, ny, ux, uy, w;
    double g[2];
  };
  void insertEndOffsets(NewJointEnd* ends, std::size_t count, const std::vector<double>& F,
                        const std::vector<std::uint8_t>& joining);
  void initVertexMaps(const FdemMesh& mesh);
  void refreshContactCandidates();
  bool noteDamageOnset();
  void rebuildZoneMaps();   // zone edge, contact region, vertex fans: after the zone changes
  void rebuildTies();
  void groupCopies();         // tieStart_, tieNodes_, tieMaster_ from the zone
  void rebuildLeadMaps();     // leadConn_, activeLeadConn_, leadJoints_, the masses, the constraints
  void foldLoads();           // fextLead_, fconstLead_ from the loads per copy
  void tieConstraints();      // a constrained copy's constraint on every copy of its group
  void refreshNodeMasses();   // invNodeMass_
  void mapToLeaders(const std::vector<std::int32_t>& copies, std::vector<std::int32_t>& leaders) const;
  void syncFollowers() const;  // followers take their leader's x, v (if the step moved them)
  void relaxOffsets();
  void noteRelaxStarts();
  static constexpr std::size_t kNever = static_cast<std::size_t>(-1);
  std::vector<std::size_t> relaxStart_;    // per joint: the step its offsets started to relax (kNever)
  std::vector<std::int32_t> relaxing_;     // joints whose offsets are relaxing
  std::size_t onsetsRelaxSeen_ = 0, onsetsGrowSeen_ = 0;
  std::vector<std::uint8_t> joinMark_;
  FragmentScratch fragmentScratch_;
  std::vector<std::int32_t> withinScratch_;  // removeElementsWithin's list
  FragmentInput fragmentInput() const;
  std::vector<std::uint8_t> anchored_, anchorNode_;
  std::vector<double> elementArea_;
  std::size_t growZone(bool stress, double lambda);
  std::vector<std::int32_t> vertexElementStart_, vertexElements_;  // CSR: the elements at each vertex
  std::vector<std::int32_t> nodeElement_;                          // per node: its element
  std::size_t stepCount_ = 0;
  ZoneGrowth growth_;
  // The mesh's joints (split everywhere), which of them act (index into joints_, or -1), and the
  // three mesh joints of each element (-1 on the boundary).
  std::vector<Joint> allJoints_;
  std::vector<std::int32_t> allJointElements_, activeJointOf_, elementJoints_;
  std::vector<std::int32_t> tieStart_, tieNodes_, tieMaster_;  // groups (CSR), first = leader; node -> leader
  mutable bool followersStale_ = false;  // the step moved the leaders since the followers were synced
  // The force loops' connectivity: every tied copy replaced by its leader (for the elements, those
  // in place, parallel to activeRef_; the joints, parallel to joints_).
  std::vector<std::int32_t> leadConn_, activeLeadConn_;
  std::vector<Joint> leadJoints_;
  // The loads folded into the leaders (a follower's is zero), refolded when loadsFolded_ is false.
  std::vector<double> fextLead_, fconstLead_;
  bool loadsFolded_ = false;
  bool constraintsTied_ = true;  // false after constrain(): tieConstraints before the next step
  std::vector<double> invNodeMass_;  // per copy: 1 / (its group's mass) on a leader, 0 on a follower
  std::vector<std::int32_t> movingRuns_;  // a tied run: the nodes the step moves (all but followers), as runs [b, e)
  std::vector<double> offset0_;            // 4 per joint: the inserted offsets at insertion
  std::vector<std::size_t> insertStep_;    // per joint: the step of insertion
  std::vector<double> scratchForce_;
  SearchVote searchVote_ = nullptr;
  void* searchVoteCtx_ = nullptr;
  // setBookkeeping: what this rank books (all, by default), and the active elements it books and
  // the runs [b, e) of its joints, for the energies.
  std::size_t bookNodes_ = static_cast<std::size_t>(-1);
  std::vector<std::uint8_t> bookElement_, bookJoint_;
  std::vector<std::int32_t> bookActiveLeadConn_, bookJointRuns_;
  std::vector<CstReference> bookActiveRef_;
  bool booksElement(std::size_t e) const { return bookElement_.empty() || bookElement_[e]; }
  bool booksJoint(std::size_t j) const { return bookJoint_.empty() || bookJoint_[j]; }
  FdemParameters par_;
  double time_ = 0, dt_ = 0;
  std::vector<double> x0_, f_, fext_, fconst_, mass_, prescribed_;
  mutable std::vector<double> state_;  // (mutable: syncFollowers completes it when it is read)
  std::vector<double> invMass_;  // per copy: 1 / its mass
  std::vector<std::uint8_t> constrained_;
  std::vector<std::int32_t> constrainedList_;
  std::vector<std::int32_t> conn_;
  std::vector<CstReference> ref_;
  std::vector<Joint> joints_;
  // Fracture: the law, its state (and a scratch copy for evaluations that must not advance it).
  const JointLawEntry* law_ = nullptr;
  std::shared_ptr<const void> lawMaterial_;  // what the law's kernel reads (JointLawMaterial)
  JointStrength strength_;                   // its Mohr-Coulomb strength (the zone's growth)
  JointState jointState_, scratchState_;
  std::vector<std::int32_t> jointElements_;      // 2 per joint
  std::vector<std::int32_t> zoneEdgeJoints_;     // see zoneEdgeJoints()
  std::vector<std::uint8_t> zone_, removed_;     // per element
  std::vector<std::uint8_t> contactRegion_;      // per element: may touch (zone, and the continuum ring)
  // Elements still carrying forces: the CST loop runs over these copies (rebuilt on removal).
  std::vector<std::int32_t> activeConn_, activeIds_;
  std::vector<CstReference> activeRef_;
  // Contact: candidates (the contact region still in place), and the element pairs still held
  // by a joint (excluded from contact), sorted.
  ContactModel contact_, contactScratch_;
  std::vector<std::int32_t> contactCandidates_;
  std::vector<std::uint64_t> bondedPairs_;      // face pairs whose joint has no broken end
  std::vector<std::int32_t> nodeVertex_;         // node -> mesh vertex
  std::vector<std::int32_t> elementVertex_;      // 3 per element: the mesh vertex of each node
  std::vector<std::uint8_t> vertexDamaged_;      // a joint end at this vertex has damage > 0
  std::vector<std::uint8_t> jointDamagedSeen_;   // per joint: its damage onset has been booked
  // Since the last refresh of the contact candidates: the vertices whose joints changed (a damage
  // onset or a break: corner pairs there may no longer be held), and whether the candidates
  // themselves changed (removal, the zone's growth: a new search) or only the exclusions
  // (ContactModel::readmit, for the elements at those vertices and of the joints that broke).
  std::vector<std::uint8_t> exclusionVertex_, exclusionElement_;
  std::vector<std::int32_t> marked_;           // (scratch)
  std::vector<std::uint64_t> previousBonded_;  // (scratch)
  bool candidatesDirty_ = false;
  bool contactDirty_ = false;
  // A joint broke (or an element left) since the last refresh, so the pairs the joints hold face
  // to face changed; false: only damage onsets happened, which change the corner exclusions only.
  // Not archived: true after a restart, where the first refresh rebuilds the list (the same list).
  bool bondsChanged_ = true;
  std::size_t onsetsSeen_ = 0;                   // jointState_.onsets at the last scan
 public:
  // Contact exclusion (the search's predicate): pairs held by undamaged joints.
  bool heldTogether(std::int32_t a, std::int32_t b) const;

 private:
  bool heldAround(std::int32_t vertex, std::int32_t a, std::int32_t b) const;
  std::vector<std::int32_t> fanStart_, fanJoints_;  // per mesh vertex, its joints (CSR)

 private:
  FractureCounters counters_;
  bool trackEnergy_ = false;
  EnergyLedger energy_;
  std::vector<double> freeDof_;
  // Per node, the local damping coefficient (dampBondedOnly): a, or 0 on a broken element.
  std::vector<double> nodeDamping_;
  void refreshNodeDamping();
 public:
  // Nodes moving undamped (dampBondedOnly), for the output and tests.
  std::size_t undampedNodes() const {
    std::size_t n = 0;
    for (double a : nodeDamping_) n += a == 0.0;
    return n;
  }
};

}  // namespace breakout::fdem
