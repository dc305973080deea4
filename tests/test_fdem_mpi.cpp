// The FDEM on several ranks (physics/fdem/partition.hpp), run under mpiexec -n 2 and -n 3: every
// rank steps its part of the TWC disc and, beside it, the whole disc on its own; after every step
// its owned nodes and owned joints must equal the whole disc's bit for bit (the rule of
// partition.hpp: owner computes with a full halo, so no sum changes its order).
#include <cstring>

#include "app/mechanics.hpp"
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
};

// Steps the whole disc and the partitioned one side by side; `setup` prepares the whole disc
// (loads, velocities) before the part copies it.
template <class Setup>
Comparison RunBoth(const fdem::FdemMesh& fm, const fdem::FdemParameters& par, long steps, double lambda, Setup&& setup) {
  Comparison c;
  fdem::FdemSystem whole;
  EXPECT_EQ(whole.init(fm, par), "");
  setup(whole);
  const double dt = 0.5 * whole.criticalTimeStep(200);
  std::vector<int> owner;
  EXPECT_EQ(fdem::PartitionElements(PETSC_COMM_WORLD, fm, owner), 0);
  fdem::FdemPartition part;
  EXPECT_EQ(fdem::BuildPartition(PETSC_COMM_WORLD, fm, owner, part), 0);
  fdem::FdemSystem mine;
  EXPECT_EQ(mine.init(part.local, par), "");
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
    mine.step(dt, lambda, &bad, &nonFinite);  // (a ghost may go astray: it is overwritten next)
    EXPECT_EQ(fdem::ExchangeGhosts(part, mine.state()), 0);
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
  unsigned long counts[2] = {0, 0};
  for (std::size_t j = 0; j < part.globalJoint.size(); ++j)
    if (part.ownsJoint[j]) {
      counts[0] += mine.jointState().broken[j] == 3;
      counts[1] += (mine.jointState().damage[2 * j] > 0) + (mine.jointState().damage[2 * j + 1] > 0);
    }
  MPI_Allreduce(MPI_IN_PLACE, counts, 2, MPI_UNSIGNED_LONG, MPI_SUM, PETSC_COMM_WORLD);
  c.brokenJoints = counts[0], c.damagedEnds = counts[1];
  for (std::size_t j = 0; j < whole.joints(); ++j) {
    c.serialBroken += whole.jointState().broken[j] == 3;
    c.serialDamaged += (whole.jointState().damage[2 * j] > 0) + (whole.jointState().damage[2 * j + 1] > 0);
  }
  Ranks r;
  PetscPrintf(PETSC_COMM_WORLD,
              "%d ranks: %zu elements, %zu joints; rank 0 owns %zu elements + %zu halo, %zu nodes + %zu ghosts; "
              "%ld steps, first difference at step %ld; joints broken %zu (one rank %zu), ends damaged %zu (one rank %zu)\n",
              r.size, fm.elements(), fm.joints.size(), part.ownedElements, part.haloElements(), part.ownedNodes,
              part.ghostNodes(), steps, c.firstDifference, c.brokenJoints, c.serialBroken, c.damagedEnds, c.serialDamaged);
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

// The whole disc jointed, undamped, unloaded: the wall elements on the +x axis thrown into the
// hole at 20 m/s break their joints and fly (test_fracture's ejected fragment, contact off).
TEST(PartitionedFdem, EjectedFragmentEqualsOneRankBitForBit) {
  auto mesh = Disc();
  ASSERT_TRUE(mesh);
  fdem::FdemMesh fm;
  ASSERT_PETSC(fdem::BuildFdemMesh(*mesh, -1.0, {}, fm));
  const auto par = TwcRockParameters(fdem::Damping::None, false);
  const Comparison c = RunBoth(fm, par, 3000, 1.0, [&](fdem::FdemSystem& sys) {
    for (std::size_t e = 0; e < sys.elements(); ++e) {
      const std::int32_t* t = &sys.triangles()[3 * e];
      const double cx = (sys.x()[2 * t[0]] + sys.x()[2 * t[1]] + sys.x()[2 * t[2]]) / 3;
      const double cy = (sys.x()[2 * t[0] + 1] + sys.x()[2 * t[1] + 1] + sys.x()[2 * t[2] + 1]) / 3;
      if (std::hypot(cx - 11e-3, cy) < 3e-3)
        for (int k = 0; k < 3; ++k) sys.v()[2 * t[k]] = -20.0;
    }
  });
  EXPECT_EQ(c.firstDifference, 0);
  EXPECT_GT(c.serialBroken, 0u) << "the thrown elements must break free";
  EXPECT_EQ(c.brokenJoints, c.serialBroken);
}

// What the partitioned step does not do yet is refused with a message that says so.
TEST(PartitionedFdem, RefusesContactAndTheZonesGrowth) {
  fdem::FdemMesh fm;
  EXPECT_NE(fdem::PartitionUnsupported(TwcRockParameters(fdem::Damping::Local, true), fm).find("contact"), std::string::npos);
  EXPECT_EQ(fdem::PartitionUnsupported(TwcRockParameters(fdem::Damping::Local, false), fm), "");
  fm.splitEverywhere = true;
  fm.fractureZone = {1, 0};
  EXPECT_NE(fdem::PartitionUnsupported(TwcRockParameters(fdem::Damping::Local, false), fm).find("growth"), std::string::npos);
}
