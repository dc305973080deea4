// gmsh -> DMPlex: label round trip with pinned counts (formats 2.2 and 4.1), the parametric
// scenes' labels and areas, user physical names mapped by options, statistics.
#include <gmsh.h>

#include "support.hpp"

using namespace breakout;
using namespace breakout::test;

namespace {

PetscInt StratumSize(const Mesh& mesh, const char* name, PetscInt depth) {
  DMLabel label;
  DMGetLabel(mesh.dm, name, &label);
  if (!label) return -1;
  PetscInt pStart, pEnd, n = 0;
  DMPlexGetDepthStratum(mesh.dm, depth, &pStart, &pEnd);
  for (PetscInt p = pStart; p < pEnd; ++p) {
    PetscInt v;
    DMLabelGetValue(label, p, &v);
    if (v >= 0) ++n;
  }
  PetscInt total = 0;
  MPI_Allreduce(&n, &total, 1, MPIU_INT, MPI_SUM, PETSC_COMM_WORLD);
  return total;
}

std::string Source(const std::string& rel) { return std::string(BREAKOUT_SOURCE_DIR) + "/" + rel; }

}  // namespace

TEST(GmshRoundTrip, StructuredSquareCountsArePinnedInBothFormats) {
  for (const char* format : {"msh22", "msh41"}) {
    // gmsh writes the file from the .geo in the requested format; PETSc reads it back.
    MeshOptions o;
    o.kind = SceneKind::File;
    o.file = Source("tests/data/square4.geo");
    o.format = format;
    o.binary = false;
    auto mesh = MakeMesh(PETSC_COMM_SELF, o, std::string("square4-") + format);
    ASSERT_TRUE(mesh) << format;
    EXPECT_EQ(mesh->globalCells, 32) << format;
    EXPECT_EQ(mesh->globalVertices, 25) << format;
    for (const char* side : {"left", "right", "top", "bottom"}) {
      EXPECT_EQ(StratumSize(*mesh, side, 1), 4) << format << " " << side << " edges";
      EXPECT_EQ(StratumSize(*mesh, side, 0), 5) << format << " " << side << " vertices";
    }
    EXPECT_EQ(StratumSize(*mesh, "sides", 1), 8) << "a physical group of two curves";
    EXPECT_EQ(StratumSize(*mesh, "sides", 0), 10);
    EXPECT_EQ(StratumSize(*mesh, "rock", 2), 32);
    // gmsh writes ASCII coordinates to about 12 digits.
    EXPECT_NEAR(mesh->stats.area, 1.0, 1e-10);
    EXPECT_NEAR(mesh->stats.minEdge, 0.25, 1e-10);
    EXPECT_NEAR(mesh->stats.minAngleDeg, 45.0, 1e-8);
    EXPECT_NEAR(mesh->stats.maxAngleDeg, 90.0, 1e-8);
    // Read the same .msh directly (no gmsh step) and get the same mesh.
    MeshOptions direct;
    direct.kind = SceneKind::File;
    direct.file = mesh->mshPath;
    auto again = MakeMesh(PETSC_COMM_SELF, direct, std::string("square4-again-") + format);
    ASSERT_TRUE(again);
    EXPECT_EQ(again->globalCells, 32);
    EXPECT_EQ(StratumSize(*again, "left", 0), 5);
  }
}

TEST(GmshRoundTrip, SceneLabelsMatchGmshPhysicalGroups) {
  // The counts gmsh itself reports for each physical group equal the DMPlex label sizes.
  MeshOptions o = Annulus(0.3, 1);
  auto mesh = MakeMesh(PETSC_COMM_SELF, o, "annulus-groups");
  ASSERT_TRUE(mesh);
  gmsh::open(mesh->mshPath);
  std::vector<std::pair<int, int>> groups;
  gmsh::model::getPhysicalGroups(groups, 1);
  ASSERT_EQ(groups.size(), 2u);
  for (const auto& [dim, tag] : groups) {
    std::string name;
    gmsh::model::getPhysicalName(dim, tag, name);
    std::vector<std::size_t> nodes;
    std::vector<double> coords;
    gmsh::model::mesh::getNodesForPhysicalGroup(dim, tag, nodes, coords);
    EXPECT_EQ(StratumSize(*mesh, name.c_str(), 0), static_cast<PetscInt>(nodes.size())) << name;
    EXPECT_EQ(StratumSize(*mesh, name.c_str(), 1), static_cast<PetscInt>(nodes.size())) << name << ": closed curve";
  }
  gmsh::clear();
}

TEST(Scenes, EachSceneHasItsLabelsAndArea) {
  struct Case {
    SceneKind kind;
    std::vector<const char*> labels;
    double area;
  };
  const double Rw = 0.5, Ro = 3.0, L = 8.0;
  const double hole = M_PI * Rw * Rw;
  const std::vector<Case> cases = {
      {SceneKind::Disc, {"well", "outer", "rock"}, M_PI * Ro * Ro - hole},
      {SceneKind::Square, {"well", "outer", "left", "right", "top", "bottom", "rock"}, L * L - hole},
      {SceneKind::QuarterDisc, {"well", "outer", "left", "bottom", "rock"}, 0.25 * (M_PI * Ro * Ro - hole)},
      {SceneKind::QuarterSquare, {"well", "outer", "left", "right", "top", "bottom", "rock"}, 0.25 * (L * L - hole)},
  };
  for (const auto& c : cases) {
    MeshOptions o;
    o.kind = c.kind;
    o.R_w = Rw, o.R_o = Ro, o.L = L;
    o.h_well = 0.05;
    o.h_outer = 0.5;
    auto mesh = MakeMesh(PETSC_COMM_SELF, o, SceneKindName(c.kind));
    ASSERT_TRUE(mesh) << SceneKindName(c.kind);
    for (const char* l : c.labels) EXPECT_TRUE(HasLabel(*mesh, l)) << SceneKindName(c.kind) << " " << l;
    // Straight edges on the circles: the polygon misses at most the sagitta area h^2/(8R) per unit length.
    const double sagitta = 2 * M_PI * (Rw * 0.05 * 0.05 / (8 * Rw) + Ro * 0.25 / (8 * Ro));
    EXPECT_NEAR(mesh->stats.area, c.area, sagitta) << SceneKindName(c.kind);
    // Grading: the smallest edges are at the hole, the largest at the outer boundary.
    EXPECT_LT(mesh->stats.minEdge, 0.05 * 1.01);
    EXPECT_GT(mesh->stats.maxEdge, 0.5 * 0.7);
    EXPECT_GT(mesh->stats.minAngleDeg, 20.0);
  }
}

TEST(UserMesh, PhysicalNamesAreMappedByOptions) {
  MeshOptions o;
  o.kind = SceneKind::File;
  o.file = Source("tests/data/two_rings.geo");
  auto unmapped = MakeMesh(PETSC_COMM_WORLD, o, "rings-unmapped");
  ASSERT_TRUE(unmapped);
  EXPECT_FALSE(HasLabel(*unmapped, "well"));
  EXPECT_NE(RequireLabel(*unmapped, "well", "a test"), 0) << "a required label that is missing is an error";

  o.labelMap = {{"well", "borehole"}, {"outer", "farfield"}};
  auto mesh = MakeMesh(PETSC_COMM_WORLD, o, "rings");
  ASSERT_TRUE(mesh);
  EXPECT_TRUE(HasLabel(*mesh, "well"));
  EXPECT_TRUE(HasLabel(*mesh, "outer"));
  EXPECT_EQ(StratumSize(*mesh, "well", 0), StratumSize(*mesh, "borehole", 0));
  EXPECT_EQ(StratumSize(*mesh, "outer", 1), StratumSize(*mesh, "farfield", 1));

  o.labelMap = {{"well", "no_such_group"}};
  EXPECT_FALSE(MakeMesh(PETSC_COMM_WORLD, o, "rings-bad")) << "mapping to a missing group is an error";
}
