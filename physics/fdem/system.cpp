#include "physics/fdem/system.hpp"

#include "physics/fdem/zone_growth.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace breakout::fdem {

std::string FdemSystem::init(const FdemMesh& mesh, const FdemParameters& p) {
  par_ = p;
  bookNodes_ = static_cast<std::size_t>(-1);  // (a system books everything until setBookkeeping)
  bookElement_.clear(), bookJoint_.clear(), bookJointRuns_.clear();
  x0_ = mesh.x0;
  conn_ = mesh.triangles;
  joints_ = mesh.joints;
  const std::size_t nn = mesh.nodes(), ne = mesh.elements();
  state_.assign(4 * nn, 0.0);
  std::copy(x0_.begin(), x0_.end(), state_.begin());
  f_.assign(2 * nn, 0.0);
  fext_.assign(2 * nn, 0.0);
  fconst_.assign(2 * nn, 0.0);
  prescribed_.assign(2 * nn, 0.0);
  constrained_.assign(2 * nn, 0);
  constrainedList_.clear();
  mass_.assign(nn, 0.0);
  tieStart_.clear(), tieNodes_.clear(), tieMaster_.clear();
  followersStale_ = false;
  ref_.resize(ne);
  for (std::size_t e = 0; e < ne; ++e) {
    const double* a = &x0_[2 * conn_[3 * e]];
    const double* b = &x0_[2 * conn_[3 * e + 1]];
    const double* c = &x0_[2 * conn_[3 * e + 2]];
    if (!MakeReference(a, b, c, ref_[e])) {
      std::ostringstream s;
      s << "element " << e << " is inverted or degenerate at the start: nodes (" << a[0] << ", " << a[1] << "), (" << b[0]
        << ", " << b[1] << "), (" << c[0] << ", " << c[1] << "), signed area " << ref_[e].area0 << " m^2";
      return s.str();
    }
  }
  CstLumpedMass(ne, conn_.data(), ref_.data(), par_.rho, mass_.data());
  invMass_.resize(nn);
  for (std::size_t n = 0; n < nn; ++n) invMass_[n] = 1.0 / mass_[n];

  if (std::string error = initJoints(mesh); !error.empty()) return error;
  jointState_ = JointState();
  onsetsSeen_ = 0;
  jointState_.resize(joints_.size());
  offset0_.assign(4 * joints_.size(), 0.0);
  insertStep_.assign(joints_.size(), 0);
  relaxStart_.assign(joints_.size(), kNever);
  relaxing_.clear();
  onsetsRelaxSeen_ = onsetsGrowSeen_ = 0;
  stepCount_ = 0;
  growth_.converted = growth_.events = growth_.clippedEnds = growth_.insertedEnds = growth_.nearPeakEnds = 0;
  removed_.assign(ne, 0);
  counters_ = FractureCounters();
  energy_ = EnergyLedger();
  freeDof_.clear();
  for (const auto& r : ref_) counters_.intactArea += r.area0;
  rebuildActive();
  if (par_.contact) {
    double h = 0;
    for (const auto& r : ref_) h += std::sqrt(2.0 * r.area0);  // the edge of a right isosceles triangle of that area
    contact_ = ContactModel(par_.contactParameters,
                            par_.contactBuffer > 0 ? par_.contactBuffer : DefaultContactBuffer(h / std::max<std::size_t>(ne, 1)));
  }
  initVertexMaps(mesh);
  rebuildZoneMaps();
  rebuildTies();
  contactDirty_ = candidatesDirty_ = par_.contact;  // the candidates are built before the first step
  exclusionVertex_.assign(vertexDamaged_.size(), 0);
  exclusionElement_.assign(ref_.size(), 0);
  nodeDamping_.clear();
  if (par_.damping == Damping::Local && par_.dampBondedOnly) refreshNodeDamping();
  return "";
}

// The joint law and which joints act: all of the mesh's, or on a mesh split everywhere with a
// zone smaller than the mesh, those touching the zone (the others wait for the zone's growth).
std::string FdemSystem::initJoints(const FdemMesh& mesh) {
  const std::size_t ne = mesh.elements();
  law_ = FindJointLaw(par_.jointLaw.name);
  if (!law_) {
    std::string names;
    for (const auto& n : JointLawNames()) names += (names.empty() ? "" : ", ") + n;
    return "unknown joint law '" + par_.jointLaw.name + "' (registered: " + names + ")";
  }
  lawMaterial_ = JointLawMaterial(par_.jointLaw, par_.joint, &strength_);  // built once, not per step
  if (!lawMaterial_) return "joint law '" + par_.jointLaw.name + "' was given the parameters of another law";
  zone_ = mesh.fractureZone;
  zone_.resize(ne, 0);
  allJoints_.clear(), allJointElements_.clear(), activeJointOf_.clear(), elementJoints_.clear();
  if (mesh.splitEverywhere && std::find(zone_.begin(), zone_.end(), 0) != zone_.end()) {
    allJoints_ = mesh.joints;
    allJointElements_ = mesh.jointElements;
    activeJointOf_.assign(allJoints_.size(), -1);
    elementJoints_.assign(3 * ne, -1);
    joints_.clear(), jointElements_.clear();
    for (std::size_t k = 0; k < allJoints_.size(); ++k) {
      const std::int32_t e1 = allJointElements_[2 * k], e2 = allJointElements_[2 * k + 1];
      for (std::int32_t e : {e1, e2})
        for (int i = 0; i < 3; ++i)
          if (elementJoints_[3 * e + i] < 0) {
            elementJoints_[3 * e + i] = static_cast<std::int32_t>(k);
            break;
          }
      if (!zone_[e1] && !zone_[e2]) continue;
      activeJointOf_[k] = static_cast<std::int32_t>(joints_.size());
      joints_.push_back(allJoints_[k]);
      jointElements_.push_back(e1), jointElements_.push_back(e2);
    }
  } else {
    jointElements_ = mesh.jointElements;
  }
  return "";
}

// The mesh vertex of every node and element corner, and the elements at each vertex (CSR), for
// the zone's growth and the contact's exclusions.
void FdemSystem::initVertexMaps(const FdemMesh& mesh) {
  const std::size_t nn = mesh.nodes();
  contactCandidates_.clear();
  bondedPairs_.clear();
  nodeVertex_ = mesh.nodeVertex;
  if (nodeVertex_.size() != nn)  // a mesh built by hand (tests, bench): every node its own vertex
    for (std::size_t n = nodeVertex_.size(); n < nn; ++n) nodeVertex_.push_back(static_cast<std::int32_t>(n));
  elementVertex_.resize(conn_.size());
  for (std::size_t k = 0; k < conn_.size(); ++k) elementVertex_[k] = nodeVertex_[conn_[k]];
  vertexDamaged_.assign(nodeVertex_.empty() ? 0 : *std::max_element(nodeVertex_.begin(), nodeVertex_.end()) + 1, 0);
  jointDamagedSeen_.assign(joints_.size(), 0);
  {  // the elements at each mesh vertex (CSR), for the zone's growth
    vertexElementStart_.assign(vertexDamaged_.size() + 1, 0);
    for (const std::int32_t v : elementVertex_) ++vertexElementStart_[v + 1];
    for (std::size_t v = 0; v + 1 < vertexElementStart_.size(); ++v) vertexElementStart_[v + 1] += vertexElementStart_[v];
    vertexElements_.resize(elementVertex_.size());
    nodeElement_.assign(nn, 0);
    for (std::size_t k = 0; k < conn_.size(); ++k) nodeElement_[conn_[k]] = static_cast<std::int32_t>(k / 3);
    std::vector<std::int32_t> fill(vertexElementStart_.begin(), vertexElementStart_.end() - 1);
    for (std::size_t k = 0; k < elementVertex_.size(); ++k) vertexElements_[fill[elementVertex_[k]]++] = static_cast<std::int32_t>(k / 3);
  }
}

void FdemSystem::rebuildActive() {
  activeConn_.clear();
  activeRef_.clear();
  activeIds_.clear();
  for (std::size_t e = 0; e < ref_.size(); ++e) {
    if (removed_[e]) continue;
    activeIds_.push_back(static_cast<std::int32_t>(e));
    activeRef_.push_back(ref_[e]);
    for (int k = 0; k < 3; ++k) activeConn_.push_back(conn_[3 * e + k]);
  }
  mapToLeaders(activeConn_, activeLeadConn_);
  bookActiveRef_.clear(), bookActiveLeadConn_.clear();
  if (!bookElement_.empty())
    for (std::size_t k = 0; k < activeIds_.size(); ++k)
      if (bookElement_[activeIds_[k]]) {
        bookActiveRef_.push_back(activeRef_[k]);
        for (int q = 0; q < 3; ++q) bookActiveLeadConn_.push_back(activeLeadConn_[3 * k + q]);
      }
}

void FdemSystem::setBookkeeping(std::size_t nodes, std::vector<std::uint8_t> elements, std::vector<std::uint8_t> joints) {
  bookNodes_ = nodes;
  bookElement_ = std::move(elements);
  bookJoint_ = std::move(joints);
  bookJointRuns_.clear();
  for (std::size_t j = 0; j < bookJoint_.size(); ++j)
    if (bookJoint_[j]) {
      if (bookJointRuns_.empty() || bookJointRuns_.back() != static_cast<std::int32_t>(j))
        bookJointRuns_.push_back(static_cast<std::int32_t>(j)), bookJointRuns_.push_back(static_cast<std::int32_t>(j + 1));
      else
        bookJointRuns_.back() = static_cast<std::int32_t>(j + 1);
    }
  freeDof_.clear();  // (the ledger's mask: rebuilt by the next tracked step)
  rebuildActive();
  counters_.intactArea = 0;
  for (std::size_t e = 0; e < ref_.size(); ++e)
    if (booksElement(e)) counters_.intactArea += ref_[e].area0;
  contact_.setBooked(bookElement_);
}

void FdemSystem::mapToLeaders(const std::vector<std::int32_t>& copies, std::vector<std::int32_t>& leaders) const {
  leaders.resize(copies.size());
  for (std::size_t k = 0; k < copies.size(); ++k) leaders[k] = tieMaster_.empty() ? copies[k] : tieMaster_[copies[k]];
}

// What follows from the zone: its edge (zoneEdgeJoints), the contact region, the joints at each
// mesh vertex (heldAround). Rebuilt when the zone grows.
void FdemSystem::rebuildZoneMaps() {
  const std::size_t ne = ref_.size(), nj = jointElements_.size() / 2;
  {  // the zone's edge: its elements with an interface joint, and every joint of theirs
    std::vector<std::uint8_t> edge(ne, 0);
    for (std::size_t j = 0; j < nj; ++j) {
      const auto e1 = jointElements_[2 * j], e2 = jointElements_[2 * j + 1];
      if (e1 >= 0 && e2 >= 0 && zone_[e1] != zone_[e2]) edge[zone_[e1] ? e1 : e2] = 1;
    }
    zoneEdgeJoints_.clear();
    for (std::size_t j = 0; j < nj; ++j) {
      const auto e1 = jointElements_[2 * j], e2 = jointElements_[2 * j + 1];
      if ((e1 >= 0 && edge[e1]) || (e2 >= 0 && edge[e2])) zoneEdgeJoints_.push_back(static_cast<std::int32_t>(j));
    }
  }
  // Contact region: the fracture zone and the ring of continuum elements with a vertex on it.
  // An element of the zone's edge whose joint with the continuum breaks meets those elements
  // first; without them it would move into the continuum unopposed.
  {
    std::vector<std::uint8_t> zoneVertex(vertexDamaged_.size(), 0);
    for (std::size_t e = 0; e < ne; ++e)
      if (zone_[e])
        for (int k = 0; k < 3; ++k) zoneVertex[elementVertex_[3 * e + k]] = 1;
    contactRegion_.assign(ne, 0);
    for (std::size_t e = 0; e < ne; ++e)
      for (int k = 0; k < 3; ++k) contactRegion_[e] |= zoneVertex[elementVertex_[3 * e + k]];
  }
  // The joints at each mesh vertex (CSR), for heldAround.
  fanStart_.assign(vertexDamaged_.size() + 1, 0);
  for (const Joint& J : joints_) ++fanStart_[nodeVertex_[J.a1] + 1], ++fanStart_[nodeVertex_[J.b1] + 1];
  for (std::size_t v = 0; v + 1 < fanStart_.size(); ++v) fanStart_[v + 1] += fanStart_[v];
  fanJoints_.resize(fanStart_.back());
  {
    std::vector<std::int32_t> fill(fanStart_.begin(), fanStart_.end() - 1);
    for (std::size_t j = 0; j < joints_.size(); ++j)
      for (std::int32_t n : {joints_[j].a1, joints_[j].b1}) fanJoints_[fill[nodeVertex_[n]]++] = static_cast<std::int32_t>(j);
  }
}

// The continuum's copies at each mesh vertex form a group that moves as one node (rebuildLeadMaps,
// syncFollowers): a group's first copy leads, the others follow. A vertex with one continuum element
// has no group (its copy is that element's node alone, as a shared node would be).
void FdemSystem::rebuildTies() {
  syncFollowers();  // (under the groups before the change)
  tieStart_.clear(), tieNodes_.clear(), tieMaster_.clear();
  if (growable()) groupCopies();
  rebuildLeadMaps();
}

void FdemSystem::groupCopies() {
  const std::size_t nv = vertexDamaged_.size(), ne = ref_.size();
  std::vector<std::int32_t> first(nv + 1, 0), list;
  for (std::size_t e = 0; e < ne; ++e)
    if (!zone_[e])
      for (int k = 0; k < 3; ++k) ++first[elementVertex_[3 * e + k] + 1];
  for (std::size_t v = 0; v < nv; ++v) first[v + 1] += first[v];
  list.resize(first.back());
  {
    std::vector<std::int32_t> fill(first.begin(), first.end() - 1);
    for (std::size_t e = 0; e < ne; ++e)
      if (!zone_[e])
        for (int k = 0; k < 3; ++k) list[fill[elementVertex_[3 * e + k]]++] = conn_[3 * e + k];
  }
  tieMaster_.resize(nodes());
  for (std::size_t n = 0; n < nodes(); ++n) tieMaster_[n] = static_cast<std::int32_t>(n);
  tieStart_.push_back(0);
  for (std::size_t v = 0; v < nv; ++v) {
    if (first[v + 1] - first[v] < 2) continue;
    for (std::int32_t i = first[v]; i < first[v + 1]; ++i) {
      tieNodes_.push_back(list[i]);
      tieMaster_[list[i]] = list[first[v]];
    }
    tieStart_.push_back(static_cast<std::int32_t>(tieNodes_.size()));
  }
}

// The force loops' view of the groups: every element corner and joint node that is a follower
// addresses its leader instead, so a group's forces sum on its leader as they would on a shared
// node, and the step moves the leader alone.
void FdemSystem::rebuildLeadMaps() {
  mapToLeaders(conn_, leadConn_);
  mapToLeaders(activeConn_, activeLeadConn_);
  leadJoints_ = joints_;
  if (!tieMaster_.empty())
    for (Joint& J : leadJoints_) J.a1 = tieMaster_[J.a1], J.b1 = tieMaster_[J.b1], J.a2 = tieMaster_[J.a2], J.b2 = tieMaster_[J.b2];
  refreshNodeMasses();
  loadsFolded_ = false;
  constraintsTied_ = false;
}

void FdemSystem::refreshMasses() {
  for (std::size_t n = 0; n < mass_.size(); ++n) invMass_[n] = 1.0 / mass_[n];
  refreshNodeMasses();
}

// A leader moves with its group's mass M = sum of its copies' (inverse 1/M), a follower not at
// all (0: it takes its leader's state when read).
void FdemSystem::refreshNodeMasses() {
  invNodeMass_ = invMass_;
  for (std::size_t g = 0; g + 1 < tieStart_.size(); ++g) {
    double M = 0;
    for (std::int32_t i = tieStart_[g]; i < tieStart_[g + 1]; ++i) M += mass_[tieNodes_[i]], invNodeMass_[tieNodes_[i]] = 0.0;
    invNodeMass_[tieNodes_[tieStart_[g]]] = 1.0 / M;
  }
  movingRuns_.clear();
  if (tieStart_.size() > 1)
    for (std::size_t n = 0; n < nodes(); ++n) {
      if (tiedFollower(n)) continue;
      if (movingRuns_.empty() || movingRuns_.back() != static_cast<std::int32_t>(n))
        movingRuns_.push_back(static_cast<std::int32_t>(n)), movingRuns_.push_back(static_cast<std::int32_t>(n));
      ++movingRuns_.back();
    }
}

// The group's loads sum on its leader.
void FdemSystem::foldLoads() {
  fextLead_ = fext_, fconstLead_ = fconst_;
  for (std::size_t g = 0; g + 1 < tieStart_.size(); ++g) {
    const std::int32_t lead = tieNodes_[tieStart_[g]];
    for (std::int32_t i = tieStart_[g] + 1; i < tieStart_[g + 1]; ++i)
      for (int c = 0; c < 2; ++c) {
        const std::int32_t d = 2 * tieNodes_[i] + c;
        fextLead_[2 * lead + c] += fext_[d], fconstLead_[2 * lead + c] += fconst_[d];
        fextLead_[d] = fconstLead_[d] = 0.0;
      }
  }
  loadsFolded_ = true;
}

void FdemSystem::constrain(std::size_t node, int component, double velocity) {
  const std::size_t dof = 2 * node + component;
  if (!constrained_[dof]) constrainedList_.push_back(static_cast<std::int32_t>(dof));
  constrained_[dof] = 1;
  prescribed_[dof] = velocity;
  freeDof_.clear();  // rebuilt by the next tracked step
  state_[2 * nodes() + dof] = velocity;
  constraintsTied_ = tieStart_.size() < 2;
}

// A group is one node: a constraint on one of its copies holds them all (the first constrained
// copy's prescribed velocity; a label constrains every copy at its vertices alike).
void FdemSystem::tieConstraints() {
  for (std::size_t g = 0; g + 1 < tieStart_.size(); ++g)
    for (int c = 0; c < 2; ++c) {
      std::int32_t held = -1;
      for (std::int32_t i = tieStart_[g]; i < tieStart_[g + 1] && held < 0; ++i)
        if (constrained_[2 * tieNodes_[i] + c]) held = 2 * tieNodes_[i] + c;
      if (held < 0) continue;
      for (std::int32_t i = tieStart_[g]; i < tieStart_[g + 1]; ++i) {
        const std::int32_t d = 2 * tieNodes_[i] + c;
        if (!constrained_[d]) constrainedList_.push_back(d), constrained_[d] = 1, freeDof_.clear();
        prescribed_[d] = prescribed_[held];
        state_[2 * nodes() + d] = prescribed_[held];
      }
    }
  constraintsTied_ = true;
}

// The followers take their leader's state: only when the state is read, not every step.
void FdemSystem::syncFollowers() const {
  if (!followersStale_) return;
  followersStale_ = false;
  double* X = state_.data();
  double* V = X + 2 * nodes();
  for (std::size_t g = 0; g + 1 < tieStart_.size(); ++g) {
    const std::int32_t lead = tieNodes_[tieStart_[g]];
    for (std::int32_t i = tieStart_[g] + 1; i < tieStart_[g + 1]; ++i)
      for (int c = 0; c < 2; ++c) X[2 * tieNodes_[i] + c] = X[2 * lead + c], V[2 * tieNodes_[i] + c] = V[2 * lead + c];
  }
}

std::array<double, 3> FdemSystem::elementStress(std::size_t e) const {
  CstMaterial elastic = par_.cst;
  elastic.damping = 0;
  const std::int32_t* t = &conn_[3 * e];
  const double* X = x();
  const double* V = v();
  const Mat2 T = CstStress(elastic, ref_[e], &X[2 * t[0]], &X[2 * t[1]], &X[2 * t[2]], &V[2 * t[0]], &V[2 * t[1]],
                           &V[2 * t[2]], nullptr);
  return {T(0, 0), T(1, 1), T(0, 1)};
}

double FdemSystem::utilisation(std::size_t e) const {
  const auto s = elementStress(e);
  return FailureUtilisation(s[0], s[1], s[2], strength_.cohesion, strength_.tanPhi, strength_.ft);
}

std::size_t FdemSystem::growZone(double lambda) { return growZone(true, lambda); }

// stress: the stress rule too (else only the damage at the edge, which step() applies at once).
std::size_t FdemSystem::growZone(bool stress, double lambda) {
  // (A law without a strength has no envelope to approach: the zone does not grow.)
  if (!growable() || growth_.threshold <= 0 || !law_ || !law_->strength) return 0;
  const std::size_t ne = ref_.size();
  std::vector<std::uint8_t>& join = joinMark_;
  join.assign(ne, 0);
  bool any = false;
  for (std::size_t e = 0; stress && e < ne; ++e)
    if (!zone_[e] && utilisation(e) >= growth_.threshold) join[e] = 1, any = true;
  // Damage at the zone's edge: every continuum neighbour of the damaged joint's elements joins.
  for (const auto j : zoneEdgeJoints_) {
    if (jointState_.damage[2 * j] <= 0 && jointState_.damage[2 * j + 1] <= 0 && !jointState_.broken[j]) continue;
    for (int s = 0; s < 2; ++s) {
      const std::int32_t e = jointElements_[2 * j + s];
      for (int i = 0; i < 3; ++i) {
        const std::int32_t k = elementJoints_[3 * e + i];
        if (k < 0) continue;
        const std::int32_t other = allJointElements_[2 * k] == e ? allJointElements_[2 * k + 1] : allJointElements_[2 * k];
        if (!zone_[other]) join[other] = 1, any = true;
      }
    }
  }
  if (!any) return 0;
  std::vector<std::int32_t> list;
  for (std::size_t e = 0; e < ne; ++e)
    if (join[e]) list.push_back(static_cast<std::int32_t>(e));
  if (list.empty()) return 0;
  joinZone(list, lambda);
  growth_.converted += list.size();
  ++growth_.events;
  return list.size();
}

// The new joints' end forces are chosen so that no node's force jumps. Before the join, the
// continuum's copies at a vertex move as one node under the group's force F_G; after it, each
// copy of a joining element (and the rest of the group, if any stays tied) is a node of its own.
// At each vertex the new joints' end forces g solve, for every node k there,
//     f_k + sum_j s_kj g_j = (m_k / M_G) F_G        (s_kj = +1 on a joint's side 1, -1 on side 2)
// with f_k the node's force without the new joints: every node keeps the acceleration F_G/M_G it
// had. A fan has one more joint than equations of rank (or its equations are inconsistent where
// a copy has no new joint): of the least-squares solutions, the one nearest the tractions of the
// two elements' mean stress (the minimum-norm correction, a complete orthogonal decomposition).
// The end force g = (L/2)(sigma n + tau u) gives the end's tractions, and the law's InsertionOffsets its
// offsets. (The mean-stress tractions alone left jumps of 25-50 % of a node's force on the 3 mm
// TWC mesh, where neighbouring elements' stresses differ that much.)
// The new joint ends at one vertex (joinZone): the offsets that start them at the state of the
// rock with no force jump. The copies that join become nodes of their own, those that stay tied
// one node; the ends' forces g solve A g = the nodes' shares of the vertex's force less their own,
// nearest (least squares) to the mean-stress forces E.g.
void FdemSystem::insertEndOffsets(NewJointEnd* ends, std::size_t count, const std::vector<double>& F,
                                  const std::vector<std::uint8_t>& joining) {
  const std::int32_t vtx = ends[0].vertex;
  std::vector<std::int32_t> copies;  // the continuum's copies at the vertex before the join
  for (std::int32_t q = vertexElementStart_[vtx]; q < vertexElementStart_[vtx + 1]; ++q) {
    const std::int32_t e = vertexElements_[q];
    if (zone_[e]) continue;  // (zone_ still holds the state before the join)
    for (int c = 0; c < 3; ++c)
      if (elementVertex_[3 * e + c] == vtx) copies.push_back(conn_[3 * e + c]);
  }
  double FG[2] = {0, 0}, MG = 0;
  for (const std::int32_t n : copies) FG[0] += F[2 * n], FG[1] += F[2 * n + 1], MG += mass_[n];
  // Nodes: each joining copy, and the copies that stay tied as one (index 0 if any).
  auto elementOfCopy = [&](std::int32_t n) { return nodeElement_[n]; };  // split everywhere: one element per node
  std::vector<std::int32_t> nodeOf;  // copy -> position in `nodes` (parallel to copies)
  std::vector<double> nodeForce, nodeMass;
  bool anyTied = false;
  for (const std::int32_t n : copies) anyTied |= !joining[elementOfCopy(n)];
  const int tiedNode = anyTied ? 0 : -1;
  if (anyTied) nodeForce.assign(2, 0.0), nodeMass.assign(1, 0.0);
  nodeOf.resize(copies.size());
  for (std::size_t c = 0; c < copies.size(); ++c) {
    const std::int32_t n = copies[c];
    if (!joining[elementOfCopy(n)]) {
      nodeOf[c] = tiedNode;
      nodeForce[0] += F[2 * n], nodeForce[1] += F[2 * n + 1], nodeMass[0] += mass_[n];
    } else {
      nodeOf[c] = static_cast<std::int32_t>(nodeMass.size());
      nodeForce.push_back(F[2 * n]), nodeForce.push_back(F[2 * n + 1]), nodeMass.push_back(mass_[n]);
    }
  }
  auto nodeIndex = [&](std::int32_t n) {
    for (std::size_t c = 0; c < copies.size(); ++c)
      if (copies[c] == n) return nodeOf[c];
    return std::int32_t{-1};
  };
  const int N = static_cast<int>(nodeMass.size()), Jn = static_cast<int>(count);
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2 * N, 2 * Jn);
  Eigen::VectorXd rhs(2 * N), g0(2 * Jn);
  for (int k = 0; k < N; ++k)
    for (int c = 0; c < 2; ++c) rhs[2 * k + c] = nodeMass[k] / MG * FG[c] - nodeForce[2 * k + c];
  for (int q = 0; q < Jn; ++q) {
    const NewJointEnd& E = ends[q];
    const Joint& J = joints_[E.joint];
    const std::int32_t one = nodeIndex(E.end == 0 ? J.a1 : J.b1), two = nodeIndex(E.end == 0 ? J.a2 : J.b2);
    for (int c = 0; c < 2; ++c) {
      if (one >= 0) A(2 * one + c, 2 * q + c) += 1.0;
      if (two >= 0) A(2 * two + c, 2 * q + c) -= 1.0;
      g0[2 * q + c] = E.g[c];
    }
  }
  const Eigen::VectorXd g = g0 + A.completeOrthogonalDecomposition().solve(rhs - A * g0);
  for (int q = 0; q < Jn; ++q) {
    NewJointEnd& E = ends[q];
    const Joint& J = joints_[E.joint];
    const double sigma = (g[2 * q] * E.nx + g[2 * q + 1] * E.ny) / E.w, tau = (g[2 * q] * E.ux + g[2 * q + 1] * E.uy) / E.w;
    double d0 = 0, s0 = 0;
    if (law_->insertionOffsets && !law_->insertionOffsets(lawMaterial_.get(), J.h, sigma, tau, d0, s0))
      ++growth_.clippedEnds;
    const double fs = strength_.cohesion + std::max(0.0, -sigma) * strength_.tanPhi;
    ++growth_.insertedEnds, growth_.nearPeakEnds += fs > 0 && std::max(sigma / strength_.ft, std::fabs(tau) / fs) >= 0.9;
    offset0_[4 * E.joint + 2 * E.end] = d0, offset0_[4 * E.joint + 2 * E.end + 1] = s0;
  }
}

void FdemSystem::joinZone(const std::vector<std::int32_t>& elements, double lambda) {
  if (!growable()) return;
  const double* X = x();
  const std::size_t first = joints_.size(), nn = nodes();
  std::vector<std::int32_t> fresh;
  for (const std::int32_t e : elements)
    if (!zone_[e]) fresh.push_back(e);
  if (fresh.empty()) return;
  // Every node's force now (the joints that act, contact read-only, the loads at lambda).
  std::vector<double>& F = scratchForce_;
  F.assign(fconst_.begin(), fconst_.end());
  if (!addForces(X, v(), F.data(), nullptr, false, par_.cst, true)) return;  // an inverted element: the step reports it
  for (std::size_t i = 0; i < 2 * nn; ++i) F[i] += lambda * fext_[i];
  std::vector<std::uint8_t>& joining = joinMark_;
  joining.assign(ref_.size(), 0);
  for (const std::int32_t e : fresh) joining[e] = 1;
  // The new joints, their geometry and mean-stress end forces (the regularisation's target).
  std::vector<NewJointEnd> ends;
  for (const std::int32_t e : fresh)
    for (int i = 0; i < 3; ++i) {
      const std::int32_t k = elementJoints_[3 * e + i];
      if (k < 0 || activeJointOf_[k] >= 0) continue;
      const Joint& J = allJoints_[k];
      const std::int32_t e1 = allJointElements_[2 * k], e2 = allJointElements_[2 * k + 1];
      const auto s1 = elementStress(e1), s2 = elementStress(e2);
      const double T[3] = {0.5 * (s1[0] + s2[0]), 0.5 * (s1[1] + s2[1]), 0.5 * (s1[2] + s2[2])};
      // The kernel's geometry (laws/munjiza_mixed.hpp): mean edge direction u, normal n from 1 to 2.
      const double tx = 0.5 * (X[2 * J.b1] - X[2 * J.a1] + X[2 * J.b2] - X[2 * J.a2]);
      const double ty = 0.5 * (X[2 * J.b1 + 1] - X[2 * J.a1 + 1] + X[2 * J.b2 + 1] - X[2 * J.a2 + 1]);
      const double L = std::sqrt(tx * tx + ty * ty), ux = tx / L, uy = ty / L, nx = uy, ny = -ux;
      const double tnx = T[0] * nx + T[2] * ny, tny = T[2] * nx + T[1] * ny;  // T n
      const std::int32_t j = static_cast<std::int32_t>(joints_.size());
      for (int end = 0; end < 2; ++end)
        ends.push_back({j, end, nodeVertex_[end == 0 ? J.a1 : J.b1], nx, ny, ux, uy, 0.5 * L, {0.5 * L * tnx, 0.5 * L * tny}});
      activeJointOf_[k] = j;
      joints_.push_back(J);
      jointElements_.push_back(e1), jointElements_.push_back(e2);
      for (int q = 0; q < 4; ++q) offset0_.push_back(0.0);
      insertStep_.push_back(stepCount_);
      relaxStart_.push_back(kNever);
    }
  // Per vertex: its nodes after the join, their targets, the equations.
  std::sort(ends.begin(), ends.end(), [](const NewJointEnd& p, const NewJointEnd& q) { return p.vertex < q.vertex; });
  for (std::size_t lo = 0; lo < ends.size();) {
    std::size_t hi = lo;
    while (hi < ends.size() && ends[hi].vertex == ends[lo].vertex) ++hi;
    insertEndOffsets(&ends[lo], hi - lo, F, joining);
    lo = hi;
  }
  for (const std::int32_t e : fresh) zone_[e] = 1;
  const std::size_t nj = joints_.size();
  jointState_.resize(nj);
  std::copy(offset0_.begin() + 4 * first, offset0_.end(), jointState_.offset.begin() + 4 * first);
  if (nj > first) jointState_.offsetBegin = std::min(jointState_.offsetBegin, first);
  jointDamagedSeen_.resize(nj, 0);
  energy_.inserted += law_->storedEnergy(first, nj, joints_.data(), lawMaterial_.get(), jointState_, X);
  rebuildZoneMaps();
  rebuildTies();
  contactDirty_ = candidatesDirty_ = par_.contact;
  if (!nodeDamping_.empty()) refreshNodeDamping();
}

// An inserted joint keeps its offsets while it is intact. From its damage onset they fall
// linearly to zero over relaxSteps steps, so that its closure and slip become geometric before it
// breaks, and contact, which sees only the geometry, takes over the traction as it would from a
// joint that acted from the start (zone_growth.hpp). The change of their stored energy at fixed
// positions is the relaxation's work (EnergyLedger::inserted).
void FdemSystem::noteRelaxStarts() {
  const double* D = jointState_.damage.data();
  for (std::size_t j = jointState_.offsetBegin; j < joints_.size(); ++j) {
    if (relaxStart_[j] != kNever || (D[2 * j] == 0 && D[2 * j + 1] == 0 && !jointState_.broken[j])) continue;
    if (offset0_[4 * j] == 0 && offset0_[4 * j + 1] == 0 && offset0_[4 * j + 2] == 0 && offset0_[4 * j + 3] == 0) continue;
    relaxStart_[j] = stepCount_;
    relaxing_.push_back(static_cast<std::int32_t>(j));
  }
}

void FdemSystem::relaxOffsets() {
  const double* X = state_.data();  // (the leaders: leadJoints_)
  std::size_t keep = 0;
  for (const std::int32_t j : relaxing_) {
    const double W0 = trackEnergy_ ? law_->storedEnergy(j, j + 1, leadJoints_.data(), lawMaterial_.get(), jointState_, X) : 0.0;
    const std::size_t age = stepCount_ - relaxStart_[j];
    const double s = age >= static_cast<std::size_t>(growth_.relaxSteps)
                         ? 0.0
                         : 1.0 - static_cast<double>(age) / static_cast<double>(growth_.relaxSteps);
    for (int q = 0; q < 4; ++q) jointState_.offset[4 * j + q] = offset0_[4 * j + q] * s;
    if (trackEnergy_)
      energy_.inserted += law_->storedEnergy(j, j + 1, leadJoints_.data(), lawMaterial_.get(), jointState_, X) - W0;
    if (s > 0) relaxing_[keep++] = j;
  }
  relaxing_.resize(keep);
}

namespace {
std::uint64_t PairKey(std::int32_t a, std::int32_t b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) | static_cast<std::uint32_t>(b);
}
bool HeldByJoint(std::int32_t a, std::int32_t b, const void* ctx) {
  return static_cast<const FdemSystem*>(ctx)->heldTogether(a, b);
}
}  // namespace

// Contact candidates: every fracture-zone element still in place and the continuum elements
// touching the zone (contactRegion_). Pairs with a node in common never reach this predicate
// (the search skips them: continuum neighbours). Excluded from contact: pairs
// still held together by joints -- face neighbours while neither end of their joint is broken,
// and corner neighbours (one mesh vertex in common) while a chain of undamaged joints around that
// vertex links them (heldAround): their node copies are then held at one point, so they cannot
// overlap by more than the penalties' compliance. A corner pair joins contact at the damage onset
// of the last joint linking it, while its overlap is still that compliance, so the hand-over from
// joint to contact is smooth. Waiting for the joint to break is not: by then a mode II break has slipped
// tens of microns, corner neighbours overlap by as much, and switching contact on over such an
// overlap creates its penalty energy out of nothing (measured in the TWC: 300 J/m of contact
// energy against 60 J/m of strain energy at the first break, and the run blew up).
bool FdemSystem::heldTogether(std::int32_t a, std::int32_t b) const {
  const std::int32_t* va = &elementVertex_[3 * a];
  const std::int32_t* vb = &elementVertex_[3 * b];
  int shared = 0;
  std::int32_t vertex = -1;
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k)
      if (va[i] == vb[k]) ++shared, vertex = va[i];
  if (shared >= 2)  // face neighbours: held by their joint, or tied as continuum elements
    return (!zone_[a] && !zone_[b] && growable()) ||
           std::binary_search(bondedPairs_.begin(), bondedPairs_.end(), PairKey(a, b));
  if (shared == 1) return heldAround(vertex, a, b);
  return false;
}

// Corner neighbours a and b (common vertex v) are held while a chain of undamaged joints around
// v links them: the node copies at v with its undamaged joints' ends as links (a small
// union-find), the nodes of a and b at v in one component. Such a chain bounds their relative motion by the penalties'
// compliance, so they cannot overlap by more; once both ways round v hold a damaged joint they
// join contact, while the overlap is still that compliance (the damage onset of the last link).
bool FdemSystem::heldAround(std::int32_t v, std::int32_t a, std::int32_t b) const {
  // The links are between the node copies at v: an undamaged joint end at v ties its two copies,
  // and the continuum's elements at v share one node, so a zone element and a continuum element
  // are held when a chain of joints reaches that node.
  constexpr int kMax = 32;
  std::int32_t node[kMax];
  int parent[kMax], m = 0;
  auto index = [&](std::int32_t n) {
    for (int i = 0; i < m; ++i)
      if (node[i] == n) return i;
    if (m == kMax) return -1;
    node[m] = n, parent[m] = m;
    return m++;
  };
  auto root = [&](int i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  // Tied continuum copies are one node (their group's leader).
  auto lead = [&](std::int32_t n) { return tieMaster_.empty() ? n : tieMaster_[n]; };
  auto nodeAt = [&](std::int32_t e) {
    for (int k = 0; k < 3; ++k)
      if (elementVertex_[3 * e + k] == v) return lead(conn_[3 * e + k]);
    return std::int32_t{-1};
  };
  const double* D = jointState_.damage.data();
  for (std::int32_t k = fanStart_[v]; k < fanStart_[v + 1]; ++k) {
    const std::int32_t j = fanJoints_[k];
    if (D[2 * j] > 0 || D[2 * j + 1] > 0 || jointState_.broken[j]) continue;
    const Joint& J = joints_[j];
    const bool atA = nodeVertex_[J.a1] == v;
    const int i0 = index(lead(atA ? J.a1 : J.b1)), i1 = index(lead(atA ? J.a2 : J.b2));
    if (i0 < 0 || i1 < 0) return false;  // an unusually large fan: let contact decide
    parent[root(i0)] = root(i1);
  }
  const std::int32_t na = nodeAt(a), nb = nodeAt(b);
  if (na < 0 || nb < 0) return false;
  if (na == nb) return true;
  const int ia = index(na), ib = index(nb);
  return ia >= 0 && ib >= 0 && root(ia) == root(ib);
}

void FdemSystem::refreshContactCandidates() {
  // Only the exclusions changed: the face pairs whose joint broke since (they leave bondedPairs_)
  // and the elements at the vertices whose joints changed are asked again, without a search.
  const bool readmit = !candidatesDirty_ && contact_.search().valid();
  // After damage onsets alone (most calls: an onset every ~15 steps in a fracturing UCS) the face
  // pairs and the candidates are what they were: only the corner exclusions below change.
  const bool rebuild = !readmit || bondsChanged_;
  if (readmit && rebuild) previousBonded_.assign(bondedPairs_.begin(), bondedPairs_.end());
  if (rebuild) {
    bondedPairs_.clear();
    std::size_t broken = 0;
    for (std::size_t j = 0; j < joints_.size(); ++j) {
      const std::int32_t a = jointElements_[2 * j], b = jointElements_[2 * j + 1];
      if (jointState_.broken[j] == 3) ++broken;
      // A face pair stays with its joint until an end breaks: the joint carries the closing
      // penalty whatever its damage (laws/munjiza_mixed.hpp), and two triangles on either side of a straight
      // edge cannot overlap by sliding along it, only by the closure, which p_c = p_n a/(6h) hands
      // over without a jump. (Contact on top of a damaged joint doubled the closing stiffness and
      // was most of the contact work before anything broke.)
      if (!jointState_.broken[j] && !removed_[a] && !removed_[b]) bondedPairs_.push_back(PairKey(a, b));
    }
    std::sort(bondedPairs_.begin(), bondedPairs_.end());
    counters_.brokenJoints = broken;
    contactCandidates_.clear();
    for (std::size_t e = 0; e < ref_.size(); ++e)
      if (contactRegion_[e] && !removed_[e]) contactCandidates_.push_back(static_cast<std::int32_t>(e));
  } else {
    previousBonded_.clear();  // (no face pair left the joints: nothing to mark below)
  }
  if (readmit) {
    exclusionElement_.resize(ref_.size(), 0);
    marked_.clear();
    auto mark = [&](std::int32_t e) {
      if (!exclusionElement_[e]) exclusionElement_[e] = 1, marked_.push_back(e);
    };
    // previousBonded_ minus bondedPairs_ (both sorted; joints do not heal, so the new is a subset).
    for (std::size_t i = 0, k = 0; i < previousBonded_.size(); ++i) {
      while (k < bondedPairs_.size() && bondedPairs_[k] < previousBonded_[i]) ++k;
      if (k < bondedPairs_.size() && bondedPairs_[k] == previousBonded_[i]) continue;
      mark(static_cast<std::int32_t>(previousBonded_[i] >> 32)), mark(static_cast<std::int32_t>(previousBonded_[i] & 0xffffffffu));
    }
    for (std::size_t v = 0; v < exclusionVertex_.size(); ++v)
      if (exclusionVertex_[v])
        for (std::int32_t k = vertexElementStart_[v]; k < vertexElementStart_[v + 1]; ++k) mark(vertexElements_[k]);
    contact_.readmit(exclusionElement_.data(), HeldByJoint, this);
    for (const std::int32_t e : marked_) exclusionElement_[e] = 0;
  } else {
    contact_.invalidate();
  }
  std::fill(exclusionVertex_.begin(), exclusionVertex_.end(), 0);
  candidatesDirty_ = contactDirty_ = bondsChanged_ = false;
}

// Books the damage onset of joint ends (once each): their vertices and pairs join contact.
bool FdemSystem::noteDamageOnset() {
  bool any = false;
  const double* D = jointState_.damage.data();
  for (std::size_t j = 0; j < joints_.size(); ++j) {
    if (jointDamagedSeen_[j] == 3 || (D[2 * j] == 0 && D[2 * j + 1] == 0 && !jointState_.broken[j])) continue;
    const Joint& J = joints_[j];
    const std::int32_t ends[2] = {J.a1, J.b1};
    for (int k = 0; k < 2; ++k)
      if (!(jointDamagedSeen_[j] >> k & 1) && (D[2 * j + k] > 0 || (jointState_.broken[j] >> k & 1))) {
        jointDamagedSeen_[j] |= static_cast<std::uint8_t>(1u << k);
        vertexDamaged_[nodeVertex_[ends[k]]] = 1;
        // A damaged joint no longer links the node copies at either of its vertices (heldAround).
        exclusionVertex_[nodeVertex_[J.a1]] = exclusionVertex_[nodeVertex_[J.b1]] = 1;
        any = true;
      }
  }
  return any;
}

void FdemSystem::elementFractureFields(std::vector<double>& damage, std::vector<double>& broken,
                                       std::vector<double>& mode, std::vector<double>& removed) const {
  const std::size_t ne = ref_.size();
  damage.assign(ne, 0.0), broken.assign(ne, 0.0), mode.assign(ne, 0.0), removed.assign(ne, 0.0);
  for (std::size_t j = 0; j < joints_.size(); ++j)
    for (int s = 0; s < 2; ++s) {
      const std::int32_t e = jointElements_[2 * j + s];
      damage[e] = std::max({damage[e], jointState_.damage[2 * j], jointState_.damage[2 * j + 1]});
      if (jointState_.broken[j] == 3) broken[e] = 1.0;
      mode[e] = std::max(mode[e], static_cast<double>(jointState_.mode[j]));
    }
  for (std::size_t e = 0; e < ne; ++e) removed[e] = removed_[e];
}

// Damping scope "bonded": the nodes of an element with a fully broken joint, or removed, move
// undamped (each node belongs to one element in the fracture zone).
void FdemSystem::refreshNodeDamping() {
  nodeDamping_.assign(nodes(), par_.localDamping);
  for (std::size_t j = 0; j < joints_.size(); ++j) {
    if (jointState_.broken[j] != 3) continue;
    for (int s = 0; s < 2; ++s) {
      const std::int32_t e = jointElements_[2 * j + s];
      // A continuum element of a growing zone is still tied to the rock (its copies share the
      // group's motion): it stays damped, as every copy of a group must be alike.
      if (growable() && !zone_[e]) continue;
      for (int k = 0; k < 3; ++k) nodeDamping_[conn_[3 * e + k]] = 0.0;
    }
  }
}

double FdemSystem::fractureDissipated() const {
  double d = 0;
  for (std::size_t j = 0; j < jointState_.dissipated.size(); ++j)
    if (booksJoint(j)) d += jointState_.dissipated[j];
  return d;
}

std::size_t FdemSystem::removeElementsWithin(double cx, double cy, double radius) {
  const double* X = x();
  const double r2 = radius * radius;
  std::vector<std::int32_t>& within = withinScratch_;
  within.clear();
  for (std::size_t e = 0; e < ref_.size(); ++e) {
    if (removed_[e] || !zone_[e]) continue;
    const std::int32_t* t = &conn_[3 * e];
    const double gx = (X[2 * t[0]] + X[2 * t[1]] + X[2 * t[2]]) / 3 - cx;
    const double gy = (X[2 * t[0] + 1] + X[2 * t[1] + 1] + X[2 * t[2] + 1]) / 3 - cy;
    if (gx * gx + gy * gy < r2) within.push_back(static_cast<std::int32_t>(e));
  }
  return within.empty() ? 0 : removeElements(within.data(), within.size(), cx, cy);
}

std::size_t FdemSystem::removeElements(const std::int32_t* elements, std::size_t n, double cx, double cy) {
  const double* X = x();
  std::size_t count = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::int32_t e = elements[i];
    if (removed_[e]) continue;
    const std::int32_t* t = &conn_[3 * e];
    const double gx = (X[2 * t[0]] + X[2 * t[1]] + X[2 * t[2]]) / 3 - cx;
    const double gy = (X[2 * t[0] + 1] + X[2 * t[1] + 1] + X[2 * t[2] + 1]) / 3 - cy;
    // What the element carries away: its strain and kinetic energy (the energy balance's
    // "removed" term).
    double W = CstStrainEnergy(1, t, &ref_[e], par_.cst, X);
    for (int k = 0; k < 3; ++k) {
      const std::int32_t node = t[k];
      W += 0.5 * mass_[node] * (v()[2 * node] * v()[2 * node] + v()[2 * node + 1] * v()[2 * node + 1]);
      for (int c = 0; c < 2; ++c) {
        fext_[2 * node + c] = fconst_[2 * node + c] = 0.0, loadsFolded_ = false;
        constrain(node, c, 0.0);
      }
    }
    if (booksElement(e)) {
      counters_.removedEnergy += W;
      counters_.removedRadiusMax = std::max(counters_.removedRadiusMax, std::sqrt(gx * gx + gy * gy));
      counters_.removedArea += ref_[e].area0;
      ++counters_.removedElements;
    }
    removed_[e] = 1;
    ++count;
  }
  if (count) {
    for (std::size_t j = 0; j < joints_.size(); ++j)
      if ((removed_[jointElements_[2 * j]] || removed_[jointElements_[2 * j + 1]]) && jointState_.broken[j] != 3) {
        // The energy still stored in the joint leaves with the element. (A law that never breaks,
        // "elastic", does not read the state: its joints keep acting and keep their energy.)
        if (law_->breaks && booksJoint(j))
          counters_.removedEnergy += law_->storedEnergy(j, j + 1, joints_.data(), lawMaterial_.get(), jointState_, X);
        jointState_.broken[j] = 3;
      }
    rebuildActive();
    contactDirty_ = candidatesDirty_ = bondsChanged_ = true;
    if (!nodeDamping_.empty()) refreshNodeDamping();
  }
  return count;
}

FragmentInput FdemSystem::fragmentInput() const {
  FragmentInput in;
  in.elements = ref_.size(), in.nodes = nodes(), in.joints = joints_.size();
  in.triangles = conn_.data(), in.jointElements = jointElements_.data(), in.jointBroken = jointState_.broken.data();
  in.removed = removed_.data(), in.anchored = anchored_.data();
  in.nodeKey = tieMaster_.empty() ? nullptr : tieMaster_.data();
  in.area = elementArea_.data(), in.x = x(), in.v = v();
  return in;
}

void FdemSystem::fragments(FragmentCensus& census) {
  const std::size_t ne = ref_.size();
  anchored_.resize(ne), elementArea_.resize(ne);
  for (std::size_t e = 0; e < ne; ++e) {
    bool held = !zone_[e];
    for (int k = 0; k < 3 && !held; ++k) {
      const std::int32_t n = conn_[3 * e + k];
      held = (constrained_[2 * n] && constrained_[2 * n + 1]) || (!anchorNode_.empty() && anchorNode_[n]);
    }
    anchored_[e] = held;
    elementArea_[e] = ref_[e].area0;
  }
  FindFragments(fragmentInput(), census, fragmentScratch_);
}

bool FdemSystem::internalForces(const double* x, const double* v, double* f, std::size_t* bad, bool advance) {
  std::fill(f, f + 2 * nodes(), 0.0);
  return addForces(x, v, f, bad, advance, par_.cst);
}

// Adds element, joint and contact forces to f. The element loop runs over the active copies.
bool FdemSystem::addForces(const double* x, const double* v, double* f, std::size_t* bad, bool advance,
                           const CstMaterial& cst, bool perCopy) {
  std::size_t b = 0;
  const std::int32_t* elementNodes = perCopy ? activeConn_.data() : activeLeadConn_.data();
  const std::int32_t* contactNodes = perCopy ? conn_.data() : leadConn_.data();
  const Joint* joints = perCopy ? joints_.data() : leadJoints_.data();
  if (!CstForces(0, activeRef_.size(), elementNodes, activeRef_.data(), cst, x, v, f, &b)) {
    if (bad) *bad = static_cast<std::size_t>(activeIds_[b]);
    if (searchVote_ && par_.contact && advance) searchVote_(kVoteFailed, searchVoteCtx_);  // (the others wait in it)
    return false;
  }
  const void* material = lawMaterial_.get();  // the law's own (joint_law.hpp)
  if (advance) {
    const std::size_t broke = law_->forces(0, joints_.size(), joints, material, jointState_, x, f, time_);
    if (jointState_.onsets != onsetsRelaxSeen_) {  // an inserted joint's damage onset starts its relaxation
      onsetsRelaxSeen_ = jointState_.onsets;
      if (growth_.relaxSteps > 0 && jointState_.offsetBegin < joints_.size()) noteRelaxStarts();
    }
    if (broke) {
      counters_.brokenEnds += broke, contactDirty_ = bondsChanged_ = true;
      if (!nodeDamping_.empty()) refreshNodeDamping();
    }
    // Which pairs the joints hold changes only at a damage onset or a break (or a joint broken
    // by hand, which sets contactDirty_): the scan over the joints runs only then.
    if (par_.contact && (broke || contactDirty_ || jointState_.onsets != onsetsSeen_) && noteDamageOnset())
      contactDirty_ = true;
    onsetsSeen_ = jointState_.onsets;
  } else {
    scratchState_ = jointState_;  // (no allocation once sized)
    law_->forces(0, joints_.size(), joints, material, scratchState_, x, f, time_);
  }
  if (par_.contact && advance) {
    if (contactDirty_) refreshContactCandidates();
    // Whether the pair list may be incomplete (the search rule, contact.hpp): this rank's answer,
    // or on several ranks every rank's at once (searchVote_: the same steps search everywhere, so
    // the lists and their friction history are those of one rank, partition.hpp).
    const bool any = !contactCandidates_.empty();
    bool search = any && contact_.search().needsSearch(x);
    if (searchVote_) {
      const int votes = searchVote_(search ? kVoteSearch : 0, searchVoteCtx_);
      if (votes & kVoteFailed) {  // another rank's elements failed: so does this step
        if (bad) *bad = 0;
        return false;
      }
      search = votes & kVoteSearch;
    }
    if (any) {
      if (search && contact_.update(contactCandidates_.data(), contactCandidates_.size(), contactNodes, x, HeldByJoint,
                                    this, true))
        ++counters_.contactSearches;
      const ContactStep st = contact_.forces(contactNodes, x, v, dt_, f);
      counters_.frictionDissipated += st.dissipation;
      counters_.contactPairs = st.pairs, counters_.contactTouching = st.touching;
    }
  } else if (par_.contact && !contactCandidates_.empty()) {
    // An observation (balance, output) must not change the run: the pair list and the friction
    // springs are read from a copy (no allocation once its buffers have grown).
    contactScratch_ = contact_;
    contactScratch_.forces(contactNodes, x, v, 0.0, f);
  }
  return true;
}

bool FdemSystem::acceleration(const double* x, const double* v, double lambda, double* a, std::size_t* bad) {
  if (!constraintsTied_) tieConstraints();
  if (!loadsFolded_) foldLoads();
  std::copy(fconstLead_.begin(), fconstLead_.end(), f_.begin());
  if (!addForces(x, v, f_.data(), bad, true, par_.cst)) return false;
  const bool local = par_.damping == Damping::Local;
  const double al = par_.localDamping;
  for (std::size_t i = 0, n = 2 * nodes(); i < n; ++i) {
    double F = f_[i] + lambda * fextLead_[i];
    const double ai = nodeDamping_.empty() ? al : nodeDamping_[i / 2];
    if (local) F -= v[i] != 0.0 ? ai * std::copysign(F, v[i]) : 0.0;
    a[i] = constrained_[i] ? 0.0 : F * invNodeMass_[i / 2];
  }
  // Under an external integrator the followers move with their leader's acceleration (they part
  // from it by round-off only).
  for (std::size_t g = 0; g + 1 < tieStart_.size(); ++g) {
    const std::int32_t lead = tieNodes_[tieStart_[g]];
    for (std::int32_t i = tieStart_[g] + 1; i < tieStart_[g + 1]; ++i)
      for (int c = 0; c < 2; ++c) a[2 * tieNodes_[i] + c] = a[2 * lead + c];
  }
  return true;
}

namespace {

// The central-difference update of every component, with Cundall's local damping a |F| sign(v):
// restrict-qualified and branch-free so that it vectorises (the compiler cannot prove the arrays
// distinct otherwise). Returns non-zero if a velocity is not finite (an integer OR: vectorises,
// where a floating-point test with an early exit would not).
// PerNode: the coefficient of node j is an[j] (damping scope "bonded"), else the scalar a; n = 2 nodes.
template <bool PerNode>
unsigned UpdateState(std::size_t n, double dt, double lambda, double a, const double* __restrict an,
                     const double* __restrict fi, const double* __restrict fe, const double* __restrict im,
                     double* __restrict X, double* __restrict V) {
  unsigned nonFinite = 0;
  // Node by node (n = 2 nodes): the node's coefficient and inverse mass are read once for its two
  // components; a loop over components reads them with vector gathers (index i/2), which made
  // the tracked update below 1.6 times slower (a micro-benchmark of the loop, 4e4 components).
#pragma omp simd reduction(| : nonFinite)
  for (std::size_t j = 0; j < n / 2; ++j) {
    const double ai = PerNode ? an[j] : a, inv = im[j];
    for (int c = 0; c < 2; ++c) {
      const std::size_t i = 2 * j + c;
      double F = fi[i] + lambda * fe[i];
      F -= V[i] != 0.0 ? ai * std::copysign(F, V[i]) : 0.0;  // a |F| sign(v); copysign takes |F|
      V[i] += dt * F * inv;
      X[i] += dt * V[i];
      nonFinite |= static_cast<unsigned>(!(std::fabs(V[i]) <= std::numeric_limits<double>::max()));
    }
  }
  return nonFinite;
}

// The same update, also summing the work of the loads (lambda f_ext + f_const, here inside fi
// with the internal forces: fc is read to tell them apart) and of the local damping force over
// the step, with the centred velocity (v_{n-1/2} + v_{n+1/2})/2 = (x_{n+1} - x_{n-1})/(2 dt): with
// it the kinetic energy at half steps changes by exactly the work of all forces. Free components
// only (free = 1 - constrained): the constrained ones are booked after the loop.
template <bool PerNode>
unsigned UpdateStateTracked(std::size_t n, double dt, double lambda, double a, const double* __restrict an,
                            const double* __restrict fi,
                            const double* __restrict fe, const double* __restrict fc, const double* __restrict freeDof,
                            const double* __restrict im, double* __restrict X, double* __restrict V, double& loadWork,
                            double& dampingWork) {
  unsigned nonFinite = 0;
  double wl = 0, wd = 0;
  // The two work sums would keep the loop scalar (a floating-point sum in order cannot be split
  // into lanes), and it then took 39 % of a bonded TWC step, more than the elements' forces: the
  // reduction clause lets the sums run in lanes, and the loop runs node by node as UpdateState's.
  // X and V are computed component by component as before, so the trajectory is the same bit for
  // bit; only these two sums round differently.
#pragma omp simd reduction(+ : wl, wd) reduction(| : nonFinite)
  for (std::size_t j = 0; j < n / 2; ++j) {
    const double ai = PerNode ? an[j] : a, inv = im[j];
    for (int c = 0; c < 2; ++c) {
      const std::size_t i = 2 * j + c;
      const double F0 = fi[i] + lambda * fe[i];
      const double fd = V[i] != 0.0 ? -ai * std::copysign(F0, V[i]) : 0.0;
      const double vOld = V[i], vNew = vOld + dt * (F0 + fd) * inv;
      V[i] = vNew;
      X[i] += dt * vNew;
      const double vMid = 0.5 * (vOld + vNew) * dt * freeDof[i];
      wl += (lambda * fe[i] + fc[i]) * vMid;
      wd -= fd * vMid;  // dissipated: >= 0
      nonFinite |= static_cast<unsigned>(!(std::fabs(vNew) <= std::numeric_limits<double>::max()));
    }
  }
  loadWork += wl, dampingWork += wd;
  return nonFinite;
}

}  // namespace

bool FdemSystem::step(double dt, double lambda, std::size_t* bad, bool* nonFinite) {
  // The leaders' state (the followers' is completed when read: syncFollowers).
  double* X = state_.data();
  double* V = X + 2 * nodes();
  *nonFinite = false;
  dt_ = dt;
  const bool tied = tieStart_.size() > 1;
  if (!constraintsTied_) tieConstraints();
  if (!loadsFolded_) foldLoads();
  if (!relaxing_.empty()) relaxOffsets();
  ++stepCount_;
  // The nodes that move, in runs [b, e) (all of them, or in a tied run its leaders and untied
  // copies: the followers are skipped; no force loop addresses them, so their f_ stays zero).
  const std::int32_t allNodes[2] = {0, static_cast<std::int32_t>(nodes())};
  const std::int32_t* runs = tied ? movingRuns_.data() : allNodes;
  const std::size_t runCount = tied ? movingRuns_.size() / 2 : 1;
  for (std::size_t r = 0; r < runCount; ++r)  // the forces start from the constant ones
    std::copy(fconstLead_.begin() + 2 * runs[2 * r], fconstLead_.begin() + 2 * runs[2 * r + 1], f_.begin() + 2 * runs[2 * r]);
  if (!addForces(X, V, f_.data(), bad, true, par_.cst)) return false;
  const bool local = par_.damping == Damping::Local;
  const double al = par_.localDamping;
  const double a = local ? al : 0.0;  // branch-free: the loop vectorises
  unsigned nonFiniteSeen;
  const bool perNode = local && !nodeDamping_.empty();
  const double* an = perNode ? nodeDamping_.data() : nullptr;
  nonFiniteSeen = 0;
  if (trackEnergy_) {
    if (freeDof_.size() != 2 * nodes()) {
      freeDof_.resize(2 * nodes());
      for (std::size_t i = 0; i < freeDof_.size(); ++i) freeDof_[i] = constrained_[i] || i / 2 >= bookNodes_ ? 0.0 : 1.0;
    }
    if (par_.cst.damping != 0)  // viscous: 2 mu_d D : D over the elements, at the step's start
      energy_.damping += dt * (bookElement_.empty()
                                   ? CstViscousPower(activeRef_.size(), activeLeadConn_.data(), par_.cst, X, V)
                                   : CstViscousPower(bookActiveRef_.size(), bookActiveLeadConn_.data(), par_.cst, X, V));
    auto tracked = perNode ? UpdateStateTracked<true> : UpdateStateTracked<false>;
    for (std::size_t r = 0; r < runCount; ++r) {
      const std::size_t b = runs[2 * r], d = 2 * b, n = 2 * (runs[2 * r + 1] - runs[2 * r]);
      nonFiniteSeen |= tracked(n, dt, lambda, a, perNode ? an + b : nullptr, f_.data() + d, fextLead_.data() + d,
                               fconstLead_.data() + d, freeDof_.data() + d, invNodeMass_.data() + b, X + d, V + d,
                               energy_.external, energy_.damping);
    }
    // A constrained component moves at its prescribed velocity p: the loads and the reaction on it
    // together balance the internal force, so they do the work -f_int p dt.
    for (std::int32_t i : constrainedList_)
      if (static_cast<std::size_t>(i / 2) < bookNodes_) energy_.external -= (f_[i] - fconstLead_[i]) * prescribed_[i] * dt;
  } else {
    auto update = perNode ? UpdateState<true> : UpdateState<false>;
    for (std::size_t r = 0; r < runCount; ++r) {
      const std::size_t b = runs[2 * r], d = 2 * b, n = 2 * (runs[2 * r + 1] - runs[2 * r]);
      nonFiniteSeen |= update(n, dt, lambda, a, perNode ? an + b : nullptr, f_.data() + d, fextLead_.data() + d,
                              invNodeMass_.data() + b, X + d, V + d);
    }
  }
  // Constrained components (a short list) take their prescribed velocity, out of the hot loop.
  for (std::int32_t i : constrainedList_) {
    X[i] += dt * (prescribed_[i] - V[i]);
    V[i] = prescribed_[i];
  }
  if (tied) followersStale_ = true;
  // Damage in the zone's last layer makes the continuum beyond it join at once, not at the next
  // check: a crack running at a fraction of the wave speed would otherwise stall at the edge for
  // up to a check interval (about an element per 50 steps) and lose its momentum there.
  if (growth_.threshold > 0 && jointState_.onsets != onsetsGrowSeen_ && !nonFiniteSeen) {
    onsetsGrowSeen_ = jointState_.onsets;
    if (growable()) growZone(false, lambda);
  }
  if (nonFiniteSeen) {
    *nonFinite = true;
    for (std::size_t i = 0, n = 2 * nodes(); i < n; ++i)
      if (!std::isfinite(V[i]) || !std::isfinite(X[i])) {
        *bad = elementOfNode(i / 2);
        break;
      }
    return false;
  }
  return true;
}

std::size_t FdemSystem::elementOfNode(std::size_t n) const {
  for (std::size_t k = 0; k < conn_.size(); ++k)
    if (static_cast<std::size_t>(conn_[k]) == n) return k / 3;
  return 0;
}

double FdemSystem::kineticEnergy() const {
  const double* V = v();
  double K = 0;
  for (std::size_t i = 0, n = 2 * std::min(nodes(), bookNodes_); i < n; ++i) K += 0.5 * mass_[i / 2] * V[i] * V[i];
  return K;
}

double FdemSystem::strainEnergy() const {
  const double* X = state_.data();  // (the leaders: the lead connectivity)
  double W;
  if (bookElement_.empty()) {
    W = CstStrainEnergy(activeRef_.size(), activeLeadConn_.data(), activeRef_.data(), par_.cst, X);
    W += law_->storedEnergy(0, joints_.size(), leadJoints_.data(), lawMaterial_.get(), jointState_, X);
  } else {  // this rank's share (setBookkeeping)
    W = CstStrainEnergy(bookActiveRef_.size(), bookActiveLeadConn_.data(), bookActiveRef_.data(), par_.cst, X);
    for (std::size_t r = 0; r < bookJointRuns_.size(); r += 2)
      W += law_->storedEnergy(bookJointRuns_[r], bookJointRuns_[r + 1], leadJoints_.data(), lawMaterial_.get(), jointState_, X);
  }
  if (par_.contact && !contactCandidates_.empty()) W += contact_.potentialEnergy(leadConn_.data(), X);
  return W;
}

void FdemSystem::balance(double lambda, double& residual, double& external) {
  CstMaterial elastic = par_.cst;
  elastic.damping = 0;
  if (!constraintsTied_) tieConstraints();
  if (!loadsFolded_) foldLoads();
  std::copy(fconstLead_.begin(), fconstLead_.end(), f_.begin());
  const double* X = state_.data();  // (the leaders: a group counts once, its followers' forces are zero)
  addForces(X, X + 2 * nodes(), f_.data(), nullptr, false, elastic);
  double r2 = 0, e2 = 0;
  for (std::size_t i = 0, n = 2 * std::min(nodes(), bookNodes_); i < n; ++i) {
    if (constrained_[i]) continue;
    const double F = f_[i] + lambda * fextLead_[i];
    r2 += F * F;
    const double E = lambda * fextLead_[i] + fconstLead_[i];
    e2 += E * E;
  }
  residual = std::sqrt(r2);
  external = std::sqrt(e2);
}

double FdemSystem::maxSpeed() const {
  const double* V = v();
  double s = 0;
  for (std::size_t n = 0, nn = std::min(nodes(), bookNodes_); n < nn; ++n)
    s = std::max(s, V[2 * n] * V[2 * n] + V[2 * n + 1] * V[2 * n + 1]);
  return std::sqrt(s);
}

double FdemSystem::criticalTimeStep(int iterations, double* omegaMax) {
  const std::size_t n = 2 * nodes();
  std::vector<double> q(n), Kq(n), xp(n), f0(n), f1(n), zero(n, 0.0);
  CstMaterial elastic = par_.cst;
  elastic.damping = 0;
  auto force = [&](const double* X, double* f) {
    std::fill(f, f + n, 0.0);
    std::size_t bad;
    CstForces(0, ref_.size(), conn_.data(), ref_.data(), elastic, X, zero.data(), f, &bad);
    const std::vector<Joint>& J = growable() ? allJoints_ : joints_;  // split everywhere: every joint, untied
    JointForces(0, J.size(), J.data(), par_.joint, X, f);
  };
  double scale = 0;  // perturbations of 1e-7 of the element size: the linear regime
  for (const auto& r : ref_) scale = std::max(scale, std::sqrt(r.area0));
  const double amp = 1e-7 * scale;
  for (std::size_t i = 0; i < n; ++i) q[i] = constrained_[i] ? 0.0 : std::sin(1.0 + 12.9898 * i) * amp;
  force(x0_.data(), f0.data());
  double lambda = 0;
  for (int it = 0; it < iterations; ++it) {
    for (std::size_t i = 0; i < n; ++i) xp[i] = x0_[i] + q[i];
    force(xp.data(), f1.data());
    double num = 0, den = 0, norm = 0;
    for (std::size_t i = 0; i < n; ++i) {
      Kq[i] = constrained_[i] ? 0.0 : -(f1[i] - f0[i]);
      num += q[i] * Kq[i];
      den += q[i] * mass_[i / 2] * q[i];
    }
    lambda = num / den;  // Rayleigh quotient of (K, M): converges to omega_max^2 from below
    for (std::size_t i = 0; i < n; ++i) {
      q[i] = Kq[i] * invMass_[i / 2];
      norm = std::max(norm, std::fabs(q[i]));
    }
    for (std::size_t i = 0; i < n; ++i) q[i] *= amp / norm;
  }
  const double omega = std::sqrt(lambda);
  if (omegaMax) *omegaMax = omega;
  const double xi = par_.cst.damping * omega / (2.0 * par_.cst.G);
  double dt = 2.0 / omega * (std::sqrt(1.0 + xi * xi) - xi);
  // Local damping in the highest (2 dt period) mode: sign(v_{n-1/2}) opposes f_n, so the damping
  // term adds a |f| and the mode sees a stiffness (1 + a) times larger.
  if (par_.damping == Damping::Local) dt /= std::sqrt(1.0 + par_.localDamping);
  return dt;
}

long FdemSystem::damagedZoneEdgeJoint(double& radius, bool& interface) const {
  for (const auto j : zoneEdgeJoints_) {
    if (jointState_.damage[2 * j] <= 0 && jointState_.damage[2 * j + 1] <= 0) continue;
    const Joint& J = joints_[j];
    const double mx = 0.25 * (x0_[2 * J.a1] + x0_[2 * J.b1] + x0_[2 * J.a2] + x0_[2 * J.b2]);
    const double my = 0.25 * (x0_[2 * J.a1 + 1] + x0_[2 * J.b1 + 1] + x0_[2 * J.a2 + 1] + x0_[2 * J.b2 + 1]);
    radius = std::hypot(mx, my);
    const auto e1 = jointElements_[2 * j], e2 = jointElements_[2 * j + 1];
    interface = e1 >= 0 && e2 >= 0 && zone_[e1] != zone_[e2];
    return j;
  }
  return -1;
}

}  // namespace breakout::fdem

namespace breakout::fdem {
long FdemSystem::mostDamagedJoint(double& radius, bool& inserted) const {
  long best = -1;
  double most = 0;
  for (std::size_t j = 0; j < joints_.size(); ++j) {
    const double D = std::max(jointState_.damage[2 * j], jointState_.damage[2 * j + 1]);
    if (D > most) most = D, best = static_cast<long>(j);
  }
  if (best < 0) return -1;
  const Joint& J = joints_[best];
  radius = std::hypot(0.5 * (x0_[2 * J.a1] + x0_[2 * J.b1]), 0.5 * (x0_[2 * J.a1 + 1] + x0_[2 * J.b1 + 1]));
  inserted = insertStep_[best] > 0 || std::fabs(offset0_[4 * best]) + std::fabs(offset0_[4 * best + 1]) +
                                           std::fabs(offset0_[4 * best + 2]) + std::fabs(offset0_[4 * best + 3]) > 0;
  return best;
}
}  // namespace breakout::fdem
