// The breakout run (the "main job"): options -> gmsh scene -> DMPlex -> permeability -> Darcy
// -> derived quantities -> output. Each phase has a PETSc log stage, so -log_view shows where
// the time goes; the same wall times go to summary.json.
#include "app/driver.hpp"

#include <petscdmplex.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include <unistd.h>

#include "breakout/darcy.hpp"
#include "physics/coupling/flow_coupling.hpp"
#include "breakout/logging.hpp"
#include "app/mechanics.hpp"
#include "breakout/mesh.hpp"
#include "breakout/options_check.hpp"
#include "breakout/output.hpp"
#include "breakout/permeability.hpp"
#include "breakout/util.hpp"
#include "physics/analytic/thiem.hpp"

namespace breakout {

PetscErrorCode OutputOptionsFromOptions(MPI_Comm comm, const std::string& optionsFile, OutputOptions& o) {
  char name[256], dir[PETSC_MAX_PATH_LEN] = "", profile[PETSC_MAX_PATH_LEN] = "";
  PetscBool dirSet = PETSC_FALSE, profileSet = PETSC_FALSE;
  PetscInt points = o.profilePoints, average = o.profileAverage;
  PetscBool fields = o.fields ? PETSC_TRUE : PETSC_FALSE;
  PetscInt seriesEvery = o.seriesEvery;
  PetscFunctionBeginUser;
  const std::string defaultCase = optionsFile.empty() ? "default" : BaseName(optionsFile);
  std::snprintf(name, sizeof name, "%s", defaultCase.c_str());
  PetscOptionsBegin(comm, "output_", "Output", "breakout");
  PetscCall(PetscOptionsString("-case", "Case name (default: the options file's name)", "", name, name, sizeof name,
                               nullptr));
  PetscCall(PetscOptionsString("-dir", "Folder for everything the run writes (default output/<case>)", "", dir, dir,
                               sizeof dir, &dirSet));
  PetscCall(PetscOptionsString("-profile", "Radial profile CSV (file name inside -output_dir), columns r,p", "", profile,
                               profile, sizeof profile, &profileSet));
  PetscCall(PetscOptionsReal("-profile_angle", "Angle of the profile ray, degrees from the x axis", "",
                             o.profileAngleDeg, &o.profileAngleDeg, nullptr));
  PetscCall(PetscOptionsInt("-profile_points", "Number of points on the profile ray", "", points, &points, nullptr));
  PetscCall(PetscOptionsInt("-profile_average",
                            "Azimuthal average of the profile over this many rays spread over the domain's angle (0: "
                            "the single ray at -output_profile_angle; disc and quarter-disc scenes)",
                            "", average, &average, nullptr));
  PetscCall(PetscOptionsBool("-fields", "Write the fields (HDF5 + XDMF)", "", fields, &fields, nullptr));
  PetscCall(PetscOptionsInt("-series_every",
                            "FDEM: steps between snapshots of the time series (series.xmf/.h5 on the FDEM mesh, "
                            "series.csv), besides the first and the last state; 0: no series",
                            "", seriesEvery, &seriesEvery, nullptr));
  PetscOptionsEnd();
  o.caseName = name;
  o.dir = dirSet ? dir : "output/" + o.caseName;
  o.profile = profileSet ? profile : "";
  o.profilePoints = static_cast<int>(points);
  o.profileAverage = static_cast<int>(average);
  PetscCheck(o.profileAverage >= 0 && o.profileAverage != 1, comm, PETSC_ERR_USER_INPUT,
             "-output_profile_average must be 0 (one ray) or >= 2 rays, got %d", o.profileAverage);
  o.fields = fields;
  o.seriesEvery = static_cast<int>(seriesEvery);
  PetscCheck(o.seriesEvery >= 0, comm, PETSC_ERR_USER_INPUT, "-output_series_every must be >= 0, got %d", o.seriesEvery);
  PetscCheck(!o.dir.empty(), comm, PETSC_ERR_USER_INPUT, "-output_dir must not be empty");
  PetscCheck(o.profile.find('/') == std::string::npos, comm, PETSC_ERR_USER_INPUT,
             "-output_profile %s: give a file name; it is written inside -output_dir", o.profile.c_str());
  PetscCheck(o.profile.empty() || FileExtension(o.profile) == "csv", comm, PETSC_ERR_USER_INPUT,
             "-output_profile %s: the profile is a .csv file", o.profile.c_str());
  PetscCheck(o.profilePoints >= 2, comm, PETSC_ERR_USER_INPUT, "-output_profile_points must be >= 2, got %d",
             o.profilePoints);
  PetscFunctionReturn(0);
}

namespace {

// Every option group of a run, read in one pass (each group registers its options once, with
// PetscOptionsBegin and its prefix): -help prints them from here, and RunBreakout reads them here
// before anything is computed.
struct RunOptions {
  OutputOptions out;
  DarcyOptions darcy;
  MeshOptions mesh;
  PermeabilityOptions perm;
  MechanicsOptions mech;
  FdemOptions fdem;
  FdemCheckpoint checkpoint;
  coupling::CouplingOptions couple;
};

PetscErrorCode ReadRunOptions(MPI_Comm comm, const std::string& optionsFile, RunOptions& o) {
  PetscFunctionBeginUser;
  PetscCall(UnusedOptionsFromOptions(comm));
  PetscCall(OutputOptionsFromOptions(comm, optionsFile, o.out));
  PetscCall(DarcyOptionsFromOptions(comm, o.darcy));
  PetscCall(MeshOptionsFromOptions(comm, o.darcy.degree, o.mesh));
  PetscCall(PermeabilityOptionsFromOptions(comm, o.perm));
  PetscCall(MechanicsOptionsFromOptions(comm, nullptr, o.mech));
  PetscCall(FdemOptionsFromOptions(comm, o.mech, o.fdem));
  PetscCall(CheckpointOptionsFromOptions(comm, o.checkpoint));
  PetscCall(coupling::CouplingOptionsFromOptions(comm, o.couple));
  PetscFunctionReturn(0);
}

}  // namespace

PetscErrorCode PrintHelp(MPI_Comm comm) {
  PetscFunctionBeginUser;
  RunOptions all;
  PetscCall(ReadRunOptions(comm, "", all));
  PetscCall(PetscPrintf(comm,
                        "\nThe Darcy linear solver takes PETSc's options with the prefix darcy_, e.g.\n"
                        "  -darcy_ksp_type cg -darcy_pc_type gamg    (default: -darcy_ksp_type preonly -darcy_pc_type lu,\n"
                        "  -darcy_pc_type hypre                        MUMPS), -darcy_ksp_monitor, -darcy_ksp_rtol 1e-10\n"
                        "The static FE mechanics (-mech fe) takes them with the prefix mech_ (-mech_ksp_type ...).\n"
                        "See docs/options.md.\n"));
  PetscFunctionReturn(0);
}

namespace {

// `replace`: options whose value points at a copy of an input file inside the output folder.
std::string OptionsYaml(const std::vector<std::pair<std::string, std::string>>& options,
                        const std::vector<std::pair<std::string, std::string>>& replace) {
  std::string y = "# Every option in force in this run: breakout -options_file <this file> reproduces it\n"
                  "# (input files point at their copies in this folder).\n";
  for (auto [name, value] : options) {
    if (name == "options_file") continue;
    for (const auto& [key, copy] : replace)
      if (key == name) value = copy;
    y += name + ":" + (value.empty() ? "" : " " + value) + "\n";
  }
  return y;
}

std::string AbsolutePath(const std::string& path) {
  if (!path.empty() && path[0] == '/') return path;
  char cwd[PETSC_MAX_PATH_LEN];
  return std::string(getcwd(cwd, sizeof cwd) ? cwd : ".") + "/" + path;
}

bool CopyFile(const std::string& from, const std::string& to) {
  std::ifstream in(from, std::ios::binary);
  std::ofstream out(to, std::ios::binary);
  out << in.rdbuf();
  return in.good() && out.good();
}

PetscErrorCode EventTime(PetscLogStage stage, const char* event, double& seconds) {
  PetscLogEvent id;
  PetscEventPerfInfo info;
  PetscFunctionBeginUser;
  seconds = 0;
  PetscCall(PetscLogEventGetId(event, &id));
  PetscCall(PetscLogEventGetPerfInfo(stage, id, &info));
  seconds = info.time;
  PetscFunctionReturn(0);
}

// Hoop stress at the hole wall where the ray at `angle` meets it, from the stretch of the wall
// edge there (the boundary strain converges with the displacement, at order 2, where the
// element-constant stress is an O(h) sample inside the wall element). Plane strain with the known
// radial stress s_rr = -P_i on the wall:  s_tt = 4G(lambda+G)/(lambda+2G) e_tt - lambda P_i/(lambda+2G).
// Returns NaN on ranks without the wall edge; the caller reduces with MPI_MAX over non-NaN.
double WallHoopStress(const Mesh& mesh, const std::vector<double>& u, const analytic::Elastic& m, double wellEffective,
                      double angle) {
  DMLabel label;
  PetscInt eStart, eEnd, vStart, vEnd;
  if (DMGetLabel(mesh.dm, "well", &label) || !label) return NAN;
  DMPlexGetHeightStratum(mesh.dm, 1, &eStart, &eEnd);
  DMPlexGetDepthStratum(mesh.dm, 0, &vStart, &vEnd);
  const double dx = std::cos(angle), dy = std::sin(angle);
  // The three wall edges nearest the ray, stretched together: the tangential displacement noise of
  // single edges partly telescopes (one edge measured 0.3-1.1 % scatter at h = R_w/27), at an
  // angular averaging of about 1.5 edges either side.
  std::vector<std::array<double, 3>> edges;  // -cosine to the ray, L0, L
  const double* X = mesh.vertexXY.data();
  for (PetscInt e = eStart; e < eEnd; ++e) {
    PetscInt value, ns;
    DMLabelGetValue(label, e, &value);
    DMPlexGetSupportSize(mesh.dm, e, &ns);
    if (value < 0 || ns != 1) continue;
    const PetscInt* cone;
    DMPlexGetCone(mesh.dm, e, &cone);
    const PetscInt a = cone[0] - vStart, b = cone[1] - vStart;
    const double mx = 0.5 * (X[2 * a] + X[2 * b]), my = 0.5 * (X[2 * a + 1] + X[2 * b + 1]);
    const double L0 = std::hypot(X[2 * b] - X[2 * a], X[2 * b + 1] - X[2 * a + 1]);
    const double L = std::hypot(X[2 * b] + u[2 * b] - X[2 * a] - u[2 * a], X[2 * b + 1] + u[2 * b + 1] - X[2 * a + 1] - u[2 * a + 1]);
    edges.push_back({-(mx * dx + my * dy) / std::hypot(mx, my), L0, L});
  }
  std::sort(edges.begin(), edges.end());
  if (edges.empty() || -edges[0][0] < 0.99) return NAN;
  double L0 = 0, L = 0;
  // On a symmetry line of a quarter the neighbours lie on one side only: take the nearest edge.
  const bool onSymmetryLine = mesh.geometry.sector < 1 && std::fabs(std::sin(2 * angle)) < 1e-9;
  for (size_t i = 0; i < std::min<size_t>(onSymmetryLine ? 1 : 3, edges.size()); ++i) L0 += edges[i][1], L += edges[i][2];
  const double ett = (L - L0) / L0, G = m.G(), lam = m.lambda();
  return 4 * G * (lam + G) / (lam + 2 * G) * ett - lam * wellEffective / (lam + 2 * G);
}

// Solid specimens (-mesh_geometry rectangle, solid_disc) have no hole: no 'well' for -darcy_P_w,
// no R_w for the Thiem field or the profile ray. With p = P_o on the whole boundary and no well,
// Darcy's solution is the uniform P_o: the run takes it as it is (no Darcy solve; -couple_flow
// thiem gives that field when P_w = P_o) and refuses what needs the hole.
PetscErrorCode CheckSolidSpecimen(MPI_Comm comm, const MeshOptions& mesh, const DarcyOptions& darcy,
                                  const MechanicsOptions& mech, const OutputOptions& out) {
  PetscFunctionBeginUser;
  if (!IsSolidSpecimen(mesh.kind)) PetscFunctionReturn(0);
  const char* g = SceneKindName(mesh.kind);
  const char* outers[] = {"pressure", "kirsch_exact", "far_field"};
  PetscCheck(darcy.P_w == darcy.P_o, comm, PETSC_ERR_USER_INPUT,
             "-mesh_geometry %s is a solid specimen with no well: its pore pressure is uniform, so -darcy_P_w (%g) must "
             "equal -darcy_P_o (%g); give -darcy_P_o 0 for a dry specimen",
             g, darcy.P_w, darcy.P_o);
  PetscCheck(darcy.fluxLabel.empty(), comm, PETSC_ERR_USER_INPUT,
             "-darcy_flux_label %s: -mesh_geometry %s is a solid specimen with no well, there is no Darcy solve on it "
             "(its pore pressure is the uniform -darcy_P_o)",
             darcy.fluxLabel.c_str(), g);
  PetscCheck(mech.kind == MechKind::None || mech.flow == coupling::PoreFlow::Thiem, comm, PETSC_ERR_USER_INPUT,
             "-couple_flow %s: -mesh_geometry %s is a solid specimen with no well, there is no Darcy solve on it; "
             "use -couple_flow thiem with -darcy_P_w = -darcy_P_o (a uniform pore pressure)",
             coupling::PoreFlowName(mech.flow), g);
  PetscCheck(out.profile.empty(), comm, PETSC_ERR_USER_INPUT,
             "-output_profile %s: the profile ray runs from the hole wall (-mesh_R_w) outwards; -mesh_geometry %s is a "
             "solid specimen with no hole",
             out.profile.c_str(), g);
  PetscCheck(mech.kind == MechKind::None || mech.problem.wellPressure == 0, comm, PETSC_ERR_USER_INPUT,
             "-load_well_pressure %g: -mesh_geometry %s is a solid specimen with no well", mech.problem.wellPressure, g);
  PetscCheck(mech.kind == MechKind::None || mech.problem.outerLoad == ElasticityProblem::OuterLoad::Pressure, comm,
             PETSC_ERR_USER_INPUT,
             "-load_outer %s: the Kirsch traction and reference are for a hole; -mesh_geometry %s is a solid specimen "
             "with none (use -load_outer pressure)",
             outers[static_cast<int>(mech.problem.outerLoad)], g);
  PetscFunctionReturn(0);
}

// The analytic Thiem field p(r) = P_w + (P_o - P_w) ln(r/R_w)/ln(R_o/R_w) solves Darcy's problem
// only on an annulus centred at the origin whose 'well' and 'outer' are the circles r = R_w and
// r = R_o of -mesh_R_w and -mesh_R_o. Checked on the mesh's own boundary vertices: every one within
// 1e-3 of its radius (the field's boundary values are then within about 1e-3 (P_o - P_w)/ln(R_o/R_w)).
PetscErrorCode CheckThiemApplies(const Mesh& mesh, bool stated) {
  MPI_Comm comm = PetscObjectComm((PetscObject)mesh.dm);
  PetscFunctionBeginUser;
  const double tolerance = 1e-3;
  const struct {
    const char* label;
    double R;
    const char* option;
  } walls[] = {{"well", mesh.geometry.R_w, "-mesh_R_w"}, {"outer", mesh.geometry.R_o, "-mesh_R_o"}};
  for (const auto& w : walls) {
    double range[2];
    PetscCall(LabelVertexRadii(mesh, w.label, range[0], range[1]));
    const bool fits = range[0] <= range[1] && std::fabs(range[0] - w.R) <= tolerance * w.R &&
                      std::fabs(range[1] - w.R) <= tolerance * w.R;
    PetscCheck(fits, comm, PETSC_ERR_USER_INPUT,
               "-couple_flow thiem%s: the analytic Thiem field needs a concentric annulus centred at the origin, "
               "'%s' the circle r = %s %g m, but the vertices of this mesh's '%s' lie at r = %g..%g m; use "
               "-couple_flow darcy_once (the Darcy solve on this mesh)",
               stated ? "" : " (the default)", w.label, w.option, w.R, w.label, range[0], range[1]);
  }
  PetscFunctionReturn(0);
}

}  // namespace

PetscErrorCode RunBreakout(MPI_Comm comm, const std::string& optionsFile) {
  PetscMPIInt rank, size;
  PetscLogStage stageMesh, stageSetup, stageSolve, stageMech, stageOutput;
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscCallMPI(MPI_Comm_size(comm, &size));
  const double tStart = WallTime();
  StageClock clock;
  PetscCall(PetscLogStageRegister("breakout: mesh", &stageMesh));
  PetscCall(PetscLogStageRegister("breakout: setup", &stageSetup));
  PetscCall(PetscLogStageRegister("breakout: solve", &stageSolve));
  PetscCall(PetscLogStageRegister("breakout: mechanics", &stageMech));
  PetscCall(PetscLogStageRegister("breakout: output", &stageOutput));

  // Options, all read and checked before anything is computed or written; an option that no
  // reader asked for stops the run here (the PETSc objects' own options once they have read them).
  OptionsCapture capture;
  RunOptions all;
  PetscCall(ReadRunOptions(comm, optionsFile, all));
  OutputOptions& out = all.out;
  DarcyOptions& darcyOpts = all.darcy;
  MeshOptions& meshOpts = all.mesh;
  PermeabilityOptions& permOpts = all.perm;
  MechanicsOptions& mechOpts = all.mech;
  FdemOptions& fdemOpts = all.fdem;
  FdemCheckpoint& checkpoint = all.checkpoint;
  coupling::CouplingOptions& coupleOpts = all.couple;
  // A uniform pore pressure (P_w = P_o and no inflow: dry rock, a solid specimen) is the Darcy
  // solution itself: the default takes it as the (uniform) analytic field, with no solve.
  const bool uniformPressure = darcyOpts.P_w == darcyOpts.P_o && darcyOpts.fluxLabel.empty();
  if (!mechOpts.flowGiven && uniformPressure) mechOpts.flow = coupling::PoreFlow::Thiem;
  coupleOpts.flow = mechOpts.flow;
  PetscCall(capture.finish());
  const bool mech = mechOpts.kind != MechKind::None;
  PetscCall(CheckSolidSpecimen(comm, meshOpts, darcyOpts, mechOpts, out));
  PetscCheck(!coupleOpts.twoWay() || mechOpts.kind == MechKind::Fdem, comm, PETSC_ERR_USER_INPUT,
             "-couple_flow %s is the two-way coupling of an FDEM run: it needs -mech fdem (-mech %s has no fracture or "
             "cavity for the flow to follow; use -couple_flow darcy_once)",
             coupling::PoreFlowName(mechOpts.flow), mechOpts.kind == MechKind::Fe ? "fe" : "none");
  PetscCheck(!coupleOpts.twoWay() || darcyOpts.degree == 1, comm, PETSC_ERR_USER_INPUT,
             "-couple_flow %s needs -darcy_degree 1 (the seepage force and the cavity use the P1 vertex pressures), got %d",
             coupling::PoreFlowName(mechOpts.flow), darcyOpts.degree);
  PetscCheck(!coupleOpts.twoWay() || !coupleOpts.cavity || darcyOpts.fluxLabel != "well", comm, PETSC_ERR_USER_INPUT,
             "-couple_flow %s with -couple_cavity: the cavity joins the well's p = P_w boundary, but -darcy_flux_label "
             "well makes 'well' an inflow boundary; give -couple_cavity false or another flux label",
             coupling::PoreFlowName(mechOpts.flow));
  {  // Checkpoint and restart: the FDEM state on one rank, Thiem or one Darcy solve (issue 17).
    const char* what = checkpoint.restartDir.empty() ? (checkpoint.every > 0 ? "-checkpoint_every" : "-checkpoint_wall")
                                                     : "-restart";
    const bool asked = checkpoint.wanted() || !checkpoint.restartDir.empty();
    PetscCheck(!asked || mechOpts.kind == MechKind::Fdem, comm, PETSC_ERR_USER_INPUT,
               "%s: checkpoints are of FDEM runs (-mech fdem); this run has no time stepping to continue", what);
    PetscCheck(!asked || size == 1, comm, PETSC_ERR_USER_INPUT, "%s: the FDEM runs on one rank in this version (%d given)",
               what, size);
    PetscCheck(!asked || !coupleOpts.twoWay(), comm, PETSC_ERR_USER_INPUT,
               "%s: the two-way flow coupling (-couple_flow %s) keeps a Darcy state that checkpoints do not hold yet",
               what, coupling::PoreFlowName(mechOpts.flow));
  }
  PetscCheck(!coupleOpts.twoWay() || size == 1, comm, PETSC_ERR_USER_INPUT,
             "-couple_flow %s: the FDEM runs on one rank in this version (%d ranks given)", coupling::PoreFlowName(mechOpts.flow), size);
  const bool darcyMechanics = mechOpts.flow != coupling::PoreFlow::Thiem;
  const bool runDarcy = (!mech || darcyMechanics) && !IsSolidSpecimen(meshOpts.kind);
  // The PETSc objects this run will create read their options later; an option under another
  // object's prefix (-mech_ksp_rtol in an FDEM run) has no reader and stops the run now.
  std::vector<PendingOptions> pending = {{"dm_"}, {"petscpartitioner_"}};
  const bool staticFe = mechOpts.kind == MechKind::Fe ||
                        (mechOpts.kind == MechKind::Fdem && fdemOpts.initialState == FdemOptions::InitialState::StaticFe);
  for (const char* solver : {"snes_", "ksp_", "pc_", "mat_"}) {
    if (runDarcy) pending.push_back({std::string("darcy_") + solver});
    if (staticFe) pending.push_back({std::string("mech_") + solver});
  }
  if (mechOpts.kind == MechKind::Fdem) pending.push_back({"fdem_ts_"});
  PetscCall(CheckOptionsConsumed(comm, pending, "after breakout's options were read"));
  PetscCall(PetscPrintf(comm, "breakout %s: case '%s' on %d rank%s, output to %s\n", BREAKOUT_VERSION,
                        out.caseName.c_str(), size, size > 1 ? "s" : "", out.dir.c_str()));

  if (mechOpts.kind == MechKind::Fdem) {  // the options a checkpoint records, as given
    std::vector<std::pair<std::string, std::string>> inForce;
    PetscCall(OptionsInForce(inForce));
    checkpoint.options = CheckpointedOptions(inForce);
  }
  if (!checkpoint.restartDir.empty()) PetscCall(ReadCheckpointFile(comm, checkpoint));  // before any work
  OutputStage stage;
  PetscCall(stage.open(comm, out.dir));

  // Mesh.
  double t0 = WallTime();
  PetscCall(PetscLogStagePush(stageMesh));
  Mesh mesh;
  PetscCall(CreateMesh(comm, meshOpts, stage.path("mesh.msh"), mesh));
  PetscCheck(out.profileAverage == 0 || mesh.geometry.circularOuter(), comm, PETSC_ERR_USER_INPUT,
             "-output_profile_average %d: the azimuthal average needs a disc or quarter-disc scene (circles of constant r "
             "inside the mesh); use -output_profile_angle on this one",
             out.profileAverage);
  PetscCall(PrintMeshStats(mesh));
  if (mech && mechOpts.flow == coupling::PoreFlow::Thiem && !uniformPressure) PetscCall(CheckThiemApplies(mesh, mechOpts.flowGiven));
  // The pore pressure decides whether 'well' and 'outer' carry loads (ElasticityProblem::labels).
  mechOpts.problem.flow.P_o = darcyOpts.P_o, mechOpts.problem.flow.P_w = darcyOpts.P_w;
  if (mech) PetscCall(MechanicsOptionsFromOptions(comm, &mesh, mechOpts));  // the load labels exist
  PetscCall(PetscLogStagePop());
  clock.add("mesh", WallTime() - t0);
  pending.erase(pending.begin(), pending.begin() + 2);  // dm_, petscpartitioner_: read with the mesh
  PetscCall(CheckOptionsConsumed(comm, pending, "after the mesh was read"));

  // Permeability and the Darcy problem.
  t0 = WallTime();
  PetscCall(PetscLogStagePush(stageSetup));
  PermeabilityField k;
  PetscCall(BuildPermeability(mesh, permOpts, k));
  double kRange[2] = {PETSC_MAX_REAL, 0}, gRange[2];
  for (double v : k.scalar) kRange[0] = std::min(kRange[0], v), kRange[1] = std::max(kRange[1], v);
  kRange[1] = -kRange[1];
  PetscCallMPI(MPI_Allreduce(kRange, gRange, 2, MPI_DOUBLE, MPI_MIN, comm));
  gRange[1] = -gRange[1];
  PetscCall(PetscPrintf(comm, "permeability: %s, k %.4g..%.4g m^2%s\n", k.description.c_str(), gRange[0], gRange[1],
                        k.anisotropic ? " (anisotropic)" : ""));
  DarcySolver darcy;
  if (runDarcy) PetscCall(darcy.setup(mesh, darcyOpts, k));
  PetscCall(PetscLogStagePop());
  clock.add("setup", WallTime() - t0);

  t0 = WallTime();
  PetscCall(PetscLogStagePush(stageSolve));
  if (runDarcy) PetscCall(darcy.solve());
  PetscCall(PetscLogStagePop());
  clock.add("solve", WallTime() - t0);
  if (runDarcy) {  // the Darcy solver has read all its options (some only when it solves)
    pending.erase(std::remove_if(pending.begin(), pending.end(),
                                 [](const PendingOptions& p) { return p.prefix.rfind("darcy_", 0) == 0; }),
                  pending.end());
    PetscCall(CheckOptionsConsumed(comm, pending, "after the Darcy solve"));
  }
  double assembly = 0, residual = 0, linear = 0;
  PetscCall(EventTime(stageSolve, "SNESJacobianEval", assembly));
  PetscCall(EventTime(stageSolve, "SNESFunctionEval", residual));
  PetscCall(EventTime(stageSolve, "KSPSolve", linear));
  const auto& info = darcy.info();
  if (runDarcy)
  PetscCall(PetscPrintf(comm, "darcy: P%d, %" PetscInt_FMT " unknowns, %s/%s%s%s: %" PetscInt_FMT
                        " iterations (%s); assembly %.3g s, linear solve %.3g s\n",
                        darcyOpts.degree, darcy.globalDofs(), info.kspType.c_str(), info.pcType.c_str(),
                        info.factorPackage.empty() ? "" : " ", info.factorPackage.c_str(), info.iterations,
                        KSPConvergedReasons[info.reason], assembly + residual, linear));

  // Derived quantities.
  t0 = WallTime();
  PetscCall(PetscLogStagePush(stageOutput));
  DarcyFluxes flux;
  std::vector<double> pv, vel;
  // The analytic Thiem field of the scene (the mechanics' pore pressure under -couple_flow thiem).
  analytic::Thiem thiem{mesh.geometry.R_w, mesh.geometry.R_o, darcyOpts.P_w, darcyOpts.P_o, permOpts.k, darcyOpts.mu};
  if (runDarcy) {
    PetscCall(darcy.computeFluxes(flux));
    PetscCall(darcy.vertexPressure(pv));
    PetscCall(darcy.cellVelocity(vel));
  } else {
    pv.resize(mesh.vertexXY.size() / 2);
    for (size_t v = 0; v < pv.size(); ++v) pv[v] = thiem.pressure(std::hypot(mesh.vertexXY[2 * v], mesh.vertexXY[2 * v + 1]));
  }
  double pr[2] = {PETSC_MAX_REAL, PETSC_MAX_REAL}, gpr[2];
  for (double v : pv) pr[0] = std::min(pr[0], v), pr[1] = std::min(pr[1], -v);
  PetscCallMPI(MPI_Allreduce(pr, gpr, 2, MPI_DOUBLE, MPI_MIN, comm));
  const double pMin = gpr[0], pMax = -gpr[1];
  if (runDarcy)
  PetscCall(PetscPrintf(comm, "flow: into the well %.6g m^2/s per unit thickness, in through 'outer' %.6g; "
                        "mass balance %.3g; p %.6g..%.6g Pa\n",
                        flux.intoWell, flux.inOuter, flux.massBalance, pMin, pMax));

  // Thiem reference: homogeneous isotropic k on a disc (or quarter disc), Dirichlet on both walls.
  const bool thiemScene = runDarcy && mesh.geometry.circularOuter() && permOpts.kind == PermeabilityKind::Constant &&
                          permOpts.inclusionK.empty() && !k.anisotropic && darcyOpts.fluxLabel.empty();
  Json thiemJson;
  if (thiemScene) {
    double relL2, normExact;
    PetscCall(darcy.l2Error(analytic::Thiem::Pressure, &thiem, relL2, normExact));
    const double qExact = thiem.flowRate() * mesh.geometry.sector;
    const double qError = std::fabs(flux.intoWell - qExact) / std::fabs(qExact);
    double maxNodal = 0, gMaxNodal;
    PetscInt vStart, vEnd;
    PetscCall(DMPlexGetDepthStratum(mesh.dm, 0, &vStart, &vEnd));
    for (PetscInt v = 0; v < vEnd - vStart; ++v)
      maxNodal = std::max(maxNodal, std::fabs(pv[v] - thiem.pressure(std::hypot(mesh.vertexXY[2 * v], mesh.vertexXY[2 * v + 1]))));
    PetscCallMPI(MPI_Allreduce(&maxNodal, &gMaxNodal, 1, MPI_DOUBLE, MPI_MAX, comm));
    const double dp = std::fabs(darcyOpts.P_o - darcyOpts.P_w);
    PetscCall(PetscPrintf(comm, "thiem: relative L2 error of p %.3e, max nodal error %.3e of (P_o - P_w); "
                          "flow rate %.6g vs %.6g (relative error %.2e)\n",
                          relL2, gMaxNodal / dp, flux.intoWell, qExact, qError));
    thiemJson.set("l2_relative_error", relL2)
        .set("max_nodal_error_relative", gMaxNodal / dp)
        .set("flow_rate_analytic_m2_per_s", qExact)
        .set("flow_rate_relative_error", qError)
        .set("R_w_m", thiem.R_w)
        .set("R_o_m", thiem.R_o);
  }

  PetscCall(PetscLogStagePop());
  clock.add("output", WallTime() - t0);

  // Mechanics: static FE or explicit FDEM, with the Thiem or the Darcy pore pressure.
  MechanicsResult mechResult;
  std::vector<std::string> seriesFiles;
  double wallHoop = NAN, wallHoopExact = NAN;
  if (mech) {
    t0 = WallTime();
    PetscCall(PetscLogStagePush(stageMech));
    ElasticityProblem& problem = mechOpts.problem;
    problem.flow = thiem;
    if (darcyMechanics) problem.vertexPressure = pv;
    PetscCall(PetscPrintf(comm, "mechanics: %s, traction convention %s%s, pore pressure %s\n",
                          mechOpts.kind == MechKind::Fe ? "static FE" : "explicit FDEM",
                          problem.convention == analytic::TractionConvention::Total ? "total" : "effective",
                          mechOpts.conventionGiven ? "" : " (default; state -load_convention in the case file)",
                          mechOpts.flow == coupling::PoreFlow::Thiem ? (darcyOpts.P_o == 0 && darcyOpts.P_w == 0 ? "none (dry)" : "analytic Thiem")
                                                   : coupleOpts.twoWay() ? (coupleOpts.tight() ? "Darcy (two-way, re-solved after every step that changed it)"
                                                                           : "Darcy (two-way, staggered)")
                                                   : "Darcy (one solve)"));
    if (mechOpts.kind == MechKind::Fe) PetscCall(RunStaticFe(mesh, mechOpts, mechResult));
    else {
      FdemSeries series;
      series.every = out.seriesEvery;
      series.checkpoint = std::move(checkpoint);
      series.checkpoint.path = stage.path("checkpoint.bin");
      if (out.seriesEvery > 0) {
        series.h5Path = stage.path("series.h5");
        series.xmfPath = stage.path("series.xmf");
        series.h5NameInXmf = "series.h5";
      }
      coupling::FlowCoupling flow;
      if (coupleOpts.twoWay()) PetscCall(flow.setup(mesh, darcy, k, coupleOpts));
      PetscCall(RunFdem(mesh, mechOpts, fdemOpts, mechResult, &series, coupleOpts.twoWay() ? &flow : nullptr));
      if (coupleOpts.twoWay()) {  // the output shows the flow at the end, not the first solve's
        PetscCall(darcy.vertexPressure(pv));
        PetscCall(darcy.cellVelocity(vel));
        k.tensor = darcy.permeabilityTensor();
        k.scalar = flow.cellPermeability();
        k.anisotropic = true;
        PetscCall(darcy.computeFluxes(flux));
      }
      if (!series.platensCsv.empty()) {
        PetscCall(WriteTextFileAtomic(stage.path("platens.csv"), series.platensCsv));
        seriesFiles.push_back("platens.csv");
      }
      if (series.checkpoint.written) seriesFiles.push_back("checkpoint.bin");
      checkpoint.restartFile = series.checkpoint.restartFile;  // for the clean-up after the commit
      checkpoint.restartFromStaging = series.checkpoint.restartFromStaging;
      if (!series.solidsCsv.empty()) {
        PetscCall(WriteTextFileAtomic(stage.path("solids.csv"), series.solidsCsv));
        seriesFiles.push_back("solids.csv");
      }
      if (out.seriesEvery > 0) {
        PetscCall(PetscPrintf(comm, "fdem: time series of %d snapshots in series.xmf (FDEM mesh), energies in series.csv\n",
                              series.writer.snapshots()));
        PetscCall(WriteTextFileAtomic(stage.path("series.csv"), series.csv));
        for (const char* f : {"series.xmf", "series.h5", "series.csv"}) seriesFiles.push_back(f);
      }
    }
    if (!mechResult.reference.empty())
      PetscCall(PetscPrintf(comm, "mechanics: against the %s solution, relative L2 error of u %.4e, of the hoop "
                            "effective stress %.4e\n",
                            mechResult.reference.c_str(), mechResult.uError, mechResult.hoopError));
    // Hoop stress at the wall on the profile ray, against the reference there.
    const bool total = problem.convention == analytic::TractionConvention::Total;
    const double wellEff = problem.wellPressure - (total ? problem.alpha * problem.flow.P_w : 0.0);
    const double angle = out.profileAngleDeg * M_PI / 180.0;
    double local = WallHoopStress(mesh, mechResult.vertexDisplacement, problem.material, wellEff, angle), wall;
    if (std::isnan(local)) local = -PETSC_MAX_REAL;
    PetscCallMPI(MPI_Allreduce(&local, &wall, 1, MPI_DOUBLE, MPI_MAX, comm));
    if (wall > -PETSC_MAX_REAL) {
      double want = NAN;
      if (mechResult.reference == "kirsch") {
        analytic::Kirsch kk;
        kk.m = problem.material, kk.a = problem.flow.R_w, kk.S_x = problem.S_x, kk.S_y = problem.S_y, kk.P_i = wellEff;
        want = kk.stress(kk.a, angle).tt;
      } else if (mechResult.reference == "poro_cylinder") {
        analytic::PoroCylinder pc;
        pc.m = problem.material, pc.flow = problem.flow, pc.alpha = problem.alpha, pc.P_mw = problem.wellPressure;
        pc.S_c = problem.confinement, pc.convention = problem.convention;
        want = pc.effectiveStress(pc.flow.R_w).tt;
      }
      wallHoop = wall, wallHoopExact = want;
      PetscCall(PetscPrintf(comm, "mechanics: effective hoop stress at the wall (angle %g deg) %.5g Pa%s", out.profileAngleDeg,
                            wall, std::isnan(want) ? "\n" : ""));
      if (!std::isnan(want))
        PetscCall(PetscPrintf(comm, ", %s %.5g Pa: relative error %.3e\n", mechResult.reference.c_str(), want,
                              std::fabs(wall - want) / std::fabs(want)));
    }
    PetscCall(PetscLogStagePop());
    clock.add("mechanics", WallTime() - t0);
  }
  PetscCall(CheckOptionsConsumed(comm, {}, "after the run"));
  t0 = WallTime();
  PetscCall(PetscLogStagePush(stageOutput));

  // Output files (into the staging folder).
  std::vector<std::string> written = {"summary.json", "options.yaml"};
  // Input files are copied into the output folder, so that the folder alone reproduces the run.
  std::vector<std::pair<std::string, std::string>> inputCopies;
  {
    std::vector<std::pair<std::string, std::string>> inputs;  // option, file
    if (meshOpts.kind == SceneKind::File) inputs.emplace_back("mesh_file", meshOpts.file);
    if (permOpts.kind == PermeabilityKind::Hdf5) inputs.emplace_back("darcy_k_file", permOpts.file);
    int ok = 1;
    for (const auto& [option, file] : inputs) {
      const std::string name = "input-" + BaseName(file) + "." + FileExtension(file);
      if (rank == 0) ok &= CopyFile(file, stage.path(name));
      inputCopies.emplace_back(option, AbsolutePath(stage.finalPath(name)));
      written.push_back(name);
    }
    PetscCallMPI(MPI_Bcast(&ok, 1, MPI_INT, 0, comm));
    PetscCheck(ok, comm, PETSC_ERR_FILE_WRITE, "cannot copy the input files into %s", out.dir.c_str());
  }
  if (mesh.mshPath == stage.path("mesh.msh")) written.push_back("mesh.msh");
  for (const auto& f : seriesFiles) written.push_back(f);
  if (out.fields) {
    std::vector<Field> vfields = {{"p", 1, pv}};
    std::vector<Field> cfields = {{"permeability", 1, k.scalar}};
    if (runDarcy) cfields.push_back({"velocity", 2, vel});
    if (k.anisotropic) cfields.push_back({"permeability_tensor", 3, k.tensor});
    if (mech) {
      // Stresses tension-positive; unsuffixed ones are total (sigma = sigma_eff - alpha p I).
      vfields.push_back({"displacement", 2, mechResult.vertexDisplacement});
      for (auto& f : StressFields(mechResult.cellStress, mechResult.cellPressure, mechOpts.problem.alpha))
        cfields.push_back(std::move(f));
    }
    PetscCall(PetscLogEventBegin(Events().writeFields, 0, 0, 0, 0));
    PetscCall(WriteHdf5Xdmf(mesh, vfields, cfields, stage.path("fields.h5"), stage.path("fields.xmf"), "fields.h5"));
    PetscCall(PetscLogEventEnd(Events().writeFields, 0, 0, 0, 0));
    written.push_back("fields.xmf");
    written.push_back("fields.h5");
  }
  if (!out.profile.empty()) {
    PetscCall(PetscLogEventBegin(Events().writeProfile, 0, 0, 0, 0));
    PetscErrorCode profileError = 0;  // written on rank 0: every rank must learn whether it worked
    // One ray: p and the mechanics columns (u_r from the cell's vertex displacements, linear;
    // the cell's stress, rotated to polar components) at its points.
    auto evaluateRay = [&](double angle, RayPoints& ray, std::vector<double>& p,
                           std::vector<std::vector<double>>& m) -> PetscErrorCode {
      PetscFunctionBeginUser;
      PetscCall(SampleRay(mesh, angle, out.profilePoints, ray));
      if (runDarcy) {
        PetscCall(darcy.evaluate(ray.xy, ray.cell, p));
      } else {
        p.assign(ray.r.size(), 0.0);
        for (size_t i = 0; i < p.size(); ++i)
          if (ray.cell[i] >= 0) p[i] = thiem.pressure(ray.r[i]);
      }
      PetscCall(ReduceRayValues(comm, ray, p));
      m.assign(5, std::vector<double>(ray.r.size(), 0.0));
      if (mech) {
        for (size_t i = 0; i < ray.r.size(); ++i) {
          const PetscInt c = ray.cell[i];
          if (c < 0) continue;
          const PetscInt* vs = &mesh.cellVertices[3 * c];
          const double* X = mesh.vertexXY.data();
          const double px = ray.xy[2 * i], py = ray.xy[2 * i + 1];
          const double det = (X[2 * vs[1]] - X[2 * vs[0]]) * (X[2 * vs[2] + 1] - X[2 * vs[0] + 1]) -
                             (X[2 * vs[2]] - X[2 * vs[0]]) * (X[2 * vs[1] + 1] - X[2 * vs[0] + 1]);
          const double l1 = ((px - X[2 * vs[0]]) * (X[2 * vs[2] + 1] - X[2 * vs[0] + 1]) -
                             (X[2 * vs[2]] - X[2 * vs[0]]) * (py - X[2 * vs[0] + 1])) / det;
          const double l2 = ((X[2 * vs[1]] - X[2 * vs[0]]) * (py - X[2 * vs[0] + 1]) -
                             (px - X[2 * vs[0]]) * (X[2 * vs[1] + 1] - X[2 * vs[0] + 1])) / det;
          const double w[3] = {1 - l1 - l2, l1, l2};
          double ux = 0, uy = 0;
          for (int q = 0; q < 3; ++q)
            ux += w[q] * mechResult.vertexDisplacement[2 * vs[q]], uy += w[q] * mechResult.vertexDisplacement[2 * vs[q] + 1];
          const double cs = px / ray.r[i], sn = py / ray.r[i];
          const double* t = &mechResult.cellStress[3 * c];
          // The total stress with the pressure at the point (the p column), not the cell's mean: the
          // same field the column shows, and no O(h grad p) offset against the Thiem run.
          const double ap = mechOpts.problem.alpha * p[i];
          const double rr = t[0] * cs * cs + t[1] * sn * sn + 2 * t[2] * sn * cs;
          const double tt = t[0] * sn * sn + t[1] * cs * cs - 2 * t[2] * sn * cs;
          m[0][i] = ux * cs + uy * sn, m[1][i] = rr - ap, m[2][i] = tt - ap, m[3][i] = rr, m[4][i] = tt;
        }
        for (auto& col : m) PetscCall(ReduceRayValues(comm, ray, col));
      }
      PetscFunctionReturn(0);
    };
    RayPoints ray;
    std::vector<double> p;
    std::vector<std::vector<double>> m;
    if (out.profileAverage == 0) {
      PetscCall(evaluateRay(out.profileAngleDeg * M_PI / 180.0, ray, p, m));
    } else {
      // Azimuthal average over rays at the midpoints of equal sectors of the domain's angle
      // (the circles r = const lie inside the mesh: refused on square domains).
      const int n = out.profileAverage;
      for (int k = 0; k < n; ++k) {
        RayPoints rk;
        std::vector<double> pk;
        std::vector<std::vector<double>> mk;
        PetscCall(evaluateRay(2 * M_PI * mesh.geometry.sector * (k + 0.5) / n, rk, pk, mk));
        if (k == 0) ray = rk, p.assign(pk.size(), 0.0), m.assign(mk.size(), std::vector<double>(pk.size(), 0.0));
        for (size_t i = 0; i < pk.size(); ++i) {
          if (k == 0) ray.r[i] = 0;
          ray.r[i] += rk.r[i] / n;  // the end points move inwards by a ray-dependent 1e-9 of the span or so
          p[i] += pk[i] / n;
          for (size_t j = 0; j < mk.size(); ++j) m[j][i] += mk[j][i] / n;
        }
      }
    }
    if (rank == 0) {
      std::ostringstream csv;
      csv.precision(12);
      csv << (mech ? "r,p,u_r,sigma_rr,sigma_tt,sigma_rr_eff,sigma_tt_eff\n" : "r,p\n");
      for (size_t i = 0; i < p.size(); ++i) {
        csv << ray.r[i] << "," << p[i];
        if (mech)
          for (const auto& col : m) csv << "," << col[i];
        csv << "\n";
      }
      profileError = WriteTextFileAtomic(stage.path(out.profile), csv.str());
    }
    PetscCallMPI(MPI_Bcast(&profileError, 1, MPI_INT, 0, comm));
    PetscCheck(!profileError, comm, PETSC_ERR_FILE_WRITE, "cannot write the profile %s", stage.path(out.profile).c_str());
    written.push_back(out.profile);
    PetscCall(PetscLogEventEnd(Events().writeProfile, 0, 0, 0, 0));
  }
  PetscCall(PetscLogStagePop());
  clock.add("output", WallTime() - t0);
  clock.add("total", WallTime() - tStart);

  PetscErrorCode summaryError = 0;
  if (rank == 0) summaryError = [&]() -> PetscErrorCode {
    PetscFunctionBeginUser;
    std::vector<std::pair<std::string, std::string>> options;
    PetscCall(OptionsInForce(options));
    Json opts;
    for (const auto& [name, value] : options) opts.set(name, value);
    char petscVersion[256];
    PetscCall(PetscGetVersion(petscVersion, sizeof petscVersion));
    Json versions;
    versions.set("breakout", BREAKOUT_VERSION).set("petsc", petscVersion).set("gmsh", GmshVersion());
    Json meshJson;
    meshJson.set("source", mesh.source).set("geometry", SceneKindName(mesh.geometry.kind));
    SetGeometryJson(mesh.geometry, meshJson);  // R_w_m, R_o_m, L_m, sector; or the solid specimen's
    meshJson.set("cells", static_cast<long>(mesh.stats.cells))
        .set("vertices", static_cast<long>(mesh.stats.vertices))
        .set("min_edge_m", mesh.stats.minEdge)
        .set("max_edge_m", mesh.stats.maxEdge)
        .set("min_angle_deg", mesh.stats.minAngleDeg)
        .set("max_angle_deg", mesh.stats.maxAngleDeg)
        .set("area_m2", mesh.stats.area);
    Json darcyJson;
    darcyJson.set("degree", darcyOpts.degree)
        .set("P_w_Pa", darcyOpts.P_w)
        .set("P_o_Pa", darcyOpts.P_o)
        .set("mu_Pa_s", darcyOpts.mu)
        .set("unknowns", static_cast<long>(darcy.globalDofs()))
        .set("ksp_type", info.kspType)
        .set("pc_type", info.pcType)
        .set("factor_package", info.factorPackage)
        .set("iterations", static_cast<long>(info.iterations))
        .set("converged_reason", KSPConvergedReasons[info.reason])
        .set("permeability", k.description)
        .set("k_min_m2", gRange[0])
        .set("k_max_m2", gRange[1])
        .set("flow_rate_into_well_m2_per_s", flux.intoWell)
        .set("flow_rate_in_outer_m2_per_s", flux.inOuter)
        .set("flow_rate_in_prescribed_m2_per_s", flux.inNeumann)
        .set("net_flux_m2_per_s", flux.net)
        .set("mass_balance", flux.massBalance)
        .set("p_min_Pa", pMin)
        .set("p_max_Pa", pMax);
    Json timing;
    for (const auto& [name, seconds] : clock.stages()) timing.set(name, seconds);
    timing.set("darcy_assembly", assembly + residual).set("darcy_linear_solve", linear);
    Json summary;
    summary.set("case", out.caseName)
        .set("ranks", size)
        .set("versions", versions)
        .set("options", opts)
        .set("mesh", meshJson);
    if (runDarcy) summary.set("darcy", darcyJson);
    if (mech) {
      Json m = mechResult.json;
      const auto& pr = mechOpts.problem;
      m.set("convention", pr.convention == analytic::TractionConvention::Total ? "total" : "effective")
          .set("pore_pressure", std::string(coupling::PoreFlowName(mechOpts.flow)))
          .set("E_Pa", pr.material.E)
          .set("nu", pr.material.nu)
          .set("rho_kg_m3", pr.rho)
          .set("alpha", pr.alpha)
          .set("confinement_Pa", pr.confinement)
          .set("well_pressure_Pa", pr.wellPressure);
      m.set("wall_hoop_effective_stress_Pa", wallHoop).set("profile_angle_deg", out.profileAngleDeg);
      if (!mechResult.reference.empty()) {
        Json e;
        e.set("reference", mechResult.reference)
            .set("u_l2_relative_error", mechResult.uError)
            .set("hoop_effective_stress_l2_relative_error", mechResult.hoopError)
            .set("wall_hoop_effective_stress_exact_Pa", wallHoopExact)
            .set("wall_hoop_stress_relative_error", std::fabs(wallHoop - wallHoopExact) / std::fabs(wallHoopExact));
        m.set("errors", e);
      }
      summary.set("mechanics", m);
    }
    if (thiemScene) summary.set("thiem", thiemJson);
    summary.set("wall_time_s", timing);
    Json files;
    for (const auto& f : written) files.set(f, stage.finalPath(f));
    summary.set("files", files);
    PetscCall(WriteTextFileAtomic(stage.path("summary.json"), summary.str() + "\n"));
    PetscCall(WriteTextFileAtomic(stage.path("options.yaml"), OptionsYaml(options, inputCopies)));
    PetscFunctionReturn(0);
  }();
  PetscCallMPI(MPI_Bcast(&summaryError, 1, MPI_INT, 0, comm));
  PetscCheck(!summaryError, comm, PETSC_ERR_FILE_WRITE, "cannot write summary.json / options.yaml in %s",
             stage.path("").c_str());
  PetscCall(stage.commit());
  if (rank == 0 && checkpoint.restartFromStaging) {  // the killed run's staging folder, now continued
    const std::string killed = checkpoint.restartFile.substr(0, checkpoint.restartFile.find_last_of('/'));
    const auto dash = killed.rfind(".partial-");
    const long pid = dash == std::string::npos ? 0 : std::atol(killed.c_str() + dash + 9);
    // Checked again: gone still (a moved-aside folder's run is), and there (a run beside may have removed it).
    const bool gone = killed.find(".kept") != std::string::npos || StagingRunGone(killed, pid);
    if (gone && FileExists(killed) && RemoveTree(killed) == 0)
      PetscCall(PetscPrintf(PETSC_COMM_SELF, "output: removed %s, the killed run this one continued\n", killed.c_str()));
  }
  PetscCall(PetscPrintf(comm, "done in %.2f s; output in %s/ (", WallTime() - tStart, out.dir.c_str()));
  for (size_t i = 0; i < written.size(); ++i)
    PetscCall(PetscPrintf(comm, "%s%s", i ? ", " : "", written[i].c_str()));
  PetscCall(PetscPrintf(comm, ")\n"));
  PetscFunctionReturn(0);
}

}  // namespace breakout
