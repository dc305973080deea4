// Geometry and mesh: parametric gmsh scenes (disc or square with a centred hole, and their
// quarters with symmetry lines; solid specimens with no hole for the laboratory calibration tests:
// a rectangle (UCS) and a disc (Brazilian)), user .geo/.msh files, the DMPlex built from them, its
// labels and its statistics.
#pragma once
#include <petscdmplex.h>

#include <array>
#include <string>
#include <vector>

namespace breakout {

// The order of the parametric kinds is the order of -mesh_geometry's choices (and of the table).
enum class SceneKind { Disc, Square, QuarterDisc, QuarterSquare, Rectangle, SolidDisc, File };

// The scenes, one row each (Scenes() in mesh.cpp): the name -mesh_geometry takes and what the rest
// of the code asks of a scene. A new parametric scene is a row there, its gmsh builder
// (GmshBuildScene, scene.cpp) and the checks of its own options.
struct SceneTraits {
  SceneKind kind;
  const char* name;  // -mesh_geometry's value ("file": -mesh_file)
  enum class Outer { Circle, Square, Rectangle, FromOptions } outer;  // the outer boundary (a file: -mesh_R_o)
  bool solid;    // a specimen with no hole: no 'well', no R_w (UCS rectangle, Brazilian disc)
  bool quarter;  // a quarter of the scene with symmetry lines (sector 0.25)
};
const std::vector<SceneTraits>& Scenes();  // in SceneKind's order
inline const SceneTraits& Scene(SceneKind k) { return Scenes()[static_cast<int>(k)]; }
inline const char* SceneKindName(SceneKind k) { return Scene(k).name; }
// Solid specimens have no hole: no 'well' label, no R_w (the rectangle and the solid disc).
inline bool IsSolidSpecimen(SceneKind k) { return Scene(k).solid; }

// The labels breakout knows. A scene creates them under these names; a user file may use other
// physical names, mapped with -mesh_label_<canonical> NAME.
inline const std::vector<std::string>& CanonicalLabels() {
  static const std::vector<std::string> names = {"well", "outer", "left", "right", "top", "bottom", "rock"};
  return names;
}

struct MeshOptions {
  SceneKind kind = SceneKind::Disc;
  std::string file;            // -mesh_file (.geo or .msh), kind == File
  double R_w = 0.5;            // hole radius [m]
  double R_o = 3.0;            // outer radius of the disc [m]
  double L = 8.0;              // edge length of the square [m]
  double width = 0.05;         // rectangle: W along x [m]
  double height = 0.1;         // rectangle: H along y [m] (a UCS specimen, H = 2W)
  double platenAngleDeg = 5.0; // solid disc: half-angle of the loading arcs about +y and -y [deg]
  bool embedDiameter = false;  // solid disc: element edges along the loaded diameter (x = 0)
  double h = 0.0;              // solid specimens: uniform element size [m]; 0: specimenHeight() / 40
  double h_well = 0.1;         // element size at the hole [m]
  double h_outer = 0.3;        // element size at the outer boundary [m]
  double h_radius = 0;         // h_well held out to this radius, graded beyond it [m] (0: R_w)
  int refine = 0;              // uniform refinements (gmsh splits; new boundary nodes on the curves)
  int order = 1;               // geometric order of the elements (2: curved, isoparametric)
  std::string format = "msh41";  // msh41 or msh22, the file written for PETSc to read
  bool binary = true;
  std::vector<std::pair<std::string, std::string>> labelMap;  // canonical -> name in the file

  // Solid specimens: the height along the loading axis y (H, or the diameter 2 R_o), and the
  // uniform element size (-mesh_h, or that height / 40 where -mesh_h is 0).
  double specimenHeight() const { return kind == SceneKind::SolidDisc ? 2 * R_o : height; }
  double specimenSize() const { return h > 0 ? h : specimenHeight() / 40; }
};

// Registers and reads the -mesh_ options. `defaultOrder` is the geometric order used when
// -mesh_order is not given (the Darcy degree, so that P2 gets curved boundaries).
PetscErrorCode MeshOptionsFromOptions(MPI_Comm comm, int defaultOrder, MeshOptions& opts);

// Describes where the hole and the outer boundary are: used by the profile sampler and the
// analytic references. For user files the values come from the -mesh_R_w/-mesh_R_o options.
// Solid specimens (hasHole() false) have no R_w: what needs the hole (the profile ray, the Thiem
// field, 'well') is refused on them (see the driver).
struct SceneGeometry {
  SceneKind kind = SceneKind::Disc;
  double R_w = 0.5, R_o = 3.0, L = 8.0;
  double width = 0.05, height = 0.1, platenAngleDeg = 5.0, h = 0.0;  // solid specimens (h: the size used)
  double sector = 1.0;  // fraction of the full circle the domain covers (0.25 for quarters)
  // Distance from the centre to the outer boundary along a ray at angle theta [rad].
  double outerDistance(double theta) const;
  // An annulus or a quarter of one: circles r = const between R_w and R_o lie inside the mesh
  // (the azimuthal profile average, the Thiem and thick-walled-cylinder references).
  bool circularOuter() const { return Scene(kind).outer == SceneTraits::Outer::Circle && !Scene(kind).solid; }
  bool hasHole() const { return !IsSolidSpecimen(kind); }
};

class Json;
// The geometry's keys of summary.json's "mesh" object: R_w_m, R_o_m, L_m, sector for the scenes
// with a hole and user files; width_m, height_m (rectangle) or R_o_m, platen_half_angle_deg
// (solid disc) and h_m for the solid specimens.
void SetGeometryJson(const SceneGeometry& g, Json& json);

struct MeshStats {
  PetscInt cells = 0, vertices = 0;
  double minEdge = 0, maxEdge = 0, minAngleDeg = 0, maxAngleDeg = 0, area = 0;
};

// A distributed, interpolated DMPlex with the bookkeeping breakout needs besides PETSc's.
struct Mesh {
  DM dm = nullptr;
  SceneGeometry geometry;
  std::string source;      // what the mesh came from (scene name or file)
  std::string mshPath;     // the .msh file PETSc read
  // Per local cell / vertex: its index in the mesh file's order ("natural" order). Output and the
  // HDF5 permeability input use this order, so files do not depend on the number of ranks.
  std::vector<PetscInt> naturalCell, naturalVertex;
  PetscInt globalCells = 0, globalVertices = 0;
  // Vertex coordinates (x, y) per local vertex (index v - vStart), also for curved meshes.
  std::vector<double> vertexXY;
  // The three vertices (index v - vStart) of each local cell, in closure order (the order of the
  // reference corners): built once, so that loops over cells need no DMPlex closure.
  std::vector<PetscInt> cellVertices;
  int geometryOrder = 1;   // 1: straight cells (coordinates at vertices), 2: curved
  MeshStats stats;
  std::vector<std::string> labelNames;  // physical names found in the file

  Mesh() = default;
  Mesh(const Mesh&) = delete;
  Mesh& operator=(const Mesh&) = delete;
  ~Mesh();
};

// Builds the geometry with gmsh (scene or user .geo) or takes a user .msh, writes the .msh to
// `mshPath` when gmsh made it, loads it into a DMPlex on `comm`, maps labels and distributes.
PetscErrorCode CreateMesh(MPI_Comm comm, const MeshOptions& opts, const std::string& mshPath, Mesh& mesh);

// Fails with a message that names the label, the file and how to map another physical name.
PetscErrorCode RequireLabel(const Mesh& mesh, const std::string& label, const std::string& neededFor);
bool HasLabel(const Mesh& mesh, const std::string& label);
// The smallest and largest distance from the origin of the vertices on `label`'s edges, over all
// ranks (rMin > rMax when the label has no edge).
PetscErrorCode LabelVertexRadii(const Mesh& mesh, const std::string& label, double& rMin, double& rMax);
// The values of a label over all ranks, sorted (a rank may hold none of its points); collective.
PetscErrorCode LabelValuesAllRanks(DM dm, const char* name, std::vector<PetscInt>& values);

PetscErrorCode PrintMeshStats(const Mesh& mesh);

// gmsh (rank 0 only): build a scene, or mesh a user .geo, and write the .msh. Returns a
// message instead of throwing, so that the caller can stop every rank cleanly.
std::string GmshBuildScene(const MeshOptions& opts, const std::string& mshPath);
std::string GmshMeshGeoFile(const MeshOptions& opts, const std::string& geoPath, const std::string& mshPath);
// Reads a user's .msh with gmsh (in a child process, so that a damaged file cannot crash breakout)
// before PETSc reads it: "" when it is a readable mesh with triangles, else what is wrong.
std::string GmshCheckMshFile(const std::string& mshPath);
std::string GmshVersion();

}  // namespace breakout
