// The breakout run (the "main job"): options -> gmsh scene -> DMPlex -> permeability -> Darcy
// -> derived quantities -> output. Each phase has a PETSc log stage, so -log_view shows where
// the time goes; the same wall times go to summary.json.
#include "breakout/driver.hpp"

#include <petscdmplex.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include <unistd.h>

#include "breakout/darcy.hpp"
#include "breakout/logging.hpp"
#include "breakout/mesh.hpp"
#include "breakout/output.hpp"
#include "breakout/permeability.hpp"
#include "breakout/util.hpp"
#include "physics/analytic/thiem.hpp"

namespace breakout {

PetscErrorCode OutputOptionsFromOptions(MPI_Comm comm, const std::string& optionsFile, OutputOptions& o) {
  char name[256], dir[PETSC_MAX_PATH_LEN] = "", profile[PETSC_MAX_PATH_LEN] = "";
  PetscBool dirSet = PETSC_FALSE, profileSet = PETSC_FALSE;
  PetscInt points = o.profilePoints;
  PetscBool fields = o.fields ? PETSC_TRUE : PETSC_FALSE;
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
  PetscCall(PetscOptionsBool("-fields", "Write the fields (HDF5 + XDMF)", "", fields, &fields, nullptr));
  PetscOptionsEnd();
  o.caseName = name;
  o.dir = dirSet ? dir : "output/" + o.caseName;
  o.profile = profileSet ? profile : "";
  o.profilePoints = static_cast<int>(points);
  o.fields = fields;
  PetscCheck(!o.dir.empty(), comm, PETSC_ERR_USER_INPUT, "-output_dir must not be empty");
  PetscCheck(o.profile.find('/') == std::string::npos, comm, PETSC_ERR_USER_INPUT,
             "-output_profile %s: give a file name; it is written inside -output_dir", o.profile.c_str());
  PetscCheck(o.profile.empty() || FileExtension(o.profile) == "csv", comm, PETSC_ERR_USER_INPUT,
             "-output_profile %s: the profile is a .csv file", o.profile.c_str());
  PetscCheck(o.profilePoints >= 2, comm, PETSC_ERR_USER_INPUT, "-output_profile_points must be >= 2, got %d",
             o.profilePoints);
  PetscFunctionReturn(0);
}

PetscErrorCode PrintHelp(MPI_Comm comm) {
  PetscFunctionBeginUser;
  OutputOptions out;
  DarcyOptions darcy;
  MeshOptions mesh;
  PermeabilityOptions perm;
  PetscCall(OutputOptionsFromOptions(comm, "", out));
  PetscCall(DarcyOptionsFromOptions(comm, darcy));
  PetscCall(MeshOptionsFromOptions(comm, darcy.degree, mesh));
  PetscCall(PermeabilityOptionsFromOptions(comm, perm));
  PetscCall(PetscPrintf(comm,
                        "\nThe Darcy linear solver takes PETSc's options with the prefix darcy_, e.g.\n"
                        "  -darcy_ksp_type cg -darcy_pc_type gamg    (default: -darcy_ksp_type preonly -darcy_pc_type lu,\n"
                        "  -darcy_pc_type hypre                        MUMPS), -darcy_ksp_monitor, -darcy_ksp_rtol 1e-10\n"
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

}  // namespace

PetscErrorCode RunBreakout(MPI_Comm comm, const std::string& optionsFile) {
  PetscMPIInt rank, size;
  PetscLogStage stageMesh, stageSetup, stageSolve, stageOutput;
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscCallMPI(MPI_Comm_size(comm, &size));
  const double tStart = WallTime();
  StageClock clock;
  PetscCall(PetscLogStageRegister("breakout: mesh", &stageMesh));
  PetscCall(PetscLogStageRegister("breakout: setup", &stageSetup));
  PetscCall(PetscLogStageRegister("breakout: solve", &stageSolve));
  PetscCall(PetscLogStageRegister("breakout: output", &stageOutput));

  // Options, all read and checked before anything is computed or written.
  OutputOptions out;
  DarcyOptions darcyOpts;
  MeshOptions meshOpts;
  PermeabilityOptions permOpts;
  PetscCall(OutputOptionsFromOptions(comm, optionsFile, out));
  PetscCall(DarcyOptionsFromOptions(comm, darcyOpts));
  PetscCall(MeshOptionsFromOptions(comm, darcyOpts.degree, meshOpts));
  PetscCall(PermeabilityOptionsFromOptions(comm, permOpts));
  PetscCall(PetscPrintf(comm, "breakout %s: case '%s' on %d rank%s, output to %s\n", BREAKOUT_VERSION,
                        out.caseName.c_str(), size, size > 1 ? "s" : "", out.dir.c_str()));

  OutputStage stage;
  PetscCall(stage.open(comm, out.dir));

  // Mesh.
  double t0 = WallTime();
  PetscCall(PetscLogStagePush(stageMesh));
  Mesh mesh;
  PetscCall(CreateMesh(comm, meshOpts, stage.path("mesh.msh"), mesh));
  PetscCall(PrintMeshStats(mesh));
  PetscCall(PetscLogStagePop());
  clock.add("mesh", WallTime() - t0);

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
  PetscCall(darcy.setup(mesh, darcyOpts, k));
  PetscCall(PetscLogStagePop());
  clock.add("setup", WallTime() - t0);

  t0 = WallTime();
  PetscCall(PetscLogStagePush(stageSolve));
  PetscCall(darcy.solve());
  PetscCall(PetscLogStagePop());
  clock.add("solve", WallTime() - t0);
  double assembly = 0, residual = 0, linear = 0;
  PetscCall(EventTime(stageSolve, "SNESJacobianEval", assembly));
  PetscCall(EventTime(stageSolve, "SNESFunctionEval", residual));
  PetscCall(EventTime(stageSolve, "KSPSolve", linear));
  const auto& info = darcy.info();
  PetscCall(PetscPrintf(comm, "darcy: P%d, %" PetscInt_FMT " unknowns, %s/%s%s%s: %" PetscInt_FMT
                        " iterations (%s); assembly %.3g s, linear solve %.3g s\n",
                        darcyOpts.degree, darcy.globalDofs(), info.kspType.c_str(), info.pcType.c_str(),
                        info.factorPackage.empty() ? "" : " ", info.factorPackage.c_str(), info.iterations,
                        KSPConvergedReasons[info.reason], assembly + residual, linear));

  // Derived quantities.
  t0 = WallTime();
  PetscCall(PetscLogStagePush(stageOutput));
  DarcyFluxes flux;
  PetscCall(darcy.computeFluxes(flux));
  std::vector<double> pv, vel;
  PetscCall(darcy.vertexPressure(pv));
  PetscCall(darcy.cellVelocity(vel));
  double pr[2] = {PETSC_MAX_REAL, PETSC_MAX_REAL}, gpr[2];
  for (double v : pv) pr[0] = std::min(pr[0], v), pr[1] = std::min(pr[1], -v);
  PetscCallMPI(MPI_Allreduce(pr, gpr, 2, MPI_DOUBLE, MPI_MIN, comm));
  const double pMin = gpr[0], pMax = -gpr[1];
  PetscCall(PetscPrintf(comm, "flow: into the well %.6g m^2/s per unit thickness, in through 'outer' %.6g; "
                        "mass balance %.3g; p %.6g..%.6g Pa\n",
                        flux.intoWell, flux.inOuter, flux.massBalance, pMin, pMax));

  // Thiem reference: homogeneous isotropic k on a disc (or quarter disc), Dirichlet on both walls.
  const bool thiemScene = mesh.geometry.circularOuter() && permOpts.kind == PermeabilityKind::Constant &&
                          permOpts.inclusionK.empty() && !k.anisotropic && darcyOpts.fluxLabel.empty();
  analytic::Thiem thiem{mesh.geometry.R_w, mesh.geometry.R_o, darcyOpts.P_w, darcyOpts.P_o, permOpts.k, darcyOpts.mu};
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
  if (out.fields) {
    std::vector<Field> vfields = {{"p", 1, pv}};
    std::vector<Field> cfields = {{"permeability", 1, k.scalar}, {"velocity", 2, vel}};
    if (k.anisotropic) cfields.push_back({"permeability_tensor", 3, k.tensor});
    PetscCall(PetscLogEventBegin(Events().writeFields, 0, 0, 0, 0));
    PetscCall(WriteHdf5Xdmf(mesh, vfields, cfields, stage.path("fields.h5"), stage.path("fields.xmf"), "fields.h5"));
    PetscCall(PetscLogEventEnd(Events().writeFields, 0, 0, 0, 0));
    written.push_back("fields.xmf");
    written.push_back("fields.h5");
  }
  if (!out.profile.empty()) {
    PetscCall(PetscLogEventBegin(Events().writeProfile, 0, 0, 0, 0));
    PetscErrorCode profileError = 0;  // written on rank 0: every rank must learn whether it worked
    RayPoints ray;
    PetscCall(SampleRay(mesh, out.profileAngleDeg * M_PI / 180.0, out.profilePoints, ray));
    std::vector<double> p;
    PetscCall(darcy.evaluate(ray.xy, ray.cell, p));
    PetscCall(ReduceRayValues(comm, ray, p));
    if (rank == 0) {
      std::ostringstream csv;
      csv.precision(12);
      csv << "r,p\n";
      for (size_t i = 0; i < p.size(); ++i) csv << ray.r[i] << "," << p[i] << "\n";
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
    meshJson.set("source", mesh.source)
        .set("geometry", SceneKindName(mesh.geometry.kind))
        .set("R_w_m", mesh.geometry.R_w)
        .set("R_o_m", mesh.geometry.R_o)
        .set("L_m", mesh.geometry.L)
        .set("sector", mesh.geometry.sector)
        .set("cells", static_cast<long>(mesh.stats.cells))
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
        .set("mesh", meshJson)
        .set("darcy", darcyJson);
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
  PetscCall(PetscPrintf(comm, "done in %.2f s; output in %s/ (", WallTime() - tStart, out.dir.c_str()));
  for (size_t i = 0; i < written.size(); ++i)
    PetscCall(PetscPrintf(comm, "%s%s", i ? ", " : "", written[i].c_str()));
  PetscCall(PetscPrintf(comm, ")\n"));
  PetscFunctionReturn(0);
}

}  // namespace breakout
