// Parametric scenes with the gmsh C++ API (built-in "geo" kernel, so entity tags are ours).
// Element size: a background field graded linearly in the distance from the centre, from
// h_well at the hole to h_outer at the outer boundary (report 3.5: 75 mm uniform; 5.2: 1.5 mm;
// 6.1: D x 0.025 at the hole to D x 20 at the edge). The solid specimens (rectangle, solid disc:
// no hole) take the uniform size -mesh_h. Uniform refinement is done by gmsh, which places new
// boundary nodes on the circles, so that refinement studies converge at full order.
#include <gmsh.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <exception>
#include <functional>
#include <sstream>

#include "breakout/mesh.hpp"

namespace breakout {

namespace {

void EnsureGmsh() {
  static bool initialized = false;
  if (!initialized) {
    gmsh::initialize(0, nullptr, false);
    initialized = true;
  }
  gmsh::option::setNumber("General.Terminal", 0);
  gmsh::option::setNumber("General.Verbosity", 2);  // errors and warnings only
  gmsh::logger::start();
}

// Collects gmsh's error lines since logger::start().
std::string GmshErrors() {
  std::vector<std::string> log;
  gmsh::logger::get(log);
  gmsh::logger::stop();
  std::string errors;
  for (const auto& line : log)
    if (line.rfind("Error", 0) == 0) errors += (errors.empty() ? "" : "; ") + line;
  return errors;
}

// Runs `job` (gmsh on a file of the user's, or a scene) in a child process: a damaged file that
// crashes the reader ends in a clear message instead of a signal in breakout (found by
// tests/fuzz). The child makes no MPI call (rank 0 only runs gmsh); it returns the job's error text
// through a pipe, leaves with _exit, and dies with its parent. fork() beside MPI is safe here as
// long as the MPI transport does not pin memory (InfiniBand's verbs do; this machine's shared
// memory and TCP transports do not).
// `what`: the input, for the message ("-mesh_file X" or "the scene 'disc'").
std::string Isolated(const std::string& what, const std::function<std::string()>& job) {
  int fd[2];
  if (pipe(fd) != 0) return job();
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid < 0) {
    close(fd[0]), close(fd[1]);
    return job();
  }
  if (pid == 0) {
    close(fd[0]);
    // The parent's handlers (MPI's, PETSc's) would print their own reports of a crash here.
    for (int sig : {SIGSEGV, SIGABRT, SIGBUS, SIGFPE, SIGILL, SIGTERM, SIGINT, SIGHUP, SIGUSR1, SIGUSR2, SIGPIPE})
      signal(sig, SIG_DFL);
    prctl(PR_SET_PDEATHSIG, SIGKILL);  // the child does not outlive a killed breakout
    if (getppid() == 1) _exit(1);
    // gmsh reports through its logger (the job's return value); what a crash prints (the C++
    // runtime's "terminate called ...") would only stand beside the parent's own message.
    if (FILE* null = std::fopen("/dev/null", "w")) dup2(fileno(null), 2), std::fclose(null);
    std::string error;
    try {
      error = job();
    } catch (...) {
      error = what + ": gmsh failed";
    }
    for (size_t done = 0; done < error.size();) {
      const ssize_t n = write(fd[1], error.data() + done, error.size() - done);
      if (n <= 0) break;
      done += static_cast<size_t>(n);
    }
    close(fd[1]);
    _exit(0);
  }
  close(fd[1]);
  std::string error;
  char buf[4096];
  for (ssize_t n; (n = read(fd[0], buf, sizeof buf)) != 0;) {
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) break;
    error.append(buf, static_cast<size_t>(n));
  }
  close(fd[0]);
  int status = 0;
  pid_t waited;
  while ((waited = waitpid(pid, &status, 0)) < 0 && errno == EINTR) {
  }
  if (waited != pid) return what + ": lost track of gmsh's process (" + std::strerror(errno) + ")";
  if (WIFSIGNALED(status))
    return what + ": gmsh stopped on signal " + std::to_string(WTERMSIG(status)) + " (" + strsignal(WTERMSIG(status)) +
           (what.rfind("-mesh_file", 0) == 0 ? "): the file is damaged or not a mesh gmsh can read"
                                             : "): check the scene's sizes (-mesh_*)");
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) return what + ": gmsh failed";
  return error;
}

void SetFileOptions(const MeshOptions& opts) {
  gmsh::option::setNumber("Mesh.MshFileVersion", opts.format == "msh22" ? 2.2 : 4.1);
  gmsh::option::setNumber("Mesh.Binary", opts.binary ? 1 : 0);
  gmsh::option::setNumber("Mesh.SaveAll", 0);  // only elements of physical groups
}

// Refine, raise the order, write. Shared by scenes and user .geo files.
void FinishAndWrite(const MeshOptions& opts, const std::string& mshPath) {
  for (int i = 0; i < opts.refine; ++i) gmsh::model::mesh::refine();
  if (opts.order > 1) gmsh::model::mesh::setOrder(opts.order);
  SetFileOptions(opts);
  gmsh::write(mshPath);
}

int AddPhysical(int dim, const std::vector<int>& tags, const std::string& name) {
  int tag = gmsh::model::addPhysicalGroup(dim, tags);
  gmsh::model::setPhysicalName(dim, tag, name);
  return tag;
}

}  // namespace

std::string GmshVersion() {
  EnsureGmsh();
  std::string v;
  gmsh::option::getString("General.Version", v);
  gmsh::logger::stop();
  return v;
}

namespace {

// The curves of a scene's boundary by their role (the physical groups), and its surface.
struct SceneCurves {
  std::vector<int> well, outer, left, right, top, bottom, sides, diameter;
  int surface = -1;
};

int AddPoint(double x, double y) { return gmsh::model::geo::addPoint(x, y, 0.0); }

// W x H centred at the origin: 'bottom'/'top' are the platens, 'left'/'right' the free sides.
void BuildRectangle(const MeshOptions& o, SceneCurves& s) {
  namespace geo = gmsh::model::geo;
  const double hx = 0.5 * o.width, hy = 0.5 * o.height;
  const int c0 = AddPoint(-hx, -hy), c1 = AddPoint(hx, -hy), c2 = AddPoint(hx, hy), c3 = AddPoint(-hx, hy);
  s.bottom = {geo::addLine(c0, c1)};
  s.right = {geo::addLine(c1, c2)};
  s.top = {geo::addLine(c2, c3)};
  s.left = {geo::addLine(c3, c0)};
  s.outer = {s.bottom[0], s.right[0], s.top[0], s.left[0]};
  s.surface = geo::addPlaneSurface({geo::addCurveLoop(s.outer)});
}

// Radius R_o; the loading arcs 'top' and 'bottom' span +-platen_angle about +y and -y, the rest is
// 'sides'. Counter-clockwise from angle 0, with points at 0, 90, 180 and 270 deg too (nodes on the
// axes, and every arc shorter than pi as gmsh needs).
void BuildSolidDisc(const MeshOptions& o, int centre, SceneCurves& s) {
  namespace geo = gmsh::model::geo;
  const double alpha = o.platenAngleDeg * M_PI / 180.0, R = o.R_o;
  const double angles[8] = {0.0, 0.5 * M_PI - alpha, 0.5 * M_PI, 0.5 * M_PI + alpha,
                            M_PI, 1.5 * M_PI - alpha, 1.5 * M_PI, 1.5 * M_PI + alpha};
  int q[8];
  for (int i = 0; i < 8; ++i) q[i] = AddPoint(R * std::cos(angles[i]), R * std::sin(angles[i]));
  for (int i = 0; i < 8; ++i) {
    const int arc = geo::addCircleArc(q[i], centre, q[(i + 1) % 8]);
    s.outer.push_back(arc);
    (i == 1 || i == 2 ? s.top : i == 5 || i == 6 ? s.bottom : s.sides).push_back(arc);
  }
  s.surface = geo::addPlaneSurface({geo::addCurveLoop(s.outer)});
  if (o.embedDiameter) s.diameter = {geo::addLine(q[6], centre), geo::addLine(centre, q[2])};
}

// A hole in a disc or a square (a = half the square's edge). Circles as four arcs (gmsh arcs must
// be shorter than pi); the first point at angle 0.
void BuildHoleScene(const MeshOptions& o, int centre, bool disc, double a, SceneCurves& s) {
  namespace geo = gmsh::model::geo;
  int w[4], q[4];
  for (int i = 0; i < 4; ++i) {
    const double t = 0.5 * M_PI * i;
    w[i] = AddPoint(o.R_w * std::cos(t), o.R_w * std::sin(t));
  }
  for (int i = 0; i < 4; ++i) s.well.push_back(geo::addCircleArc(w[i], centre, w[(i + 1) % 4]));
  if (disc) {
    for (int i = 0; i < 4; ++i) {
      const double t = 0.5 * M_PI * i;
      q[i] = AddPoint(o.R_o * std::cos(t), o.R_o * std::sin(t));
    }
    for (int i = 0; i < 4; ++i) s.outer.push_back(geo::addCircleArc(q[i], centre, q[(i + 1) % 4]));
    // Edges along x = 0 from the wall to the outer circle, both sides (a straight crack path).
    if (o.embedDiameter) s.diameter = {geo::addLine(w[1], q[1]), geo::addLine(w[3], q[3])};
  } else {
    int c0 = AddPoint(-a, -a), c1 = AddPoint(a, -a), c2 = AddPoint(a, a), c3 = AddPoint(-a, a);
    s.bottom = {geo::addLine(c0, c1)};
    s.right = {geo::addLine(c1, c2)};
    s.top = {geo::addLine(c2, c3)};
    s.left = {geo::addLine(c3, c0)};
    s.outer = {s.bottom[0], s.right[0], s.top[0], s.left[0]};
  }
  const int outerLoop = geo::addCurveLoop(s.outer), wellLoop = geo::addCurveLoop(s.well);
  s.surface = geo::addPlaneSurface({outerLoop, wellLoop});
}

// Quarter: x >= 0, y >= 0; symmetry lines are 'bottom' (y = 0) and 'left' (x = 0).
void BuildQuarterScene(const MeshOptions& o, int centre, bool disc, double a, SceneCurves& s) {
  namespace geo = gmsh::model::geo;
  const int w0 = AddPoint(o.R_w, 0), w1 = AddPoint(0, o.R_w);
  if (disc) {
    const int q0 = AddPoint(o.R_o, 0), q1 = AddPoint(0, o.R_o);
    s.bottom = {geo::addLine(w0, q0)};
    s.outer = {geo::addCircleArc(q0, centre, q1)};
    s.left = {geo::addLine(q1, w1)};
    s.well = {geo::addCircleArc(w1, centre, w0)};
    s.surface = geo::addPlaneSurface({geo::addCurveLoop({s.bottom[0], s.outer[0], s.left[0], s.well[0]})});
  } else {
    const int c0 = AddPoint(a, 0), c1 = AddPoint(a, a), c2 = AddPoint(0, a);
    s.bottom = {geo::addLine(w0, c0)};
    s.right = {geo::addLine(c0, c1)};
    s.top = {geo::addLine(c1, c2)};
    s.left = {geo::addLine(c2, w1)};
    s.well = {geo::addCircleArc(w1, centre, w0)};
    s.outer = {s.right[0], s.top[0]};
    s.surface = geo::addPlaneSurface({geo::addCurveLoop({s.bottom[0], s.right[0], s.top[0], s.left[0], s.well[0]})});
  }
}

void AddSceneGroups(const SceneCurves& s) {
  if (!s.diameter.empty()) gmsh::model::mesh::embed(1, s.diameter, 2, s.surface);
  if (!s.well.empty()) AddPhysical(1, s.well, "well");
  AddPhysical(1, s.outer, "outer");
  if (!s.left.empty()) AddPhysical(1, s.left, "left");
  if (!s.right.empty()) AddPhysical(1, s.right, "right");
  if (!s.top.empty()) AddPhysical(1, s.top, "top");
  if (!s.bottom.empty()) AddPhysical(1, s.bottom, "bottom");
  if (!s.sides.empty()) AddPhysical(1, s.sides, "sides");
  AddPhysical(2, {s.surface}, "rock");
}

// The element size as a background field: uniform for a solid specimen; else growing linearly
// with the distance from the hole, h_well out to r0 = max(R_w, h_radius), h_outer at the outer
// boundary (r = R_o for a disc, the edge midpoint a for a square), constant beyond.
void SetSceneSizes(const MeshOptions& o, bool disc, double a) {
  std::ostringstream f;
  f.precision(17);
  if (IsSolidSpecimen(o.kind)) {
    f << o.specimenSize();
  } else {
    const double r0 = std::max(o.R_w, o.h_radius);
    const double span = std::max((disc ? o.R_o : a) - r0, 1e-12 * o.R_w);
    f << o.h_well << "+" << (o.h_outer - o.h_well) << "*Max(0,Min(1,(Sqrt(x*x+y*y)-" << r0 << ")/" << span << "))";
  }
  const int field = gmsh::model::mesh::field::add("MathEval");
  gmsh::model::mesh::field::setString(field, "F", f.str());
  gmsh::model::mesh::field::setAsBackgroundMesh(field);
  gmsh::option::setNumber("Mesh.MeshSizeExtendFromBoundary", 0);
  gmsh::option::setNumber("Mesh.MeshSizeFromPoints", 0);
  gmsh::option::setNumber("Mesh.MeshSizeFromCurvature", 0);
  gmsh::option::setNumber("Mesh.Algorithm", 6);  // Frontal-Delaunay: well-shaped triangles
}

}  // namespace

std::string GmshBuildScene(const MeshOptions& o, const std::string& mshPath) {
  return Isolated(std::string("the scene '") + SceneKindName(o.kind) + "'", [&]() -> std::string {
  try {
    EnsureGmsh();
    gmsh::clear();
    gmsh::model::add("breakout_scene");
    const int centre = AddPoint(0, 0);
    const bool quarter = Scene(o.kind).quarter;
    const bool disc = Scene(o.kind).outer == SceneTraits::Outer::Circle;  // (the solid disc is built below)
    const double a = 0.5 * o.L;  // half edge of the square
    SceneCurves curves;
    if (o.kind == SceneKind::Rectangle) BuildRectangle(o, curves);
    else if (o.kind == SceneKind::SolidDisc) BuildSolidDisc(o, centre, curves);
    else if (!quarter) BuildHoleScene(o, centre, disc, a, curves);
    else BuildQuarterScene(o, centre, disc, a, curves);
    gmsh::model::geo::synchronize();
    AddSceneGroups(curves);
    SetSceneSizes(o, disc, a);
    gmsh::model::mesh::generate(2);
    FinishAndWrite(o, mshPath);
  } catch (const std::exception& e) {
    return std::string("gmsh failed: ") + e.what();
  } catch (...) {
    return "gmsh failed: " + GmshErrors();
  }
  return GmshErrors();
  });
}

std::string GmshMeshGeoFile(const MeshOptions& o, const std::string& geoPath, const std::string& mshPath) {
  return Isolated("-mesh_file " + geoPath, [&]() -> std::string {
  try {
    EnsureGmsh();
    gmsh::clear();
    // gmsh options outlive the model: undo what a scene set, so that the file's own sizes rule.
    gmsh::option::setNumber("Mesh.MeshSizeExtendFromBoundary", 1);
    gmsh::option::setNumber("Mesh.MeshSizeFromPoints", 1);
    gmsh::option::setNumber("Mesh.MeshSizeFromCurvature", 0);
    gmsh::option::setNumber("Mesh.Algorithm", 6);
    gmsh::open(geoPath);
    std::string errors = GmshErrors();
    if (!errors.empty()) return "cannot read " + geoPath + " (-mesh_file): " + errors;
    gmsh::logger::start();
    std::vector<std::pair<int, int>> surfaces;
    gmsh::model::getEntities(surfaces, 2);
    if (surfaces.empty()) return geoPath + " (-mesh_file) defines no surface to mesh";
    gmsh::model::mesh::generate(2);
    FinishAndWrite(o, mshPath);
    errors = GmshErrors();
    if (!errors.empty()) return "gmsh could not mesh " + geoPath + " (-mesh_file): " + errors;
  } catch (const std::exception& e) {
    return "gmsh failed on " + geoPath + " (-mesh_file): " + e.what();
  } catch (...) {
    return "gmsh failed on " + geoPath + " (-mesh_file): " + GmshErrors();
  }
  return "";
  });
}

std::string GmshCheckMshFile(const std::string& mshPath) {
  return Isolated("-mesh_file " + mshPath, [&]() -> std::string {
    try {
      EnsureGmsh();
      gmsh::clear();
      gmsh::open(mshPath);
      const std::string errors = GmshErrors();
      if (!errors.empty()) return "cannot read " + mshPath + " (-mesh_file): " + errors;
      std::vector<int> types;
      gmsh::model::mesh::getElementTypes(types, 2);
      if (types.empty()) return mshPath + " (-mesh_file) holds no triangles";
    } catch (const std::exception& e) {
      return "cannot read " + mshPath + " (-mesh_file): " + e.what();
    } catch (...) {
      return "cannot read " + mshPath + " (-mesh_file): " + GmshErrors();
    }
    return "";
  });
}

}  // namespace breakout
