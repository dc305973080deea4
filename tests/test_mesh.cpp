// gmsh -> DMPlex: label round trip with pinned counts (formats 2.2 and 4.1), the parametric
// scenes' labels and areas, user physical names mapped by options, statistics.
#include <gmsh.h>

#include <array>
#include <set>
#include <string>

#include "support.hpp"

using namespace breakout;
using namespace breakout::test;

namespace {

// breakout runs gmsh in a child process (src/scene.cpp): these checks read the .msh with a gmsh of
// their own.
void GmshReady() {
  static bool ready = false;
  if (!ready) gmsh::initialize(0, nullptr, false), ready = true;
  gmsh::option::setNumber("General.Terminal", 0);
}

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
  GmshReady();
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

// The scene table (mesh.cpp, Scenes()) is indexed by SceneKind: one row per kind, in its order, the
// names unique; each built scene's geometry says what its row says (a quarter covers a quarter
// of the circle, a scene with a hole is not solid, a circular outer boundary is at R_o).
TEST(Scenes, TheTableHasOneRowPerKindInItsOrder) {
  const auto& table = Scenes();
  ASSERT_EQ(table.size(), static_cast<size_t>(SceneKind::File) + 1);
  std::set<std::string> names;
  for (size_t i = 0; i < table.size(); ++i) {
    EXPECT_EQ(static_cast<size_t>(table[i].kind), i) << table[i].name;
    EXPECT_TRUE(names.insert(table[i].name).second) << "duplicate name " << table[i].name;
    EXPECT_STREQ(SceneKindName(table[i].kind), table[i].name);
  }
  EXPECT_STREQ(SceneKindName(SceneKind::File), "file");
  for (const SceneKind k : {SceneKind::QuarterDisc, SceneKind::Disc, SceneKind::Rectangle}) {
    MeshOptions o;
    o.kind = k;
    o.h_well = 0.1, o.h_outer = 0.6, o.h = 0.02;
    auto mesh = MakeMesh(PETSC_COMM_SELF, o, SceneKindName(k));
    ASSERT_TRUE(mesh) << SceneKindName(k);
    const SceneGeometry& g = mesh->geometry;
    EXPECT_EQ(g.sector, Scene(k).quarter ? 0.25 : 1.0) << SceneKindName(k);
    EXPECT_EQ(g.hasHole(), !Scene(k).solid) << SceneKindName(k);
    EXPECT_EQ(HasLabel(*mesh, "well"), !Scene(k).solid) << SceneKindName(k);
    if (g.circularOuter()) {
      EXPECT_EQ(g.outerDistance(0.3), g.R_o) << SceneKindName(k);
    }
  }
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

// ---------------------------------------------------------------------------------------------
// Solid specimens (no hole) for the calibration tests: the UCS rectangle and the Brazilian disc.

namespace {

// The edges of a label (depth 1) as vertex index pairs (v - vStart), and the label's vertices.
struct LabelEdges {
  std::vector<std::array<PetscInt, 2>> edges;
  std::vector<PetscInt> vertices;
  int nonBoundary = 0;  // edges with two cells: a boundary label must have none
};

LabelEdges EdgesOf(const Mesh& mesh, const char* name) {
  LabelEdges out;
  DMLabel label;
  DMGetLabel(mesh.dm, name, &label);
  if (!label) return out;
  PetscInt vStart, vEnd, eStart, eEnd;
  DMPlexGetDepthStratum(mesh.dm, 0, &vStart, &vEnd);
  DMPlexGetDepthStratum(mesh.dm, 1, &eStart, &eEnd);
  for (PetscInt p = vStart; p < vEnd; ++p) {
    PetscInt v;
    DMLabelGetValue(label, p, &v);
    if (v >= 0) out.vertices.push_back(p - vStart);
  }
  for (PetscInt e = eStart; e < eEnd; ++e) {
    PetscInt v, ns;
    DMLabelGetValue(label, e, &v);
    if (v < 0) continue;
    const PetscInt* cone;
    DMPlexGetCone(mesh.dm, e, &cone);
    DMPlexGetSupportSize(mesh.dm, e, &ns);
    if (ns != 1) ++out.nonBoundary;
    out.edges.push_back({cone[0] - vStart, cone[1] - vStart});
  }
  return out;
}

double X(const Mesh& m, PetscInt v) { return m.vertexXY[2 * v]; }
double Y(const Mesh& m, PetscInt v) { return m.vertexXY[2 * v + 1]; }
double EdgeLength(const Mesh& m, const std::array<PetscInt, 2>& e) {
  return std::hypot(X(m, e[1]) - X(m, e[0]), Y(m, e[1]) - Y(m, e[0]));
}

// gmsh's own node count of a physical group of curves (the DMPlex label must hold the same).
size_t GmshNodes(const std::string& msh, const std::string& group) {
  GmshReady();
  gmsh::open(msh);
  std::vector<std::pair<int, int>> groups;
  gmsh::model::getPhysicalGroups(groups, 1);
  size_t n = 0;
  for (const auto& [dim, tag] : groups) {
    std::string name;
    gmsh::model::getPhysicalName(dim, tag, name);
    if (name != group) continue;
    std::vector<std::size_t> nodes;
    std::vector<double> coords;
    gmsh::model::mesh::getNodesForPhysicalGroup(dim, tag, nodes, coords);
    n = nodes.size();
  }
  gmsh::clear();
  return n;
}

}  // namespace

TEST(SolidSpecimens, RectangleHasItsPlatensSidesAndExactArea) {
  MeshOptions o;
  o.kind = SceneKind::Rectangle;  // defaults: W = 0.05, H = 0.1, -mesh_h 0 -> H / 40
  ASSERT_DOUBLE_EQ(o.specimenSize(), 0.1 / 40);
  auto mesh = MakeMesh(PETSC_COMM_SELF, o, "rectangle");
  ASSERT_TRUE(mesh);
  const double W = 0.05, H = 0.1, h = 0.1 / 40;
  EXPECT_EQ(mesh->geometry.h, h);
  EXPECT_FALSE(mesh->geometry.hasHole());
  EXPECT_FALSE(HasLabel(*mesh, "well")) << "a solid specimen has no well";
  for (const char* l : {"top", "bottom", "left", "right", "outer", "rock"}) EXPECT_TRUE(HasLabel(*mesh, l)) << l;
  // Each side: on its line, boundary edges only, as long as the side, as many edges as gmsh made
  // (an open curve: one vertex more than edges), about length / h of them.
  struct Side {
    const char* name;
    int axis;        // 1: y = value (top/bottom), 0: x = value (left/right)
    double value, length;
  };
  size_t sum = 0;
  for (const Side& s : {Side{"top", 1, H / 2, W}, Side{"bottom", 1, -H / 2, W}, Side{"left", 0, -W / 2, H},
                        Side{"right", 0, W / 2, H}}) {
    const LabelEdges le = EdgesOf(*mesh, s.name);
    EXPECT_EQ(le.nonBoundary, 0) << s.name;
    double length = 0;
    for (const auto& e : le.edges) {
      length += EdgeLength(*mesh, e);
      for (PetscInt v : e) EXPECT_NEAR(mesh->vertexXY[2 * v + s.axis], s.value, 1e-15) << s.name << ": vertex off its line";
    }
    EXPECT_NEAR(length, s.length, 1e-14) << s.name;
    EXPECT_EQ(le.vertices.size(), le.edges.size() + 1) << s.name;
    EXPECT_EQ(le.vertices.size(), GmshNodes(mesh->mshPath, s.name)) << s.name;
    EXPECT_GE(le.edges.size(), static_cast<size_t>(std::floor(s.length / h))) << s.name;
    EXPECT_LE(le.edges.size(), static_cast<size_t>(std::ceil(s.length / h)) + 1) << s.name;
    sum += le.edges.size();
  }
  const LabelEdges outer = EdgesOf(*mesh, "outer");
  EXPECT_EQ(outer.edges.size(), sum) << "'outer' is the four sides";
  EXPECT_EQ(outer.vertices.size(), outer.edges.size()) << "a closed curve";
  EXPECT_EQ(outer.nonBoundary, 0);
  // Straight edges: the area is W H to rounding.
  EXPECT_NEAR(mesh->stats.area, W * H, 1e-12 * W * H);
  EXPECT_LE(mesh->stats.maxEdge, 1.5 * h);
  EXPECT_GT(mesh->stats.minAngleDeg, 30.0);
  PetscPrintf(PETSC_COMM_WORLD, "rectangle %g x %g, h %g: %" PetscInt_FMT " cells, %zu boundary edges, area error %.2e\n",
              W, H, h, mesh->stats.cells, outer.edges.size(), std::fabs(mesh->stats.area - W * H) / (W * H));
}

TEST(SolidSpecimens, SolidDiscHasItsLoadingArcsAndInscribedArea) {
  MeshOptions o;
  o.kind = SceneKind::SolidDisc;
  o.R_o = 0.025;  // a 50 mm Brazilian disc; -mesh_platen_angle 5 (default), -mesh_h 0 -> 2 R_o / 40
  const double R = o.R_o, alpha = o.platenAngleDeg * M_PI / 180, h = 2 * R / 40;
  ASSERT_DOUBLE_EQ(o.specimenSize(), h);
  auto mesh = MakeMesh(PETSC_COMM_SELF, o, "solid-disc");
  ASSERT_TRUE(mesh);
  EXPECT_FALSE(mesh->geometry.hasHole());
  EXPECT_FALSE(mesh->geometry.circularOuter()) << "no annulus: no Thiem or thick-walled-cylinder reference";
  for (const char* l : {"well", "left", "right"}) EXPECT_FALSE(HasLabel(*mesh, l)) << l;
  for (const char* l : {"top", "bottom", "sides", "outer", "rock"}) EXPECT_TRUE(HasLabel(*mesh, l)) << l;
  auto angleOf = [&](PetscInt v) { return std::atan2(Y(*mesh, v), X(*mesh, v)); };  // (-pi, pi]
  // Every boundary vertex on the circle.
  const LabelEdges outer = EdgesOf(*mesh, "outer");
  for (PetscInt v : outer.vertices) EXPECT_NEAR(std::hypot(X(*mesh, v), Y(*mesh, v)), R, 1e-15) << "vertex " << v;
  EXPECT_EQ(outer.vertices.size(), outer.edges.size()) << "a closed curve";
  EXPECT_EQ(outer.nonBoundary, 0);
  // The loading arcs: within +-alpha of +y (top) and -y (bottom), their end points at exactly that
  // angle, a node at the apex; edges as many as gmsh made, about 2 alpha R / h.
  size_t platenEdges[2];
  for (int k = 0; k < 2; ++k) {
    const char* name = k == 0 ? "top" : "bottom";
    const double centre = k == 0 ? M_PI / 2 : -M_PI / 2;
    const LabelEdges le = EdgesOf(*mesh, name);
    EXPECT_EQ(le.nonBoundary, 0) << name;
    double lo = 10, hi = -10, apex = 10;
    for (PetscInt v : le.vertices) {
      const double d = angleOf(v) - centre;
      lo = std::min(lo, d), hi = std::max(hi, d), apex = std::min(apex, std::fabs(d));
    }
    EXPECT_NEAR(lo, -alpha, 1e-12) << name << ": arc end point";
    EXPECT_NEAR(hi, alpha, 1e-12) << name << ": arc end point";
    EXPECT_LT(apex, 1e-15) << name << ": a node on the y axis";
    EXPECT_EQ(le.vertices.size(), le.edges.size() + 1) << name << ": one open arc";
    EXPECT_EQ(le.vertices.size(), GmshNodes(mesh->mshPath, name)) << name;
    EXPECT_GE(le.edges.size(), static_cast<size_t>(std::floor(2 * alpha * R / h))) << name;
    EXPECT_LE(le.edges.size(), static_cast<size_t>(std::ceil(2 * alpha * R / h)) + 2) << name;
    platenEdges[k] = le.edges.size();
  }
  EXPECT_EQ(platenEdges[0], platenEdges[1]) << "top and bottom alike";
  // 'sides': the rest of the circle, outside the loading arcs (their end points shared).
  const LabelEdges sides = EdgesOf(*mesh, "sides");
  EXPECT_EQ(sides.nonBoundary, 0);
  for (PetscInt v : sides.vertices) EXPECT_GE(std::fabs(std::fabs(angleOf(v)) - M_PI / 2), alpha - 1e-12) << "vertex " << v;
  EXPECT_EQ(sides.edges.size() + platenEdges[0] + platenEdges[1], outer.edges.size());
  EXPECT_EQ(sides.vertices.size(), sides.edges.size() + 2) << "two open arcs";
  EXPECT_EQ(sides.vertices.size(), GmshNodes(mesh->mshPath, "sides"));

  // Area: the inscribed polygon misses, per boundary chord of angle theta_i, the circular segment
  // R^2 (theta_i - sin theta_i) / 2. (1) The measured area plus the segments is pi R^2 to rounding.
  // (2) theta - sin theta <= theta^3 / 6 and sum theta_i = 2 pi give a loss of at most
  // pi R^2 theta_max^2 / 6; gmsh's arc edges are about h long or shorter, theta_max <= h / R (1%).
  double segments = 0, thetaMax = 0;
  for (const auto& e : outer.edges) {
    const double theta = 2 * std::asin(EdgeLength(*mesh, e) / (2 * R));
    segments += R * R * (theta - std::sin(theta)) / 2;
    thetaMax = std::max(thetaMax, theta);
  }
  const double disc = M_PI * R * R, loss = disc - mesh->stats.area, bound = disc * (h / R) * (h / R) / 6;
  EXPECT_NEAR(mesh->stats.area + segments, disc, 1e-12 * disc);
  EXPECT_GT(loss, 0);
  EXPECT_LE(loss, disc * thetaMax * thetaMax / 6) << "the bound with the measured largest chord angle";
  EXPECT_LE(thetaMax, h / R * 1.01) << "gmsh's arc edges are about h or shorter";
  EXPECT_LE(loss, bound * 1.01 * 1.01) << "the bound for the element size";
  EXPECT_GT(mesh->stats.minAngleDeg, 30.0);
  PetscPrintf(PETSC_COMM_WORLD, "solid disc R %g, h %g: %" PetscInt_FMT " cells, %zu boundary edges (top %zu, bottom %zu), "
              "area loss %.3e of pi R^2 (bound (h/R)^2/6 = %.3e), polygon identity error %.1e\n",
              R, h, mesh->stats.cells, outer.edges.size(), platenEdges[0], platenEdges[1], loss / disc, bound / disc,
              std::fabs(mesh->stats.area + segments - disc) / disc);
}

TEST(SolidSpecimens, OuterDistanceAndSummaryKeys) {
  SceneGeometry g;
  g.kind = SceneKind::Rectangle;
  g.width = 0.05, g.height = 0.1;
  EXPECT_NEAR(g.outerDistance(0), 0.025, 1e-16);
  EXPECT_NEAR(g.outerDistance(M_PI / 2), 0.05, 1e-16);
  EXPECT_NEAR(g.outerDistance(std::atan2(0.05, 0.025)), std::hypot(0.025, 0.05), 1e-15) << "the corner";
  Json rect;
  SetGeometryJson(g, rect);
  EXPECT_NE(rect.str().find("\"width_m\": 0.05"), std::string::npos) << rect.str();
  EXPECT_NE(rect.str().find("\"height_m\": 0.1"), std::string::npos) << rect.str();
  EXPECT_EQ(rect.str().find("R_w_m"), std::string::npos) << "no hole radius for a solid specimen";
  g.kind = SceneKind::SolidDisc;
  g.R_o = 0.025;
  EXPECT_EQ(g.outerDistance(1.0), 0.025);
  EXPECT_EQ(g.sector, 1.0);
  Json disc;
  SetGeometryJson(g, disc);
  EXPECT_NE(disc.str().find("\"platen_half_angle_deg\": 5"), std::string::npos) << disc.str();
  EXPECT_EQ(disc.str().find("R_w_m"), std::string::npos);
}
