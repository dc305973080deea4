// DMPlex from gmsh: options, loading on rank 0, label mapping, natural numbering, distribution,
// vertex coordinates and statistics.
#include "breakout/mesh.hpp"

#include <petscsf.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>

#include "breakout/logging.hpp"
#include "breakout/util.hpp"

namespace breakout {

const std::vector<SceneTraits>& Scenes() {
  using O = SceneTraits::Outer;
  static const std::vector<SceneTraits> table = {
      // kind                    name              outer           solid  quarter
      {SceneKind::Disc,          "disc",           O::Circle,      false, false},  // a disc with a centred hole
      {SceneKind::Square,        "square",         O::Square,      false, false},  // a square with a centred hole
      {SceneKind::QuarterDisc,   "quarter_disc",   O::Circle,      false, true},
      {SceneKind::QuarterSquare, "quarter_square", O::Square,      false, true},
      {SceneKind::Rectangle,     "rectangle",      O::Rectangle,   true,  false},  // the UCS specimen
      {SceneKind::SolidDisc,     "solid_disc",     O::Circle,      true,  false},  // the Brazilian disc
      {SceneKind::File,          "file",           O::FromOptions, false, false},  // -mesh_file (.geo, .msh)
  };
  return table;
}

double SceneGeometry::outerDistance(double theta) const {
  switch (Scene(kind).outer) {
    case SceneTraits::Outer::Rectangle:
      return 1.0 / std::max(std::fabs(std::cos(theta)) / (0.5 * width), std::fabs(std::sin(theta)) / (0.5 * height));
    case SceneTraits::Outer::Square:
      return 0.5 * L / std::max(std::fabs(std::cos(theta)), std::fabs(std::sin(theta)));
    case SceneTraits::Outer::Circle:
    case SceneTraits::Outer::FromOptions: break;
  }
  return R_o;
}

void SetGeometryJson(const SceneGeometry& g, Json& j) {
  if (g.kind == SceneKind::Rectangle) {
    j.set("width_m", g.width).set("height_m", g.height).set("h_m", g.h);
  } else if (g.kind == SceneKind::SolidDisc) {
    j.set("R_o_m", g.R_o).set("platen_half_angle_deg", g.platenAngleDeg).set("h_m", g.h);
  } else {
    j.set("R_w_m", g.R_w).set("R_o_m", g.R_o).set("L_m", g.L).set("sector", g.sector);
  }
}

Mesh::~Mesh() {
  if (dm && !MpiFinalized()) DMDestroy(&dm);
}

namespace {

// The mesh options' values, each refused by name with its value; warnings where the mesh would be
// too coarse to mean much.
PetscErrorCode CheckMeshOptions(MPI_Comm comm, const MeshOptions& o) {
  PetscFunctionBeginUser;
  const SceneTraits& scene = Scene(o.kind);
  const bool solid = scene.solid;
  using Outer = SceneTraits::Outer;
  PetscCheck(solid || o.R_w > 0, comm, PETSC_ERR_USER_INPUT, "-mesh_R_w must be > 0, got %g", o.R_w);
  PetscCheck(solid || scene.outer != Outer::Circle || o.R_o > o.R_w, comm, PETSC_ERR_USER_INPUT,
             "-mesh_R_o (%g) must exceed -mesh_R_w (%g)", o.R_o, o.R_w);
  PetscCheck(o.kind != SceneKind::SolidDisc || o.R_o > 0, comm, PETSC_ERR_USER_INPUT,
             "-mesh_R_o must be > 0 for -mesh_geometry solid_disc, got %g", o.R_o);
  // The solid specimens' values are checked whatever the scene: their defaults are valid.
  PetscCheck(o.width > 0, comm, PETSC_ERR_USER_INPUT, "-mesh_width must be > 0, got %g", o.width);
  PetscCheck(o.height > 0, comm, PETSC_ERR_USER_INPUT, "-mesh_height must be > 0, got %g", o.height);
  PetscCheck(o.platenAngleDeg > 0 && o.platenAngleDeg < 90, comm, PETSC_ERR_USER_INPUT,
             "-mesh_platen_angle must lie in (0, 90) degrees, got %g", o.platenAngleDeg);
  PetscCheck(o.h >= 0, comm, PETSC_ERR_USER_INPUT, "-mesh_h must be >= 0 (0: the specimen height / 40), got %g", o.h);
  PetscCheck(scene.outer != Outer::Square || 0.5 * o.L > o.R_w, comm,
             PETSC_ERR_USER_INPUT, "-mesh_L (%g) must exceed the hole diameter 2*-mesh_R_w (%g)", o.L, 2 * o.R_w);
  PetscCheck(o.h_radius >= 0, comm, PETSC_ERR_USER_INPUT, "-mesh_h_radius must be >= 0, got %g", o.h_radius);
  PetscCheck(o.h_well > 0 && o.h_outer > 0, comm, PETSC_ERR_USER_INPUT,
             "-mesh_h_well (%g) and -mesh_h_outer (%g) must be > 0", o.h_well, o.h_outer);
  PetscCheck(o.refine >= 0 && o.refine <= 8, comm, PETSC_ERR_USER_INPUT, "-mesh_refine must be in [0, 8], got %d",
             o.refine);
  PetscCheck(o.order == 1 || o.order == 2, comm, PETSC_ERR_USER_INPUT, "-mesh_order must be 1 or 2, got %d", o.order);
  // Lengths must be finite, and the mesh they ask for must fit one machine: gmsh aborts (SIGABRT,
  // not an exception breakout can catch) on sizes like 1e-300 or inf (found by tests/fuzz).
  const std::pair<const char*, double> lengths[] = {{"-mesh_R_w", o.R_w},       {"-mesh_R_o", o.R_o},
                                                    {"-mesh_L", o.L},           {"-mesh_width", o.width},
                                                    {"-mesh_height", o.height}, {"-mesh_h", o.h},
                                                    {"-mesh_h_well", o.h_well}, {"-mesh_h_outer", o.h_outer},
                                                    {"-mesh_h_radius", o.h_radius}};
  for (const auto& [name, value] : lengths)
    PetscCheck(std::isfinite(value), comm, PETSC_ERR_USER_INPUT, "%s must be a finite length, got %g", name, value);
  if (o.kind != SceneKind::File) {
    const double area = scene.outer == Outer::Rectangle ? o.width * o.height
                        : scene.outer == Outer::Square  ? o.L * o.L
                                                        : M_PI * o.R_o * o.R_o;
    const char* smallest = solid ? "-mesh_h" : o.h_well <= o.h_outer ? "-mesh_h_well" : "-mesh_h_outer";
    const double h = solid ? o.specimenSize() : std::min(o.h_well, o.h_outer);
    // At most this many triangles at the smallest size everywhere: the upper bound of a graded mesh.
    const double triangles = 2 * area / (h * h) * std::pow(4.0, o.refine), limit = 1e8;
    PetscCheck(triangles <= limit, comm, PETSC_ERR_USER_INPUT,
               "%s %g: the scene's mesh could have up to %.3g triangles at that size (area %g m^2%s), more than the %g "
               "one machine holds; give a larger element size",
               smallest, h, triangles, area, o.refine ? ", refined" : "", limit);
  }
  const double hSolid = o.specimenSize() / std::pow(2.0, o.refine);
  if (o.kind == SceneKind::SolidDisc && 2 * o.platenAngleDeg * M_PI / 180 * o.R_o / hSolid < 2)
    PetscCall(PetscPrintf(comm, "breakout: warning: each loading arc (-mesh_platen_angle %g, radius %g) is shorter than two "
                                "elements of size %g (-mesh_h): the platen load acts on very few nodes\n",
                          o.platenAngleDeg, o.R_o, hSolid));
  if (o.kind == SceneKind::Rectangle && std::min(o.width, o.height) / hSolid < 4)
    PetscCall(PetscPrintf(comm, "breakout: warning: element size %g (-mesh_h) gives fewer than 4 elements across the %g x %g rectangle: "
                                "expect a coarse answer\n", hSolid, o.width, o.height));
  if (!solid && o.kind != SceneKind::File && 2 * M_PI * o.R_w / (o.h_well / std::pow(2.0, o.refine)) < 12)
    PetscCall(PetscPrintf(comm, "breakout: warning: -mesh_h_well %g gives fewer than 12 segments on the hole (radius %g): "
                                "expect a coarse answer\n", o.h_well, o.R_w));
  PetscFunctionReturn(0);
}

}  // namespace

PetscErrorCode MeshOptionsFromOptions(MPI_Comm comm, int defaultOrder, MeshOptions& o) {
  std::vector<const char*> kinds;  // the parametric scenes, in the table's order
  for (const auto& s : Scenes())
    if (s.kind != SceneKind::File) kinds.push_back(s.name);
  const PetscInt nKinds = static_cast<PetscInt>(kinds.size());
  static const char* formats[] = {"msh41", "msh22"};
  char buf[PETSC_MAX_PATH_LEN] = "";
  PetscBool set = PETSC_FALSE;
  PetscInt kind = 0, format = 0, refine = 0, order = defaultOrder;
  PetscBool binary = o.binary ? PETSC_TRUE : PETSC_FALSE;
  PetscFunctionBeginUser;
  PetscOptionsBegin(comm, "mesh_", "Geometry and mesh", "breakout");
  PetscCall(PetscOptionsEList("-geometry",
                              "Parametric scene: a disc or a square with a centred hole, or a quarter of either; or a "
                              "solid specimen with no hole (no 'well'): rectangle (UCS) or solid_disc (Brazilian)",
                              "", kinds.data(), nKinds, kinds[0], &kind, nullptr));
  PetscCall(PetscOptionsString("-file", "Mesh a user .geo with gmsh, or read a .msh (2.2 or 4.1); overrides -mesh_geometry",
                               "", buf, buf, sizeof buf, &set));
  PetscCall(PetscOptionsReal("-R_w", "Hole (well) radius [m]", "", o.R_w, &o.R_w, nullptr));
  PetscCall(PetscOptionsReal("-R_o", "Outer radius of the disc [m] (the radius of solid_disc)", "", o.R_o, &o.R_o, nullptr));
  PetscCall(PetscOptionsReal("-L", "Edge length of the square [m]", "", o.L, &o.L, nullptr));
  PetscCall(PetscOptionsReal("-width", "rectangle: width W along x [m], centred at the origin; 'left'/'right' at x = -/+ W/2",
                             "", o.width, &o.width, nullptr));
  PetscCall(PetscOptionsReal("-height",
                             "rectangle: height H along y [m]; 'bottom'/'top' (the platens) at y = -/+ H/2, 'outer' all four sides",
                             "", o.height, &o.height, nullptr));
  PetscCall(PetscOptionsReal("-platen_angle",
                             "solid_disc (radius -mesh_R_o): half-angle [deg] of the loading arcs 'top' and 'bottom' about "
                             "+y and -y (a curved loading strip, as under the curved jaws of ISRM's Brazilian test: 5 gives "
                             "a 10 deg contact arc); the rest of the circle is 'sides', all of it 'outer'",
                             "", o.platenAngleDeg, &o.platenAngleDeg, nullptr));
  PetscBool embed = o.embedDiameter ? PETSC_TRUE : PETSC_FALSE;
  PetscCall(PetscOptionsBool("-embed_diameter",
                             "solid_disc and disc: put element edges along the diameter x = 0 (the solid disc's loaded "
                             "diameter, the Brazilian test's crack path: cases/brazilian sets it, see docs/fracture.md; "
                             "on the disc with a hole, from the wall to the outer circle on both sides: a straight crack "
                             "path for the cubic-law test)",
                             "", embed, &embed, nullptr));
  o.embedDiameter = embed;
  PetscCall(PetscOptionsReal("-h",
                             "Uniform element size of rectangle and solid_disc [m] (-mesh_h_well/-mesh_h_outer are for the "
                             "scenes with a hole); 0: the specimen height / 40 (H, or the diameter 2 R_o)",
                             "", o.h, &o.h, nullptr));
  PetscCall(PetscOptionsReal("-h_well", "Element size at the hole [m]", "", o.h_well, &o.h_well, nullptr));
  PetscCall(PetscOptionsReal("-h_outer", "Element size at the outer boundary [m] (linear grading in between)", "",
                             o.h_outer, &o.h_outer, nullptr));
  PetscCall(PetscOptionsReal("-h_radius",
                             "Scenes with a hole: the size -mesh_h_well holds out to this radius, then grows linearly to "
                             "-mesh_h_outer at the outer boundary (a fine fracture zone in a coarse continuum; 0: the hole "
                             "radius) [m]",
                             "", o.h_radius, &o.h_radius, nullptr));
  PetscCall(PetscOptionsInt("-refine", "Uniform refinements by gmsh (new boundary nodes lie on the curves)", "",
                            refine, &refine, nullptr));
  PetscCall(PetscOptionsInt("-order", "Geometric order of the elements (1 straight, 2 curved); default: the Darcy degree",
                            "", order, &order, nullptr));
  PetscCall(PetscOptionsEList("-format", "Format of the .msh file breakout writes and PETSc reads", "", formats, 2,
                              formats[0], &format, nullptr));
  PetscCall(PetscOptionsBool("-binary", "Write the .msh in binary (faster for large meshes)", "", binary, &binary, nullptr));
  o.labelMap.clear();
  for (const auto& canonical : CanonicalLabels()) {
    char name[256] = "";
    PetscBool given = PETSC_FALSE;
    const std::string opt = "-label_" + canonical, help = "Physical name in the mesh file that plays the role of '" + canonical + "'";
    PetscCall(PetscOptionsString(opt.c_str(), help.c_str(), "", canonical.c_str(), name, sizeof name, &given));
    if (given && canonical != name) o.labelMap.emplace_back(canonical, name);
  }
  PetscOptionsEnd();
  o.kind = set ? SceneKind::File : static_cast<SceneKind>(kind);
  o.file = set ? buf : "";
  o.refine = static_cast<int>(refine);
  o.order = static_cast<int>(order);
  o.format = formats[format];
  o.binary = binary;
  PetscCall(CheckMeshOptions(comm, o));
  PetscFunctionReturn(0);
}

namespace {

// Sets a PETSc option unless the user gave it.
PetscErrorCode DefaultOption(const char* name, const char* value) {
  PetscBool has;
  PetscFunctionBeginUser;
  PetscCall(PetscOptionsHasName(nullptr, nullptr, name, &has));
  if (!has) PetscCall(PetscOptionsSetValue(nullptr, name, value));
  PetscFunctionReturn(0);
}

std::vector<std::string> PhysicalLabelNames(DM dm) {
  std::vector<std::string> names;
  PetscInt n = 0;
  DMGetNumLabels(dm, &n);
  for (PetscInt i = 0; i < n; ++i) {
    const char* name;
    DMGetLabelName(dm, i, &name);
    if (!std::strcmp(name, "depth") || !std::strcmp(name, "celltype")) continue;
    names.emplace_back(name);
  }
  return names;
}

std::string JoinNames(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
  return s.empty() ? "(none)" : s;
}

PetscErrorCode ComputeCellVertices(Mesh& mesh) {
  PetscInt vStart, vEnd, cStart, cEnd;
  PetscFunctionBeginUser;
  PetscCall(DMPlexGetDepthStratum(mesh.dm, 0, &vStart, &vEnd));
  PetscCall(DMPlexGetHeightStratum(mesh.dm, 0, &cStart, &cEnd));
  mesh.cellVertices.assign(3 * (cEnd - cStart), -1);
  for (PetscInt c = cStart; c < cEnd; ++c) {
    PetscInt n, *closure = nullptr, k = 0;
    PetscCall(DMPlexGetTransitiveClosure(mesh.dm, c, PETSC_TRUE, &n, &closure));
    for (PetscInt i = 0; i < n; ++i)
      if (closure[2 * i] >= vStart && closure[2 * i] < vEnd && k < 3) mesh.cellVertices[3 * (c - cStart) + k++] = closure[2 * i] - vStart;
    PetscCall(DMPlexRestoreTransitiveClosure(mesh.dm, c, PETSC_TRUE, &n, &closure));
    PetscCheck(k == 3, PETSC_COMM_SELF, PETSC_ERR_SUP, "cell %" PetscInt_FMT " is not a triangle (%" PetscInt_FMT " vertices)", c, k);
  }
  PetscFunctionReturn(0);
}

// Vertex coordinates for every local vertex, also when the coordinate field is of higher
// order (then evaluated at the reference corners of each cell).
PetscErrorCode ComputeVertexCoordinates(Mesh& mesh) {
  DM dm = mesh.dm;
  PetscInt vStart, vEnd, cStart, cEnd;
  PetscFunctionBeginUser;
  PetscCall(DMPlexGetDepthStratum(dm, 0, &vStart, &vEnd));
  PetscCall(DMPlexGetHeightStratum(dm, 0, &cStart, &cEnd));
  mesh.vertexXY.assign(2 * (vEnd - vStart), 0.0);
  DM cdm;
  PetscSection cs;
  Vec coords;
  PetscCall(DMGetCoordinateDM(dm, &cdm));
  PetscCall(DMGetLocalSection(cdm, &cs));
  PetscCall(DMGetCoordinatesLocal(dm, &coords));
  PetscInt vdof = 0;
  if (vEnd > vStart) PetscCall(PetscSectionGetDof(cs, vStart, &vdof));
  mesh.geometryOrder = (vdof == 2 || vEnd == vStart) ? 1 : 2;
  if (mesh.geometryOrder == 1) {
    const PetscScalar* x;
    PetscCall(VecGetArrayRead(coords, &x));
    for (PetscInt v = vStart; v < vEnd; ++v) {
      PetscInt off;
      PetscCall(PetscSectionGetOffset(cs, v, &off));
      mesh.vertexXY[2 * (v - vStart)] = PetscRealPart(x[off]);
      mesh.vertexXY[2 * (v - vStart) + 1] = PetscRealPart(x[off + 1]);
    }
    PetscCall(VecRestoreArrayRead(coords, &x));
  } else {
    // Higher-order coordinates: map the reference corners through each cell's geometry (the
    // closure vertices are in the order of the reference corners).
    PetscQuadrature corners;
    PetscReal *points, *weights;
    PetscCall(PetscMalloc1(6, &points));
    PetscCall(PetscMalloc1(3, &weights));
    const PetscReal ref[6] = {-1, -1, 1, -1, -1, 1};
    for (int i = 0; i < 6; ++i) points[i] = ref[i];
    for (int i = 0; i < 3; ++i) weights[i] = 2.0 / 3.0;
    PetscCall(PetscQuadratureCreate(PETSC_COMM_SELF, &corners));
    PetscCall(PetscQuadratureSetData(corners, 2, 1, 3, points, weights));
    for (PetscInt c = cStart; c < cEnd; ++c) {
      PetscReal xy[6], J[12], invJ[12], detJ[3];
      PetscCall(DMPlexComputeCellGeometryFEM(dm, c, corners, xy, J, invJ, detJ));
      for (int k = 0; k < 3; ++k) {
        const PetscInt v = mesh.cellVertices[3 * (c - cStart) + k];
        mesh.vertexXY[2 * v] = xy[2 * k];
        mesh.vertexXY[2 * v + 1] = xy[2 * k + 1];
      }
    }
    PetscCall(PetscQuadratureDestroy(&corners));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode ComputeStats(Mesh& mesh) {
  DM dm = mesh.dm;
  PetscInt vStart, vEnd, cStart, cEnd, eStart, eEnd;
  PetscFunctionBeginUser;
  PetscCall(DMPlexGetDepthStratum(dm, 0, &vStart, &vEnd));
  PetscCall(DMPlexGetDepthStratum(dm, 1, &eStart, &eEnd));
  PetscCall(DMPlexGetHeightStratum(dm, 0, &cStart, &cEnd));
  const double* X = mesh.vertexXY.data();
  double mins[2] = {PETSC_MAX_REAL, PETSC_MAX_REAL}, maxs[2] = {0, 0}, area = 0;  // edge, angle
  for (PetscInt e = eStart; e < eEnd; ++e) {
    const PetscInt* cone;
    PetscCall(DMPlexGetCone(dm, e, &cone));
    const double* a = X + 2 * (cone[0] - vStart);
    const double* b = X + 2 * (cone[1] - vStart);
    const double len = std::hypot(b[0] - a[0], b[1] - a[1]);
    mins[0] = std::min(mins[0], len);
    maxs[0] = std::max(maxs[0], len);
  }
  for (PetscInt c = cStart; c < cEnd; ++c) {
    const PetscInt* vs = &mesh.cellVertices[3 * (c - cStart)];
    for (int i = 0; i < 3; ++i) {
      const double* p = X + 2 * vs[i];
      const double* q = X + 2 * vs[(i + 1) % 3];
      const double* r = X + 2 * vs[(i + 2) % 3];
      const double ux = q[0] - p[0], uy = q[1] - p[1], wx = r[0] - p[0], wy = r[1] - p[1];
      const double angle = std::atan2(std::fabs(ux * wy - uy * wx), ux * wx + uy * wy) * 180.0 / M_PI;
      mins[1] = std::min(mins[1], angle);
      maxs[1] = std::max(maxs[1], angle);
      if (i == 0) area += 0.5 * std::fabs(ux * wy - uy * wx);
    }
  }
  MPI_Comm comm = PetscObjectComm((PetscObject)dm);
  double gmins[2], gmaxs[2], garea;
  PetscCallMPI(MPI_Allreduce(mins, gmins, 2, MPI_DOUBLE, MPI_MIN, comm));
  PetscCallMPI(MPI_Allreduce(maxs, gmaxs, 2, MPI_DOUBLE, MPI_MAX, comm));
  PetscCallMPI(MPI_Allreduce(&area, &garea, 1, MPI_DOUBLE, MPI_SUM, comm));
  mesh.stats.cells = mesh.globalCells;
  mesh.stats.vertices = mesh.globalVertices;
  mesh.stats.minEdge = gmins[0];
  mesh.stats.maxEdge = gmaxs[0];
  mesh.stats.minAngleDeg = gmins[1];
  mesh.stats.maxAngleDeg = gmaxs[1];
  mesh.stats.area = garea;
  PetscFunctionReturn(0);
}

}  // namespace

// The values of a label over all ranks (a rank may hold none of its points).
PetscErrorCode LabelValuesAllRanks(DM dm, const char* name, std::vector<PetscInt>& values) {
  MPI_Comm comm = PetscObjectComm((PetscObject)dm);
  DMLabel label;
  IS is;
  PetscInt n = 0;  // no label on this rank: no values
  const PetscInt* v;
  PetscFunctionBeginUser;
  PetscCall(DMGetLabel(dm, name, &label));
  std::vector<PetscInt> local;
  if (label) {
    PetscCall(DMLabelGetValueIS(label, &is));
    PetscCall(ISGetLocalSize(is, &n));
    PetscCall(ISGetIndices(is, &v));
    local.assign(v, v + n);
    PetscCall(ISRestoreIndices(is, &v));
    PetscCall(ISDestroy(&is));
  }
  PetscMPIInt size, count = static_cast<PetscMPIInt>(n);
  PetscCallMPI(MPI_Comm_size(comm, &size));
  std::vector<PetscMPIInt> counts(size), displs(size, 0);
  PetscCallMPI(MPI_Allgather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, comm));
  for (int r = 1; r < size; ++r) displs[r] = displs[r - 1] + counts[r - 1];
  values.resize(displs[size - 1] + counts[size - 1]);
  PetscCallMPI(MPI_Allgatherv(local.data(), count, MPIU_INT, values.data(), counts.data(), displs.data(), MPIU_INT, comm));
  std::sort(values.begin(), values.end());
  values.erase(std::unique(values.begin(), values.end()), values.end());
  PetscFunctionReturn(0);
}

bool IsCanonicalLabel(const std::string& label) {
  const auto& c = CanonicalLabels();
  return std::find(c.begin(), c.end(), label) != c.end();
}

bool HasLabel(const Mesh& mesh, const std::string& label) {
  PetscBool has = PETSC_FALSE;
  DMHasLabel(mesh.dm, label.c_str(), &has);
  return has;
}

PetscErrorCode LabelVertexRadii(const Mesh& mesh, const std::string& label, double& rMin, double& rMax) {
  DMLabel l = nullptr;
  PetscInt eStart, eEnd, vStart, vEnd;
  PetscFunctionBeginUser;
  double local[2] = {PETSC_MAX_REAL, PETSC_MAX_REAL}, global[2];  // min r, min -r
  if (HasLabel(mesh, label)) PetscCall(DMGetLabel(mesh.dm, label.c_str(), &l));
  PetscCall(DMPlexGetHeightStratum(mesh.dm, 1, &eStart, &eEnd));
  PetscCall(DMPlexGetDepthStratum(mesh.dm, 0, &vStart, &vEnd));
  for (PetscInt e = eStart; l && e < eEnd; ++e) {
    PetscInt value;
    PetscCall(DMLabelGetValue(l, e, &value));
    if (value < 0) continue;
    const PetscInt* cone;
    PetscCall(DMPlexGetCone(mesh.dm, e, &cone));
    for (int k = 0; k < 2; ++k) {
      const PetscInt v = cone[k] - vStart;
      const double r = std::hypot(mesh.vertexXY[2 * v], mesh.vertexXY[2 * v + 1]);
      local[0] = std::min(local[0], r), local[1] = std::min(local[1], -r);
    }
  }
  PetscCallMPI(MPI_Allreduce(local, global, 2, MPI_DOUBLE, MPI_MIN, PetscObjectComm((PetscObject)mesh.dm)));
  rMin = global[0], rMax = -global[1];
  PetscFunctionReturn(0);
}

PetscErrorCode RequireLabel(const Mesh& mesh, const std::string& label, const std::string& neededFor) {
  PetscFunctionBeginUser;
  PetscCheck(HasLabel(mesh, label), PetscObjectComm((PetscObject)mesh.dm), PETSC_ERR_USER_INPUT,
             "the mesh %s has no physical group '%s', needed for %s. Its physical groups are: %s. %s%s%s",
             mesh.source.c_str(), label.c_str(), neededFor.c_str(), JoinNames(mesh.labelNames).c_str(),
             IsCanonicalLabel(label) ? "Name one of them with -mesh_label_" : "Name one of them in the option that asked for it",
             IsCanonicalLabel(label) ? label.c_str() : "", IsCanonicalLabel(label) ? " NAME" : "");
  PetscFunctionReturn(0);
}

namespace {

// 1. gmsh on rank 0 (scene or .geo), or the user's .msh as it is: mesh.mshPath is the file PETSc
// reads, mesh.source what it came from.
PetscErrorCode WriteMeshFile(MPI_Comm comm, const MeshOptions& o, const std::string& mshPath, Mesh& mesh) {
  PetscMPIInt rank;
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  std::string error, readPath = mshPath;
  PetscCall(PetscLogEventBegin(Events().gmsh, 0, 0, 0, 0));
  if (rank == 0) {
    if (o.kind != SceneKind::File) {
      mesh.source = std::string("scene '") + SceneKindName(o.kind) + "'";
      error = GmshBuildScene(o, mshPath);
    } else {
      mesh.source = "file '" + o.file + "'";
      const std::string ext = FileExtension(o.file);
      if (!RegularFileExists(o.file)) {
        error = "-mesh_file " + o.file + (FileExists(o.file) ? ": not a regular file" : ": no such file");
      } else if (ext == "geo") {
        error = GmshMeshGeoFile(o, o.file, mshPath);
      } else if (ext == "msh") {
        if (o.refine > 0 || o.order > 1) {
          // gmsh refines / raises the order of the stored mesh, without the CAD curves: new boundary
          // nodes stay on the straight edges (use the .geo for a refinement study).
          std::fprintf(stderr, "breakout: warning: -mesh_file %s is a mesh without geometry: -mesh_refine / -mesh_order "
                       "put new boundary nodes on straight edges, not on the curves\n", o.file.c_str());
          error = GmshMeshGeoFile(o, o.file, mshPath);
        } else {
          readPath = o.file;
          error = GmshCheckMshFile(o.file);
        }
      } else {
        error = "-mesh_file " + o.file + ": unknown extension '." + ext + "' (expected .geo or .msh)";
      }
    }
  }
  PetscCall(PetscLogEventEnd(Events().gmsh, 0, 0, 0, 0));
  PetscCall(BroadcastString(comm, error));
  PetscCheck(error.empty(), comm, PETSC_ERR_USER_INPUT, "%s", error.c_str());
  PetscCall(BroadcastString(comm, readPath));
  PetscCall(BroadcastString(comm, mesh.source));
  mesh.mshPath = readPath;

  PetscFunctionReturn(0);
}

// 2. PETSc reads the .msh on rank 0: one label per physical name (its edges or cells; the
// vertices are added below, which also works for second-order meshes).
PetscErrorCode ReadSerialPlex(MPI_Comm comm, const MeshOptions& o, Mesh& mesh, DM& serial) {
  PetscMPIInt rank;
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  const std::string& readPath = mesh.mshPath;
  PetscCall(DefaultOption("-dm_plex_gmsh_use_regions", "true"));
  PetscCall(DMPlexCreateGmshFromFile(comm, readPath.c_str(), PETSC_TRUE, &serial));
  PetscCall(PetscObjectSetName((PetscObject)serial, "mesh"));
  {
    PetscInt dim;
    PetscCall(DMGetDimension(serial, &dim));
    if (dim != 2) PetscCall(DMDestroy(&serial));
    PetscCheck(dim == 2, comm, PETSC_ERR_USER_INPUT,
               "the mesh %s has no triangles (its highest elements are of dimension %" PetscInt_FMT "): gmsh writes only "
               "the elements of physical groups, so a .geo needs a Physical Surface holding the rock (e.g. "
               "Physical Surface(\"rock\") = {1};)",
               o.kind == SceneKind::File ? o.file.c_str() : SceneKindName(o.kind), dim);
  }
  // Rank 0 read the file: its label names are the mesh's, and every rank gets the same labels.
  {
    std::string joined;
    if (rank == 0)
      for (const auto& n : PhysicalLabelNames(serial)) joined += n + "\n";
    PetscCall(BroadcastString(comm, joined));
    mesh.labelNames.clear();
    for (const auto& n : SplitString(joined, '\n'))
      if (!n.empty()) mesh.labelNames.push_back(n);
    for (const auto& n : mesh.labelNames) PetscCall(DMCreateLabel(serial, n.c_str()));  // no-op where it exists
  }

  PetscFunctionReturn(0);
}

// 3. Physical names of a user file mapped onto breakout's labels, and every label completed.
PetscErrorCode MapAndCompleteLabels(MPI_Comm comm, const MeshOptions& o, const Mesh& mesh, DM serial) {
  PetscFunctionBeginUser;
  for (const auto& [canonical, name] : o.labelMap) {
    const bool has = std::find(mesh.labelNames.begin(), mesh.labelNames.end(), name) != mesh.labelNames.end();
    PetscCheck(has, comm, PETSC_ERR_USER_INPUT,
               "-mesh_label_%s %s: the mesh %s has no physical group '%s'. Its physical groups are: %s",
               canonical.c_str(), name.c_str(), mesh.source.c_str(), name.c_str(), JoinNames(mesh.labelNames).c_str());
    DMLabel label, copy;
    PetscCall(DMGetLabel(serial, name.c_str(), &label));
    PetscCall(DMLabelDuplicate(label, &copy));
    PetscCall(PetscObjectSetName((PetscObject)copy, canonical.c_str()));
    PetscCall(DMRemoveLabel(serial, canonical.c_str(), nullptr));
    PetscCall(DMAddLabel(serial, copy));
    PetscCall(DMLabelDestroy(&copy));
  }

  // Each label gets the closure of its points (the vertices of its edges, the edges and vertices
  // of its cells), so that boundary conditions and flux sums see every node of a curve.
  for (const auto& name : PhysicalLabelNames(serial)) {  // the same list on every rank now
    DMLabel label;
    PetscCall(DMGetLabel(serial, name.c_str(), &label));
    PetscCall(DMPlexLabelComplete(serial, label));
  }

  PetscFunctionReturn(0);
}

// 4-5. The natural (file) numbering on the serial mesh, then the distribution: the migration SF
// carries every point's serial number to its new place.
PetscErrorCode DistributeWithNaturalNumbering(MPI_Comm comm, DM serial, Mesh& mesh) {
  PetscFunctionBeginUser;
  PetscInt counts[3] = {0, 0, 0}, cS, cE, vS, vE, pS, pE;
  PetscCall(DMPlexGetHeightStratum(serial, 0, &cS, &cE));
  PetscCall(DMPlexGetDepthStratum(serial, 0, &vS, &vE));
  PetscCall(DMPlexGetChart(serial, &pS, &pE));
  counts[0] = cE - cS;
  counts[1] = vE - vS;
  counts[2] = vS;
  PetscCallMPI(MPI_Bcast(counts, 3, MPIU_INT, 0, comm));
  mesh.globalCells = counts[0];
  mesh.globalVertices = counts[1];
  PetscCheck(mesh.globalCells > 0, comm, PETSC_ERR_USER_INPUT, "the mesh %s has no triangles",
             mesh.source.c_str());

  // 5. Distribute; the migration SF carries every point's serial number to its new place.
  PetscPartitioner part;
  PetscSF migration = nullptr;
  DM dist = nullptr;
  PetscCall(DMPlexGetPartitioner(serial, &part));
  PetscCall(PetscPartitionerSetFromOptions(part));
  PetscCall(DMPlexDistribute(serial, 0, &migration, &dist));
  std::vector<PetscInt> serialId;
  if (dist) {
    std::vector<PetscInt> roots(pE - pS);
    std::iota(roots.begin(), roots.end(), pS);
    PetscInt lS, lE;
    PetscCall(DMPlexGetChart(dist, &lS, &lE));
    serialId.assign(lE - lS, -1);
    PetscCall(PetscSFBcastBegin(migration, MPIU_INT, roots.data(), serialId.data(), MPI_REPLACE));
    PetscCall(PetscSFBcastEnd(migration, MPIU_INT, roots.data(), serialId.data(), MPI_REPLACE));
    PetscCall(PetscSFDestroy(&migration));
    PetscCall(DMDestroy(&serial));
    mesh.dm = dist;
  } else {
    serialId.resize(pE - pS);
    std::iota(serialId.begin(), serialId.end(), pS);
    mesh.dm = serial;
  }
  PetscCall(DMPlexGetHeightStratum(mesh.dm, 0, &cS, &cE));
  PetscCall(DMPlexGetDepthStratum(mesh.dm, 0, &vS, &vE));
  mesh.naturalCell.resize(cE - cS);
  mesh.naturalVertex.resize(vE - vS);
  for (PetscInt c = cS; c < cE; ++c) mesh.naturalCell[c - cS] = serialId[c];
  for (PetscInt v = vS; v < vE; ++v) mesh.naturalVertex[v - vS] = serialId[v] - counts[2];
  PetscCall(DMViewFromOptions(mesh.dm, nullptr, "-dm_view"));

  PetscFunctionReturn(0);
}

}  // namespace

PetscErrorCode CreateMesh(MPI_Comm comm, const MeshOptions& o, const std::string& mshPath, Mesh& mesh) {
  PetscFunctionBeginUser;
  mesh.geometry.kind = o.kind;
  mesh.geometry.R_w = o.R_w;
  mesh.geometry.R_o = o.R_o;
  mesh.geometry.L = o.L;
  mesh.geometry.width = o.width;
  mesh.geometry.height = o.height;
  mesh.geometry.platenAngleDeg = o.platenAngleDeg;
  mesh.geometry.h = IsSolidSpecimen(o.kind) ? o.specimenSize() : 0.0;
  mesh.geometry.sector = Scene(o.kind).quarter ? 0.25 : 1.0;

  PetscCall(WriteMeshFile(comm, o, mshPath, mesh));
  DM serial = nullptr;
  PetscCall(PetscLogEventBegin(Events().meshLoad, 0, 0, 0, 0));
  PetscCall(ReadSerialPlex(comm, o, mesh, serial));
  PetscCall(MapAndCompleteLabels(comm, o, mesh, serial));
  PetscCall(DistributeWithNaturalNumbering(comm, serial, mesh));
  PetscCall(ComputeCellVertices(mesh));
  PetscCall(ComputeVertexCoordinates(mesh));
  PetscCall(ComputeStats(mesh));
  PetscCall(PetscLogEventEnd(Events().meshLoad, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

PetscErrorCode PrintMeshStats(const Mesh& mesh) {
  PetscFunctionBeginUser;
  const auto& s = mesh.stats;
  PetscCall(PetscPrintf(PetscObjectComm((PetscObject)mesh.dm),
                        "mesh: %s: %" PetscInt_FMT " cells, %" PetscInt_FMT " vertices, edge %.4g..%.4g m, "
                        "angles %.1f..%.1f deg, area %.6g m^2\n",
                        mesh.source.c_str(), s.cells, s.vertices, s.minEdge, s.maxEdge, s.minAngleDeg,
                        s.maxAngleDeg, s.area));
  PetscFunctionReturn(0);
}

}  // namespace breakout
