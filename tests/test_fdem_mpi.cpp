// The FDEM on several ranks (physics/fdem/partition.hpp), run under mpiexec -n 2 and -n 3: every
// rank steps its part of the TWC disc and, beside it, the whole disc on its own; after every step
// its owned nodes and owned joints must equal the whole disc's bit for bit (the rule of
// partition.hpp: owner computes with a full halo, so no sum changes its order).
#include <array>
#include <cstring>

#include "app/mechanics.hpp"
#include "bench/grid_mesh.hpp"
#include "physics/fdem/loads.hpp"
#include "physics/fdem/model.hpp"
#include "physics/fdem/partition.hpp"
#include "physics/fdem/system.hpp"
#include "fdem_support.hpp"
#include "support.hpp"

using namespace breakout;
using namespace breakout::test;

namespace {

struct Ranks {
  int rank = 0, size = 1;
  Ranks() {
    MPI_Comm_rank(PETSC_COMM_WORLD, &rank);
    MPI_Comm_size(PETSC_COMM_WORLD, &size);
  }
};

// The first step (from 1) at which a rank's owned state differs from the whole disc's, or 0.
struct Comparison {
  long firstDifference = 0;
  std::size_t brokenJoints = 0, damagedEnds = 0;  // the owned joints', summed over the ranks
  std::size_t serialBroken = 0, serialDamaged = 0;
  std::size_t searches = 0;  // contact searches of the whole disc
  // The energy ledger's terms, summed over the owners, against the whole disc's: the largest
  // difference over the largest term (the sums' order differs: rounding only).
  double ledgerDifference = 0;
  double balanceDifference = 0;  // the out-of-balance force and the external force, relative
  bool removalCountsEqual = false;
  bool speedEqual = false;
  std::size_t serialRemoved = 0, removed = 0;  // elements removed: one rank; the owners' sum
  long removedAt = 0;                           // the step of the first removal
  double dt = 0;
};

// Steps the whole disc and the partitioned one side by side; `setup` prepares the whole disc
// (loads, velocities) before the part copies it. reach: the partition's contact reach (< 0: the
// default rule with contact, none without). removalRadius > 0: every 10 steps both remove the
// elements whose centroid lies within it of the hole's centre (report 5.2.4).
template <class Setup>
Comparison RunBoth(const fdem::FdemMesh& fm, const fdem::FdemParameters& par, long steps, double lambda, Setup&& setup,
                   double reach = -1, double removalRadius = 0) {
  Comparison c;
  fdem::FdemSystem whole;
  EXPECT_EQ(whole.init(fm, par), "");
  whole.trackEnergy(true);
  setup(whole);
  const double dt = c.dt = 0.5 * whole.criticalTimeStep(200);
  std::vector<int> owner;
  EXPECT_EQ(fdem::PartitionElements(PETSC_COMM_WORLD, fm, owner), 0);
  fdem::FdemPartition part;
  // The part searches with the whole disc's buffer, and its halo reaches as far as contact needs.
  fdem::FdemParameters partPar = par;
  partPar.contactBuffer = fdem::WholeMeshContactBuffer(fm, par);
  if (reach < 0) reach = par.contact ? fdem::DefaultContactReach(fm, partPar.contactBuffer) : 0.0;
  EXPECT_EQ(fdem::BuildPartition(PETSC_COMM_WORLD, fm, owner, part, reach), 0);
  fdem::FdemSystem mine;
  EXPECT_EQ(mine.init(part.local, partPar), "");
  EXPECT_EQ(fdem::AttachPartition(part, mine), 0);
  mine.trackEnergy(true);
  // The part's loads and initial state are the whole disc's, node by node.
  for (std::size_t l = 0; l < part.local.nodes(); ++l) {
    const std::size_t g = part.globalNode[l];
    for (int k = 0; k < 2; ++k) {
      mine.externalForce()[2 * l + k] = whole.externalForce()[2 * g + k];
      mine.constantForce()[2 * l + k] = whole.constantForce()[2 * g + k];
      mine.v()[2 * l + k] = whole.v()[2 * g + k];
    }
  }
  const std::size_t nl = part.local.nodes(), ng = whole.nodes();
  for (long s = 1; s <= steps && !c.firstDifference; ++s) {
    std::size_t bad;
    bool nonFinite;
    whole.setTime(s * dt), mine.setTime(s * dt);
    EXPECT_TRUE(whole.step(dt, lambda, &bad, &nonFinite)) << "step " << s;
    bool ok;  // (a ghost may go astray: it is overwritten by the exchange)
    EXPECT_EQ(fdem::StepPartition(part, mine, dt, lambda, &ok), 0) << "step " << s;
    if (removalRadius > 0 && s % 10 == 0) {
      const std::size_t before = c.serialRemoved;
      c.serialRemoved += whole.removeElementsWithin(0, 0, removalRadius);
      mine.removeElementsWithin(0, 0, removalRadius);
      if (c.serialRemoved > before && !c.removedAt) c.removedAt = s;
    }
    int differs = 0;
    const double* X = mine.state();
    const double* W = whole.state();
    for (std::size_t l = 0; l < nl && !differs; ++l) {  // every local node, the ghosts included
      const std::size_t g = part.globalNode[l];
      differs = std::memcmp(&X[2 * l], &W[2 * g], 2 * sizeof(double)) != 0 ||
                std::memcmp(&X[2 * nl + 2 * l], &W[2 * ng + 2 * g], 2 * sizeof(double)) != 0;
    }
    const auto& js = mine.jointState();
    const auto& ws = whole.jointState();
    for (std::size_t j = 0; j < part.globalJoint.size() && !differs; ++j) {  // every joint held, the halo's too
      const std::size_t g = part.globalJoint[j];
      differs = js.broken[j] != ws.broken[g] || std::memcmp(&js.damage[2 * j], &ws.damage[2 * g], 2 * sizeof(double)) != 0;
    }
    MPI_Allreduce(MPI_IN_PLACE, &differs, 1, MPI_INT, MPI_MAX, PETSC_COMM_WORLD);
    if (differs) c.firstDifference = s;
  }
  c.searches = whole.fracture().contactSearches;
  {
    auto terms = [](const fdem::FdemSystem& sys) {
      return std::array<double, 10>{sys.energy().external,         sys.energy().damping,
                                    sys.kineticEnergy(),           sys.strainEnergy(),
                                    sys.fractureDissipated(),      sys.fracture().frictionDissipated,
                                    sys.fracture().removedEnergy,  sys.energy().initial,
                                    sys.fracture().removedArea,    sys.fracture().intactArea};
    };
    const auto one = terms(whole);
    auto sum = terms(mine);
    MPI_Allreduce(MPI_IN_PLACE, sum.data(), 10, MPI_DOUBLE, MPI_SUM, PETSC_COMM_WORLD);
    double energyScale = 0, areaScale = std::fabs(one[9]);
    for (int k = 0; k < 8; ++k) energyScale = std::max(energyScale, std::fabs(one[k]));
    for (int k = 0; k < 10; ++k)
      c.ledgerDifference = std::max(c.ledgerDifference, std::fabs(sum[k] - one[k]) / (k < 8 ? energyScale : areaScale));
    // The removal counts: summed (elements) and the largest radius (a maximum), exactly.
    unsigned long removedElements = mine.fracture().removedElements;
    double radius = mine.fracture().removedRadiusMax;
    MPI_Allreduce(MPI_IN_PLACE, &removedElements, 1, MPI_UNSIGNED_LONG, MPI_SUM, PETSC_COMM_WORLD);
    MPI_Allreduce(MPI_IN_PLACE, &radius, 1, MPI_DOUBLE, MPI_MAX, PETSC_COMM_WORLD);
    c.removalCountsEqual = removedElements == whole.fracture().removedElements && radius == whole.fracture().removedRadiusMax;
    PetscPrintf(PETSC_COMM_WORLD,
                "  ledger, owners' sum / one rank: external %.10e / %.10e, damping %.6e / %.6e, kinetic %.6e / %.6e, "
                "strain %.6e / %.6e, fracture %.4e / %.4e, friction %.4e / %.4e, removed %.4e / %.4e; largest "
                "difference %.2e of the largest term\n",
                sum[0], one[0], sum[1], one[1], sum[2], one[2], sum[3], one[3], sum[4], one[4], sum[5], one[5], sum[6], one[6],
                c.ledgerDifference);
  }
  {  // the stop rule's out-of-balance force (squares summed over the owners) and the largest speed
    double r1, e1, r, e;
    whole.balance(lambda, r1, e1);
    mine.balance(lambda, r, e);
    double squares[2] = {r * r, e * e}, speed = mine.maxSpeed();
    MPI_Allreduce(MPI_IN_PLACE, squares, 2, MPI_DOUBLE, MPI_SUM, PETSC_COMM_WORLD);
    MPI_Allreduce(MPI_IN_PLACE, &speed, 1, MPI_DOUBLE, MPI_MAX, PETSC_COMM_WORLD);
    c.balanceDifference = std::max(std::fabs(std::sqrt(squares[0]) - r1) / std::max(r1, 1e-300),
                                   std::fabs(std::sqrt(squares[1]) - e1) / std::max(e1, 1e-300));
    c.speedEqual = speed == whole.maxSpeed();
    PetscPrintf(PETSC_COMM_WORLD, "  out-of-balance force %.6e (one rank %.6e), relative difference %.2e; largest speed %s\n",
                std::sqrt(squares[0]), r1, c.balanceDifference, c.speedEqual ? "equal" : "DIFFERENT");
  }
  if (!c.firstDifference) {  // (a run that departs from one rank's has its own ledger)
    EXPECT_LT(c.balanceDifference, 1e-12) << "the owners' out-of-balance force must be the one-rank one";
    EXPECT_TRUE(c.speedEqual) << "the owners' largest speed must be the one-rank one";
    EXPECT_TRUE(c.removalCountsEqual) << "removed elements (sum) and the largest removal radius (max)";
    EXPECT_LT(c.ledgerDifference, 1e-12) << "the owners' shares of the ledger must sum to the one-rank ledger";
  }
  unsigned long counts[3] = {0, 0, 0};
  for (std::size_t j = 0; j < part.globalJoint.size(); ++j)
    if (part.ownsJoint[j]) {
      counts[0] += mine.jointState().broken[j] == 3;
      counts[1] += (mine.jointState().damage[2 * j] > 0) + (mine.jointState().damage[2 * j + 1] > 0);
    }
  for (std::size_t e = 0; e < part.globalElement.size(); ++e) counts[2] += part.ownsElement[e] && mine.removed(e);
  MPI_Allreduce(MPI_IN_PLACE, counts, 3, MPI_UNSIGNED_LONG, MPI_SUM, PETSC_COMM_WORLD);
  c.brokenJoints = counts[0], c.damagedEnds = counts[1], c.removed = counts[2];
  for (std::size_t j = 0; j < whole.joints(); ++j) {
    c.serialBroken += whole.jointState().broken[j] == 3;
    c.serialDamaged += (whole.jointState().damage[2 * j] > 0) + (whole.jointState().damage[2 * j + 1] > 0);
  }
  Ranks r;
  PetscPrintf(PETSC_COMM_WORLD,
              "%d ranks: %zu elements, %zu joints; rank 0 owns %zu elements + %zu halo, %zu nodes + %zu ghosts; "
              "%ld steps of %.3g s, first difference at step %ld; joints broken %zu (one rank %zu), ends damaged %zu "
              "(one rank %zu); contact searches %zu; removed %zu (one rank %zu, first at step %ld)\n",
              r.size, fm.elements(), fm.joints.size(), part.ownedElements, part.haloElements(), part.ownedNodes,
              part.ghostNodes(), steps, dt, c.firstDifference, c.brokenJoints, c.serialBroken, c.damagedEnds, c.serialDamaged,
              c.searches, c.removed, c.serialRemoved, c.removedAt);
  return c;
}

std::unique_ptr<Mesh> Disc() {
  Ranks r;
  // One whole mesh per rank (the partitioned run builds the global FDEM mesh on every rank), in
  // a file of its own (MakeMesh names it by the rank in its communicator, here always 0).
  return MakeMesh(PETSC_COMM_SELF, TwcDiscMesh(4e-3), "fdem-mpi-" + std::to_string(r.rank));
}

}  // namespace

// Every element has one owner, every rank owns some, and the owners' costs are balanced.
TEST(PartitionedFdem, EveryElementHasOneOwnerAndTheCostIsBalanced) {
  auto mesh = Disc();
  ASSERT_TRUE(mesh);
  fdem::FdemMesh fm;
  ASSERT_PETSC(fdem::BuildFdemMesh(*mesh, 25e-3, {"well", "outer"}, fm));
  std::vector<int> owner;
  ASSERT_PETSC(fdem::PartitionElements(PETSC_COMM_WORLD, fm, owner));
  fdem::FdemPartition part;
  ASSERT_PETSC(fdem::BuildPartition(PETSC_COMM_WORLD, fm, owner, part));
  Ranks r;
  unsigned long owned[2] = {part.ownedElements, part.ownedJoints};
  MPI_Allreduce(MPI_IN_PLACE, owned, 2, MPI_UNSIGNED_LONG, MPI_SUM, PETSC_COMM_WORLD);
  EXPECT_EQ(owned[0], fm.elements());
  EXPECT_EQ(owned[1], fm.joints.size());
  EXPECT_GT(part.ownedElements, 0u);
  EXPECT_GT(part.ghostNodes(), 0u) << "a part of a connected mesh borders another";
  // The cost of each part (partition.hpp's weights) against the mean: within 10 %.
  std::vector<long> jointSides(fm.elements(), 0);
  for (const auto e : fm.jointElements) ++jointSides[e];
  long cost = 0, total = 0;
  for (std::size_t e = 0; e < fm.elements(); ++e) {
    const long c = fdem::kElementCost + fdem::kJointSideCost * jointSides[e];
    total += c;
    if (owner[e] == r.rank) cost += c;
  }
  long most = cost;
  MPI_Allreduce(MPI_IN_PLACE, &most, 1, MPI_LONG, MPI_MAX, PETSC_COMM_WORLD);
  const double imbalance = most / (static_cast<double>(total) / r.size);
  PetscPrintf(PETSC_COMM_WORLD, "%d ranks: the largest part's cost is %.3f of the mean\n", r.size, imbalance);
  EXPECT_LT(imbalance, 1.10);
}

// A bonded continuum (no joints: nodes shared by up to ~7 elements, the case for the halo's
// vertex neighbours) loaded at 10 MPa, local damping.
TEST(PartitionedFdem, BondedContinuumEqualsOneRankBitForBit) {
  auto mesh = Disc();
  ASSERT_TRUE(mesh);
  fdem::FdemMesh fm;
  ASSERT_PETSC(fdem::BuildFdemMesh(*mesh, 0.0, {"well", "outer"}, fm));
  const auto par = TwcRockParameters(fdem::Damping::Local, false);
  const Comparison c = RunBoth(fm, par, 3000, 1.0, [&](fdem::FdemSystem& sys) {
    EXPECT_EQ(fdem::ApplyLoads(*mesh, fm, TwcProblem(10e6), sys), 0);
  });
  EXPECT_EQ(c.firstDifference, 0);
}

// The fracture zone (25 mm) inside a continuum: joints inside the zone and on its interface,
// suddenly loaded to 20 MPa so that the wall's joints are damaged and break while the run lasts
// (191 ends damaged, 8 joints broken in the 4000 steps).
TEST(PartitionedFdem, LoadedFractureZoneEqualsOneRankBitForBit) {
  auto mesh = Disc();
  ASSERT_TRUE(mesh);
  fdem::FdemMesh fm;
  ASSERT_PETSC(fdem::BuildFdemMesh(*mesh, 25e-3, {"well", "outer"}, fm));
  const auto par = TwcRockParameters(fdem::Damping::Local, false);
  const Comparison c = RunBoth(fm, par, 4000, 1.0, [&](fdem::FdemSystem& sys) {
    EXPECT_EQ(fdem::ApplyLoads(*mesh, fm, TwcProblem(20e6), sys), 0);
  });
  EXPECT_EQ(c.firstDifference, 0);
  EXPECT_GT(c.serialBroken, 0u) << "the load must break joints, or the test checks the bonded path only";
  EXPECT_EQ(c.damagedEnds, c.serialDamaged) << "each joint counted once, by its owner";
  EXPECT_EQ(c.brokenJoints, c.serialBroken);
}

// The same with contact: the zone's contact region ends in the continuum ring around it, so the
// halo's contact region and exclusions must be the one-rank ones near the zone's edge too. At
// 30 MPa (with contact, 20 MPa damages 198 ends and breaks none in the 4000 steps): 19 joints
// broken, 253 ends damaged.
TEST(PartitionedFdem, LoadedFractureZoneWithContactEqualsOneRankBitForBit) {
  auto mesh = Disc();
  ASSERT_TRUE(mesh);
  fdem::FdemMesh fm;
  ASSERT_PETSC(fdem::BuildFdemMesh(*mesh, 25e-3, {"well", "outer"}, fm));
  const auto par = TwcRockParameters(fdem::Damping::Local, true);
  const Comparison c = RunBoth(fm, par, 4000, 1.0, [&](fdem::FdemSystem& sys) {
    EXPECT_EQ(fdem::ApplyLoads(*mesh, fm, TwcProblem(30e6), sys), 0);
  });
  EXPECT_EQ(c.firstDifference, 0);
  EXPECT_GT(c.serialBroken, 0u);
  EXPECT_EQ(c.brokenJoints, c.serialBroken);
}

// The wall elements within 3 mm of (atX, atY) thrown at velocity (vx, vy), the rest at rest.
void Throw(fdem::FdemSystem& sys, double atX, double atY, double vx, double vy) {
  for (std::size_t e = 0; e < sys.elements(); ++e) {
    const std::int32_t* t = &sys.triangles()[3 * e];
    const double cx = (sys.x()[2 * t[0]] + sys.x()[2 * t[1]] + sys.x()[2 * t[2]]) / 3;
    const double cy = (sys.x()[2 * t[0] + 1] + sys.x()[2 * t[1] + 1] + sys.x()[2 * t[2] + 1]) / 3;
    if (std::hypot(cx - atX, cy - atY) < 3e-3)
      for (int k = 0; k < 3; ++k) sys.v()[2 * t[k]] = vx, sys.v()[2 * t[k] + 1] = vy;
  }
}

// The whole disc jointed, undamped, unloaded: the wall elements on the +x axis thrown into the
// hole at 20 m/s break their joints and fly (test_fracture's ejected fragment), contact off.
TEST(PartitionedFdem, EjectedFragmentEqualsOneRankBitForBit) {
  auto mesh = Disc();
  ASSERT_TRUE(mesh);
  fdem::FdemMesh fm;
  ASSERT_PETSC(fdem::BuildFdemMesh(*mesh, -1.0, {}, fm));
  const auto par = TwcRockParameters(fdem::Damping::None, false);
  const Comparison c = RunBoth(fm, par, 3000, 1.0, [&](fdem::FdemSystem& sys) { Throw(sys, 11e-3, 0, -20, 0); });
  EXPECT_EQ(c.firstDifference, 0);
  EXPECT_GT(c.serialBroken, 0u) << "the thrown elements must break free";
  EXPECT_EQ(c.brokenJoints, c.serialBroken);
}

// The ejected fragment with contact, flown into the hole and removed there (every 10 steps, the
// elements whose centroid lies within 8 mm of the centre): removal changes the candidates, the
// active elements and the next search on every rank that holds the fragment, at the same step.
TEST(PartitionedFdem, EjectedFragmentRemovedInTheHoleEqualsOneRankBitForBit) {
  auto mesh = Disc();
  ASSERT_TRUE(mesh);
  fdem::FdemMesh fm;
  ASSERT_PETSC(fdem::BuildFdemMesh(*mesh, -1.0, {}, fm));
  const auto par = TwcRockParameters(fdem::Damping::None, true);
  const Comparison c = RunBoth(fm, par, 6000, 1.0, [&](fdem::FdemSystem& sys) { Throw(sys, 11e-3, 0, -20, 0); }, -1, 8e-3);
  EXPECT_EQ(c.firstDifference, 0);
  EXPECT_GT(c.serialRemoved, 0u) << "the fragment must reach the removal circle";
  EXPECT_EQ(c.removed, c.serialRemoved) << "each element counted once, by its owner";
}

// The same with contact and friction, on the partition's cut: a piece of the wall beside the cut
// is thrown along the wall, across the cut, at 40 m/s: it breaks 47 joints and its pieces collide
// with and slide on elements of other ranks.
TEST(PartitionedFdem, ThrownWallPieceWithContactEqualsOneRankBitForBit) {
  auto mesh = Disc();
  ASSERT_TRUE(mesh);
  fdem::FdemMesh fm;
  ASSERT_PETSC(fdem::BuildFdemMesh(*mesh, -1.0, {}, fm));
  const auto par = TwcRockParameters(fdem::Damping::None, true);
  std::vector<int> owner;
  ASSERT_PETSC(fdem::PartitionElements(PETSC_COMM_WORLD, fm, owner));
  // The first wall element (in the global order) with a neighbour of another owner, and the
  // direction from it to that neighbour.
  auto centroid = [&](std::size_t e, int c) {
    return (fm.x0[2 * fm.triangles[3 * e] + c] + fm.x0[2 * fm.triangles[3 * e + 1] + c] + fm.x0[2 * fm.triangles[3 * e + 2] + c]) / 3;
  };
  double at[2] = {0, 0}, dir[2] = {0, 0};
  for (std::size_t e = 0; e < fm.elements() && dir[0] == 0 && dir[1] == 0; ++e) {
    if (std::hypot(centroid(e, 0), centroid(e, 1)) > 12e-3) continue;
    for (std::size_t f = 0; f < fm.elements() && dir[0] == 0 && dir[1] == 0; ++f) {
      if (owner[f] == owner[e]) continue;
      bool shares = false;
      for (int i = 0; i < 3; ++i)
        for (int k = 0; k < 3; ++k) shares |= fm.nodeVertex[fm.triangles[3 * e + i]] == fm.nodeVertex[fm.triangles[3 * f + k]];
      if (!shares) continue;
      const double d[2] = {centroid(f, 0) - centroid(e, 0), centroid(f, 1) - centroid(e, 1)};
      const double len = std::hypot(d[0], d[1]);
      dir[0] = d[0] / len, dir[1] = d[1] / len;
      at[0] = centroid(e, 0) - 3e-3 * dir[0], at[1] = centroid(e, 1) - 3e-3 * dir[1];
    }
  }
  ASSERT_TRUE(dir[0] != 0 || dir[1] != 0) << "no wall element borders another owner";
  const Comparison c =
      RunBoth(fm, par, 6000, 1.0, [&](fdem::FdemSystem& sys) { Throw(sys, at[0], at[1], 40 * dir[0], 40 * dir[1]); });
  EXPECT_EQ(c.firstDifference, 0);
  EXPECT_GT(c.serialBroken, 0u) << "the thrown elements must break free";
  EXPECT_EQ(c.brokenJoints, c.serialBroken);
  EXPECT_GT(c.searches, 1u) << "the run must search again, or the vote is not tested";
}

// Two jointed blocks of n x n squares of 1 mm (bench/grid_mesh.hpp), side by side 0.05 mm apart
// and not joined; `leftNodes`: the left block's nodes, which come first.
fdem::FdemMesh TwoBlocks(int n, std::int32_t& leftNodes) {
  const double h = 1e-3, gap = 0.05e-3;
  const fdem::FdemMesh one = bench::GridFdemMesh(bench::Build(n, h), n, h);
  fdem::FdemMesh fm = one;
  const auto nodes = static_cast<std::int32_t>(one.nodes()), elements = static_cast<std::int32_t>(one.elements());
  for (std::size_t i = 0; i < one.nodes(); ++i) fm.x0.push_back(one.x0[2 * i] + n * h + gap), fm.x0.push_back(one.x0[2 * i + 1]);
  for (const auto t : one.triangles) fm.triangles.push_back(t + nodes);
  for (const auto& j : one.joints) fm.joints.push_back({j.a1 + nodes, j.b1 + nodes, j.a2 + nodes, j.b2 + nodes, j.h});
  for (const auto e : one.jointElements) fm.jointElements.push_back(e + elements);
  for (const auto v : one.nodeVertex) fm.nodeVertex.push_back(v + (n + 1) * (n + 1));
  fm.fractureZone.assign(fm.elements(), 1);
  leftNodes = nodes;
  return fm;
}

// Two jointed blocks (8 x 8 squares of 1 mm each, two triangles a square), 0.05 mm apart; the
// left one moves right at 5 m/s and strikes the other: every contact pair joins elements that
// share no vertex. On 2 ranks the bisection cuts in the gap, so every such pair is across the
// cut, and the run without the contact halo (reach 0: the vertex halo alone) must differ from
// one rank's; with it, it must not.
TEST(PartitionedFdem, BlocksStrikingAcrossTheCutEqualOneRankBitForBit) {
  std::int32_t nodes;
  const fdem::FdemMesh fm = TwoBlocks(8, nodes);
  const auto par = TwcRockParameters(fdem::Damping::None, true);
  auto strike = [&](fdem::FdemSystem& sys) {
    for (std::int32_t i = 0; i < nodes; ++i) sys.v()[2 * i] = 5.0;
  };
  Ranks r;
  const Comparison c = RunBoth(fm, par, 4000, 1.0, strike);
  EXPECT_EQ(c.firstDifference, 0);
  EXPECT_GT(c.searches, 1u);
  if (r.size == 2) {
    const Comparison without = RunBoth(fm, par, 4000, 1.0, strike, 0.0);
    EXPECT_GT(without.firstDifference, 0) << "without the contact halo the run must differ, or no pair across the cut acted";
  }
}

// The halo holds while no node has moved (reach - buffer)/2: with a reach of the buffer and
// 0.1 mm, the striking block (5 m/s) breaks it at its first search after the start, and the step
// fails with the error that names the displacement and the limit, on every rank.
TEST(PartitionedFdem, ABrokenContactHaloFailsTheStep) {
  std::int32_t nodes;
  const fdem::FdemMesh fm = TwoBlocks(4, nodes);
  auto par = TwcRockParameters(fdem::Damping::None, true);
  par.contactBuffer = fdem::WholeMeshContactBuffer(fm, par);
  std::vector<int> owner;
  ASSERT_PETSC(fdem::PartitionElements(PETSC_COMM_WORLD, fm, owner));
  fdem::FdemPartition part;
  ASSERT_PETSC(fdem::BuildPartition(PETSC_COMM_WORLD, fm, owner, part, par.contactBuffer + 0.1e-3));
  fdem::FdemSystem sys;
  ASSERT_EQ(sys.init(part.local, par), "");
  ASSERT_EQ(fdem::AttachPartition(part, sys), 0);
  for (std::size_t l = 0; l < part.local.nodes(); ++l)
    if (part.globalNode[l] < nodes) sys.v()[2 * l] = 5.0;
  double dt = 0.5 * sys.criticalTimeStep(200);
  MPI_Allreduce(MPI_IN_PLACE, &dt, 1, MPI_DOUBLE, MPI_MIN, PETSC_COMM_WORLD);
  PetscErrorCode code = 0;
  long s = 0;
  PetscPushErrorHandler(PetscReturnErrorHandler, nullptr);  // (the message is read below, not printed)
  for (; s < 20000 && code == 0; ++s) {
    bool ok;
    code = fdem::StepPartition(part, sys, dt, 1.0, &ok);
  }
  PetscPopErrorHandler();
  EXPECT_EQ(code, PETSC_ERR_NOT_CONVERGED) << "after " << s << " steps";
  char* message = nullptr;
  PetscErrorMessage(code, nullptr, &message);
  ASSERT_TRUE(message);
  PetscPrintf(PETSC_COMM_WORLD, "after %ld steps: %s\n", s, message);
  EXPECT_NE(std::string(message).find("contact halo"), std::string::npos);
  EXPECT_GE(part.haloBrokenBy, 0.5 * 0.1e-3);
  EXPECT_LT(part.haloBrokenBy, 0.5 * par.contactBuffer + 5.0 * dt) << "found at the first search past the limit";
}

// The damping scope "bonded" (the case's): a broken joint undamps the nodes of both its elements,
// so the owner of a continuum node must see the joints across from every element at the node.
TEST(PartitionedFdem, LoadedFractureZoneDampedWhereBondedEqualsOneRankBitForBit) {
  auto mesh = Disc();
  ASSERT_TRUE(mesh);
  fdem::FdemMesh fm;
  ASSERT_PETSC(fdem::BuildFdemMesh(*mesh, 25e-3, {"well", "outer"}, fm));
  auto par = TwcRockParameters(fdem::Damping::Local, false);
  par.dampBondedOnly = true;
  const Comparison c = RunBoth(fm, par, 4000, 1.0, [&](fdem::FdemSystem& sys) {
    EXPECT_EQ(fdem::ApplyLoads(*mesh, fm, TwcProblem(20e6), sys), 0);
  });
  EXPECT_EQ(c.firstDifference, 0);
  EXPECT_GT(c.serialBroken, 0u);
}

// An element that inverts on one rank fails the step on every rank at once, with contact (whose
// search vote is a collective inside the step: no rank may wait in it alone; without the vote on
// the failing path this test hangs) and without.
TEST(PartitionedFdem, AnInvertedElementStopsEveryRankTogether) {
  auto mesh = Disc();
  ASSERT_TRUE(mesh);
  fdem::FdemMesh fm;
  ASSERT_PETSC(fdem::BuildFdemMesh(*mesh, -1.0, {}, fm));
  for (const bool contact : {true, false}) {
    auto par = TwcRockParameters(fdem::Damping::None, contact);
    par.contactBuffer = fdem::WholeMeshContactBuffer(fm, par);
    std::vector<int> owner;
    ASSERT_PETSC(fdem::PartitionElements(PETSC_COMM_WORLD, fm, owner));
    fdem::FdemPartition part;
    ASSERT_PETSC(fdem::BuildPartition(PETSC_COMM_WORLD, fm, owner, part, contact ? fdem::DefaultContactReach(fm, par.contactBuffer) : 0));
    fdem::FdemSystem sys;
    ASSERT_EQ(sys.init(part.local, par), "");
    ASSERT_EQ(fdem::AttachPartition(part, sys), 0);
    // The first node of an element that one rank alone holds, thrown at its opposite edge at
    // 1e5 m/s (1 mm a step): the element inverts within a few steps on that rank only, before the
    // node has moved as far as the halo allows.
    // An element held by one rank only (the first in the global order).
    std::vector<int> holders(fm.elements(), 0);
    for (const std::int32_t e : part.globalElement) holders[e] = 1;
    MPI_Allreduce(MPI_IN_PLACE, holders.data(), static_cast<int>(holders.size()), MPI_INT, MPI_SUM, PETSC_COMM_WORLD);
    const std::size_t alone = static_cast<std::size_t>(std::find(holders.begin(), holders.end(), 1) - holders.begin());
    ASSERT_LT(alone, fm.elements());
    const std::int32_t g = fm.triangles[3 * alone], b = fm.triangles[3 * alone + 1], c = fm.triangles[3 * alone + 2];
    double toward[2] = {0.5 * (fm.x0[2 * b] + fm.x0[2 * c]) - fm.x0[2 * g], 0.5 * (fm.x0[2 * b + 1] + fm.x0[2 * c + 1]) - fm.x0[2 * g + 1]};
    const double len = std::hypot(toward[0], toward[1]);
    const double dt = 1e-8;
    for (std::size_t l = 0; l < part.local.nodes(); ++l)
      if (part.globalNode[l] == g)
        for (int k = 0; k < 2; ++k) sys.v()[2 * l + k] = 1e5 * toward[k] / len;
    bool ok = true;
    long s = 0;
    for (; s < 30 && ok; ++s) ASSERT_EQ(fdem::StepPartition(part, sys, dt, 1.0, &ok), 0);
    int stopped = !ok, everywhere = 0;
    MPI_Allreduce(&stopped, &everywhere, 1, MPI_INT, MPI_LAND, PETSC_COMM_WORLD);
    EXPECT_TRUE(everywhere) << (contact ? "with" : "without") << " contact: every rank must stop";
    PetscPrintf(PETSC_COMM_WORLD, "%s contact: every rank stopped at step %ld\n", contact ? "with" : "without", s);
  }
}

// What the partitioned step does not do yet is refused with a message that says so.
TEST(PartitionedFdem, RefusesTheZonesGrowth) {
  fdem::FdemMesh fm;
  EXPECT_EQ(fdem::PartitionUnsupported(fm), "");
  fm.splitEverywhere = true;
  fm.fractureZone = {1, 0};
  EXPECT_NE(fdem::PartitionUnsupported(fm).find("growth"), std::string::npos);
}
