// The breakout run (the "main job"), RunBreakout: options -> gmsh scene -> DMPlex -> permeability
// -> Darcy -> derived quantities -> mechanics -> output, each a named phase (app/run_phases.hpp).
// Each phase has a PETSc log stage, so -log_view shows where the time goes; the same wall times
// go to summary.json. The checks across option groups are in run_checks.cpp, the files in
// run_output.cpp.
#include "app/driver.hpp"

#include <petscdmplex.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "app/run_phases.hpp"
#include "breakout/logging.hpp"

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

PetscErrorCode ReadRunOptions(MPI_Comm comm, const std::string& optionsFile, RunOptions& o) {
  PetscFunctionBeginUser;
  PetscCall(UnusedOptionsFromOptions(comm));
  PetscCall(OutputOptionsFromOptions(comm, optionsFile, o.out));
  PetscCall(DarcyOptionsFromOptions(comm, o.darcy));
  PetscCall(MeshOptionsFromOptions(comm, o.darcy.degree, o.mesh));
  PetscCall(PermeabilityOptionsFromOptions(comm, o.perm));
  PetscCall(MechanicsOptionsFromOptions(comm, o.mech));
  PetscCall(FdemOptionsFromOptions(comm, o.mech, o.fdem));
  PetscCall(CheckpointOptionsFromOptions(comm, o.checkpoint));
  PetscCall(coupling::CouplingOptionsFromOptions(comm, o.couple));
  PetscFunctionReturn(0);
}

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

// Permeability, then the Darcy problem set up and solved (where the run has one).
PetscErrorCode SolveFlow(MPI_Comm comm, const Mesh& mesh, const RunOptions& o, RunPlan& plan, RunClock& clock,
                         FlowState& flow) {
  PetscFunctionBeginUser;
  double t0 = WallTime();
  PetscCall(PetscLogStagePush(clock.setup));
  PetscCall(BuildPermeability(mesh, o.perm, flow.k));
  double kRange[2] = {PETSC_MAX_REAL, 0}, gRange[2];
  for (double v : flow.k.scalar) kRange[0] = std::min(kRange[0], v), kRange[1] = std::max(kRange[1], v);
  kRange[1] = -kRange[1];
  PetscCallMPI(MPI_Allreduce(kRange, gRange, 2, MPI_DOUBLE, MPI_MIN, comm));
  flow.kMin = gRange[0], flow.kMax = -gRange[1];
  PetscCall(PetscPrintf(comm, "permeability: %s, k %.4g..%.4g m^2%s\n", flow.k.description.c_str(), flow.kMin, flow.kMax,
                        flow.k.anisotropic ? " (anisotropic)" : ""));
  if (plan.runDarcy) PetscCall(flow.darcy.setup(mesh, o.darcy, flow.k));
  PetscCall(PetscLogStagePop());
  clock.stages.add("setup", WallTime() - t0);

  t0 = WallTime();
  PetscCall(PetscLogStagePush(clock.solve));
  if (plan.runDarcy) PetscCall(flow.darcy.solve());
  PetscCall(PetscLogStagePop());
  clock.stages.add("solve", WallTime() - t0);
  if (plan.runDarcy) {  // the Darcy solver has read all its options (some only when it solves)
    auto& pending = plan.pending;
    pending.erase(std::remove_if(pending.begin(), pending.end(),
                                 [](const PendingOptions& p) { return p.prefix.rfind("darcy_", 0) == 0; }),
                  pending.end());
    PetscCall(CheckOptionsConsumed(comm, pending, "after the Darcy solve"));
  }
  double assembly = 0, residual = 0, linear = 0;
  PetscCall(EventTime(clock.solve, "SNESJacobianEval", assembly));
  PetscCall(EventTime(clock.solve, "SNESFunctionEval", residual));
  PetscCall(EventTime(clock.solve, "KSPSolve", linear));
  flow.assembly = assembly + residual, flow.linear = linear;
  const auto& info = flow.darcy.info();
  if (plan.runDarcy)
    PetscCall(PetscPrintf(comm, "darcy: P%d, %" PetscInt_FMT " unknowns, %s/%s%s%s: %" PetscInt_FMT
                          " iterations (%s); assembly %.3g s, linear solve %.3g s\n",
                          o.darcy.degree, flow.darcy.globalDofs(), info.kspType.c_str(), info.pcType.c_str(),
                          info.factorPackage.empty() ? "" : " ", info.factorPackage.c_str(), info.iterations,
                          KSPConvergedReasons[info.reason], flow.assembly, linear));
  PetscFunctionReturn(0);
}

// The Thiem reference: homogeneous isotropic k on a disc (or quarter disc), Dirichlet on both
// walls: the L2 and nodal errors of p and the error of the flow rate.
PetscErrorCode ThiemReference(MPI_Comm comm, const Mesh& mesh, const RunOptions& o, FlowState& flow) {
  PetscFunctionBeginUser;
  double relL2, normExact;
  const auto& thiem = flow.thiem;
  PetscCall(flow.darcy.l2Error(analytic::Thiem::Pressure, &flow.thiem, relL2, normExact));
  const double qExact = thiem.flowRate() * mesh.geometry.sector;
  const double qError = std::fabs(flow.flux.intoWell - qExact) / std::fabs(qExact);
  double maxNodal = 0, gMaxNodal;
  PetscInt vStart, vEnd;
  PetscCall(DMPlexGetDepthStratum(mesh.dm, 0, &vStart, &vEnd));
  for (PetscInt v = 0; v < vEnd - vStart; ++v)
    maxNodal = std::max(maxNodal, std::fabs(flow.pv[v] - thiem.pressure(std::hypot(mesh.vertexXY[2 * v], mesh.vertexXY[2 * v + 1]))));
  PetscCallMPI(MPI_Allreduce(&maxNodal, &gMaxNodal, 1, MPI_DOUBLE, MPI_MAX, comm));
  const double dp = std::fabs(o.darcy.P_o - o.darcy.P_w);
  PetscCall(PetscPrintf(comm, "thiem: relative L2 error of p %.3e, max nodal error %.3e of (P_o - P_w); "
                        "flow rate %.6g vs %.6g (relative error %.2e)\n",
                        relL2, gMaxNodal / dp, flow.flux.intoWell, qExact, qError));
  flow.thiemJson.set("l2_relative_error", relL2)
      .set("max_nodal_error_relative", gMaxNodal / dp)
      .set("flow_rate_analytic_m2_per_s", qExact)
      .set("flow_rate_relative_error", qError)
      .set("R_w_m", thiem.R_w)
      .set("R_o_m", thiem.R_o);
  PetscFunctionReturn(0);
}

// The vertex pressures (Darcy's, or the analytic field's), the fluxes, and the Thiem reference.
PetscErrorCode FlowFields(MPI_Comm comm, const Mesh& mesh, const RunOptions& o, const RunPlan& plan, RunClock& clock,
                          FlowState& flow) {
  PetscFunctionBeginUser;
  const double t0 = WallTime();
  PetscCall(PetscLogStagePush(clock.output));
  // The analytic Thiem field of the scene (the mechanics' pore pressure under -couple_flow thiem).
  flow.thiem = analytic::Thiem{mesh.geometry.R_w, mesh.geometry.R_o, o.darcy.P_w, o.darcy.P_o, o.perm.k, o.darcy.mu};
  if (plan.runDarcy) {
    PetscCall(flow.darcy.computeFluxes(flow.flux));
    PetscCall(flow.darcy.vertexPressure(flow.pv));
    PetscCall(flow.darcy.cellVelocity(flow.vel));
  } else {
    flow.pv.resize(mesh.vertexXY.size() / 2);
    for (size_t v = 0; v < flow.pv.size(); ++v)
      flow.pv[v] = flow.thiem.pressure(std::hypot(mesh.vertexXY[2 * v], mesh.vertexXY[2 * v + 1]));
  }
  double pr[2] = {PETSC_MAX_REAL, PETSC_MAX_REAL}, gpr[2];
  for (double v : flow.pv) pr[0] = std::min(pr[0], v), pr[1] = std::min(pr[1], -v);
  PetscCallMPI(MPI_Allreduce(pr, gpr, 2, MPI_DOUBLE, MPI_MIN, comm));
  flow.pMin = gpr[0], flow.pMax = -gpr[1];
  if (plan.runDarcy)
    PetscCall(PetscPrintf(comm, "flow: into the well %.6g m^2/s per unit thickness, in through 'outer' %.6g; "
                          "mass balance %.3g; p %.6g..%.6g Pa\n",
                          flow.flux.intoWell, flow.flux.inOuter, flow.flux.massBalance, flow.pMin, flow.pMax));
  flow.thiemScene = plan.runDarcy && mesh.geometry.circularOuter() && o.perm.kind == PermeabilityKind::Constant &&
                    o.perm.inclusionK.empty() && !flow.k.anisotropic && o.darcy.fluxLabel.empty();
  if (flow.thiemScene) PetscCall(ThiemReference(comm, mesh, o, flow));
  PetscCall(PetscLogStagePop());
  clock.stages.add("output", WallTime() - t0);
  PetscFunctionReturn(0);
}

// The explicit FDEM run, its time series and procedure files in the staging folder, and (two-way
// coupling) the flow at its end in place of the first solve's.
PetscErrorCode FdemPhase(const Mesh& mesh, RunOptions& o, const OutputStage& stage, FlowState& flow,
                         MechanicsOutcome& mech) {
  PetscFunctionBeginUser;
  FdemSeries series;
  series.every = o.out.seriesEvery;
  series.checkpoint = std::move(o.checkpoint);
  series.checkpoint.path = stage.path("checkpoint.bin");
  if (o.out.seriesEvery > 0) {
    series.h5Path = stage.path("series.h5");
    series.xmfPath = stage.path("series.xmf");
    series.h5NameInXmf = "series.h5";
  }
  const bool twoWay = o.couple.twoWay();
  coupling::FlowCoupling coupled;
  if (twoWay) PetscCall(coupled.setup(mesh, flow.darcy, flow.k, o.couple));
  PetscCall(RunFdem(mesh, o.mech, o.fdem, mech.result, &series, twoWay ? &coupled : nullptr));
  if (twoWay) {  // the output shows the flow at the end, not the first solve's
    PetscCall(flow.darcy.vertexPressure(flow.pv));
    PetscCall(flow.darcy.cellVelocity(flow.vel));
    flow.k.tensor = flow.darcy.permeabilityTensor();
    flow.k.scalar = coupled.cellPermeability();
    flow.k.anisotropic = true;
    PetscCall(flow.darcy.computeFluxes(flow.flux));
  }
  auto& files = mech.seriesFiles;
  if (!series.platensCsv.empty()) {
    PetscCall(WriteTextFileAtomic(stage.path("platens.csv"), series.platensCsv));
    files.push_back("platens.csv");
  }
  if (series.checkpoint.written) files.push_back("checkpoint.bin");
  o.checkpoint.restartFile = series.checkpoint.restartFile;  // for the clean-up after the commit
  o.checkpoint.restartFromStaging = series.checkpoint.restartFromStaging;
  if (!series.solidsCsv.empty()) {
    PetscCall(WriteTextFileAtomic(stage.path("solids.csv"), series.solidsCsv));
    files.push_back("solids.csv");
  }
  if (!series.speedCsv.empty()) {  // -fdem_speed_log (its rows start again at a restart)
    PetscCall(WriteTextFileAtomic(stage.path("speed.csv"), series.speedCsv));
    files.push_back("speed.csv");
  }
  if (o.out.seriesEvery > 0) {
    PetscCall(PetscPrintf(PetscObjectComm((PetscObject)mesh.dm),
                          "fdem: time series of %d snapshots in series.xmf (FDEM mesh), energies in series.csv\n",
                          series.writer.snapshots()));
    PetscCall(WriteTextFileAtomic(stage.path("series.csv"), series.csv));
    for (const char* f : {"series.xmf", "series.h5", "series.csv"}) files.push_back(f);
  }
  PetscFunctionReturn(0);
}

// The hoop stress at the wall on the profile ray, against the reference there (Kirsch, the
// poroelastic cylinder).
PetscErrorCode WallHoopAgainstReference(MPI_Comm comm, const Mesh& mesh, const RunOptions& o, MechanicsOutcome& mech) {
  PetscFunctionBeginUser;
  const ElasticityProblem& problem = o.mech.problem;
  const MechanicsResult& r = mech.result;
  const bool total = problem.convention == analytic::TractionConvention::Total;
  const double wellEff = problem.wellPressure - (total ? problem.alpha * problem.flow.P_w : 0.0);
  const double angle = o.out.profileAngleDeg * M_PI / 180.0;
  double local = WallHoopStress(mesh, r.vertexDisplacement, problem.material, wellEff, angle), wall;
  if (std::isnan(local)) local = -PETSC_MAX_REAL;
  PetscCallMPI(MPI_Allreduce(&local, &wall, 1, MPI_DOUBLE, MPI_MAX, comm));
  if (!(wall > -PETSC_MAX_REAL)) PetscFunctionReturn(0);
  double want = NAN;
  if (r.reference == Reference::Kirsch) {
    analytic::Kirsch kk;
    kk.m = problem.material, kk.a = problem.flow.R_w, kk.S_x = problem.S_x, kk.S_y = problem.S_y, kk.P_i = wellEff;
    want = kk.stress(kk.a, angle).tt;
  } else if (r.reference == Reference::PoroCylinder) {
    analytic::PoroCylinder pc;
    pc.m = problem.material, pc.flow = problem.flow, pc.alpha = problem.alpha, pc.P_mw = problem.wellPressure;
    pc.S_c = problem.confinement, pc.convention = problem.convention;
    want = pc.effectiveStress(pc.flow.R_w).tt;
  }
  mech.wallHoop = wall, mech.wallHoopExact = want;
  PetscCall(PetscPrintf(comm, "mechanics: effective hoop stress at the wall (angle %g deg) %.5g Pa%s", o.out.profileAngleDeg,
                        wall, std::isnan(want) ? "\n" : ""));
  if (!std::isnan(want))
    PetscCall(PetscPrintf(comm, ", %s %.5g Pa: relative error %.3e\n", ReferenceName(r.reference), want,
                          std::fabs(wall - want) / std::fabs(want)));
  PetscFunctionReturn(0);
}

const char* PorePressureDescription(const RunOptions& o) {
  if (o.mech.flow == coupling::PoreFlow::Thiem)
    return o.darcy.P_o == 0 && o.darcy.P_w == 0 ? "none (dry)" : "analytic Thiem";
  if (!o.couple.twoWay()) return "Darcy (one solve)";
  return o.couple.tight() ? "Darcy (two-way, re-solved after every step that changed it)" : "Darcy (two-way, staggered)";
}

}  // namespace

// The mesh (gmsh scene or the user's file) and the mechanics options that need its labels.
PetscErrorCode MeshPhase(MPI_Comm comm, RunOptions& o, RunPlan& plan, const OutputStage& stage, RunClock& clock,
                         Mesh& mesh) {
  PetscFunctionBeginUser;
  const double t0 = WallTime();
  PetscCall(PetscLogStagePush(clock.mesh));
  PetscCall(CreateMesh(comm, o.mesh, stage.path("mesh.msh"), mesh));
  PetscCheck(o.out.profileAverage == 0 || mesh.geometry.circularOuter(), comm, PETSC_ERR_USER_INPUT,
             "-output_profile_average %d: the azimuthal average needs a disc or quarter-disc scene (circles of constant r "
             "inside the mesh); use -output_profile_angle on this one",
             o.out.profileAverage);
  PetscCall(PrintMeshStats(mesh));
  if (plan.mech && o.mech.flow == coupling::PoreFlow::Thiem && !plan.uniformPressure)
    PetscCall(CheckThiemApplies(mesh, o.mech.flowGiven));
  // The pore pressure decides whether 'well' and 'outer' carry loads (ElasticityProblem::labels).
  o.mech.problem.flow.P_o = o.darcy.P_o, o.mech.problem.flow.P_w = o.darcy.P_w;
  if (plan.mech) PetscCall(RequireMechanicsLabels(mesh, o.mech));
  PetscCall(PetscLogStagePop());
  clock.stages.add("mesh", WallTime() - t0);
  plan.pending.erase(plan.pending.begin(), plan.pending.begin() + 2);  // dm_, petscpartitioner_: read with the mesh
  PetscCall(CheckOptionsConsumed(comm, plan.pending, "after the mesh was read"));
  PetscFunctionReturn(0);
}

PetscErrorCode FlowPhase(MPI_Comm comm, const Mesh& mesh, const RunOptions& o, RunPlan& plan, RunClock& clock,
                         FlowState& flow) {
  PetscFunctionBeginUser;
  PetscCall(SolveFlow(comm, mesh, o, plan, clock, flow));
  PetscCall(FlowFields(comm, mesh, o, plan, clock, flow));
  PetscFunctionReturn(0);
}

// Mechanics: static FE or explicit FDEM, with the Thiem or the Darcy pore pressure.
PetscErrorCode MechanicsPhase(MPI_Comm comm, const Mesh& mesh, RunOptions& o, const RunPlan& plan,
                              const OutputStage& stage, RunClock& clock, FlowState& flow, MechanicsOutcome& mech) {
  PetscFunctionBeginUser;
  const double t0 = WallTime();
  PetscCall(PetscLogStagePush(clock.mech));
  ElasticityProblem& problem = o.mech.problem;
  problem.flow = flow.thiem;
  if (plan.darcyMechanics) problem.vertexPressure = flow.pv;
  PetscCall(PetscPrintf(comm, "mechanics: %s, traction convention %s%s, pore pressure %s\n",
                        o.mech.kind == MechKind::Fe ? "static FE" : "explicit FDEM",
                        problem.convention == analytic::TractionConvention::Total ? "total" : "effective",
                        o.mech.conventionGiven ? "" : " (default; state -load_convention in the case file)",
                        PorePressureDescription(o)));
  if (o.mech.kind == MechKind::Fe) PetscCall(RunStaticFe(mesh, o.mech, mech.result));
  else PetscCall(FdemPhase(mesh, o, stage, flow, mech));
  const MechanicsResult& r = mech.result;
  if (r.reference != Reference::None)
    PetscCall(PetscPrintf(comm, "mechanics: against the %s solution, relative L2 error of u %.4e, of the hoop "
                          "effective stress %.4e\n",
                          ReferenceName(r.reference), r.uError, r.hoopError));
  PetscCall(WallHoopAgainstReference(comm, mesh, o, mech));
  PetscCall(PetscLogStagePop());
  clock.stages.add("mechanics", WallTime() - t0);
  PetscFunctionReturn(0);
}

namespace {

// Settles the defaults that depend on other groups, checks the options across groups, and says
// which PETSc objects still read options; an option nobody reads stops the run here.
PetscErrorCode SettleOptions(MPI_Comm comm, RunOptions& o, RunPlan& plan) {
  PetscMPIInt size;
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_size(comm, &size));
  // A uniform pore pressure (P_w = P_o and no inflow: dry rock, a solid specimen) is the Darcy
  // solution itself: the default takes it as the (uniform) analytic field, with no solve.
  const bool uniformPressure = o.darcy.P_w == o.darcy.P_o && o.darcy.fluxLabel.empty();
  if (!o.mech.flowGiven && uniformPressure) o.mech.flow = coupling::PoreFlow::Thiem;
  o.couple.flow = o.mech.flow;
  PetscCall(CheckRunOptions(comm, size, o));
  plan = PlanRun(o);
  PetscCall(CheckOptionsConsumed(comm, plan.pending, "after breakout's options were read"));
  PetscFunctionReturn(0);
}

// The killed run's staging folder that this run continued (-restart of a .partial- folder), once
// this run's output is committed.
PetscErrorCode RemoveContinuedStaging(const FdemCheckpoint& checkpoint) {
  PetscFunctionBeginUser;
  const std::string killed = checkpoint.restartFile.substr(0, checkpoint.restartFile.find_last_of('/'));
  const auto dash = killed.rfind(".partial-");
  const long pid = dash == std::string::npos ? 0 : std::atol(killed.c_str() + dash + 9);
  // Checked again: gone still (a moved-aside folder's run is), and there (a run beside may have removed it).
  const bool gone = killed.find(".kept") != std::string::npos || StagingRunGone(killed, pid);
  if (gone && FileExists(killed) && RemoveTree(killed) == 0)
    PetscCall(PetscPrintf(PETSC_COMM_SELF, "output: removed %s, the killed run this one continued\n", killed.c_str()));
  PetscFunctionReturn(0);
}

}  // namespace

PetscErrorCode RunBreakout(MPI_Comm comm, const std::string& optionsFile) {
  PetscMPIInt rank, size;
  RunClock clock;
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscCallMPI(MPI_Comm_size(comm, &size));
  clock.start = WallTime();
  PetscCall(PetscLogStageRegister("breakout: mesh", &clock.mesh));
  PetscCall(PetscLogStageRegister("breakout: setup", &clock.setup));
  PetscCall(PetscLogStageRegister("breakout: solve", &clock.solve));
  PetscCall(PetscLogStageRegister("breakout: mechanics", &clock.mech));
  PetscCall(PetscLogStageRegister("breakout: output", &clock.output));

  // Options, all read and checked before anything is computed or written; an option that no
  // reader asked for stops the run here (the PETSc objects' own options once they have read them).
  OptionsCapture capture;
  RunOptions o;
  RunPlan plan;
  PetscCall(ReadRunOptions(comm, optionsFile, o));
  PetscCall(capture.finish());
  PetscCall(SettleOptions(comm, o, plan));
  PetscCall(PetscPrintf(comm, "breakout %s: case '%s' on %d rank%s, output to %s\n", BREAKOUT_VERSION,
                        o.out.caseName.c_str(), size, size > 1 ? "s" : "", o.out.dir.c_str()));
  if (o.mech.kind == MechKind::Fdem) {  // the options a checkpoint records, as given
    std::vector<std::pair<std::string, std::string>> inForce;
    PetscCall(OptionsInForce(inForce));
    o.checkpoint.options = CheckpointedOptions(inForce);
  }
  if (!o.checkpoint.restartDir.empty()) PetscCall(ReadCheckpointFile(comm, o.checkpoint));  // before any work
  OutputStage stage;
  PetscCall(stage.open(comm, o.out.dir));

  Mesh mesh;
  PetscCall(MeshPhase(comm, o, plan, stage, clock, mesh));
  FlowState flow;
  PetscCall(FlowPhase(comm, mesh, o, plan, clock, flow));
  MechanicsOutcome mech;
  if (plan.mech) PetscCall(MechanicsPhase(comm, mesh, o, plan, stage, clock, flow, mech));
  PetscCall(CheckOptionsConsumed(comm, {}, "after the run"));

  const double t0 = WallTime();
  PetscCall(PetscLogStagePush(clock.output));
  RunFiles files;
  PetscCall(WriteRunFiles(comm, mesh, o, plan, flow, mech, stage, files));
  PetscCall(PetscLogStagePop());
  clock.stages.add("output", WallTime() - t0);
  clock.stages.add("total", WallTime() - clock.start);
  PetscCall(WriteSummary(comm, mesh, o, plan, flow, mech, clock, stage, files));
  PetscCall(stage.commit());
  if (rank == 0 && o.checkpoint.restartFromStaging) PetscCall(RemoveContinuedStaging(o.checkpoint));

  PetscCall(PetscPrintf(comm, "done in %.2f s; output in %s/ (", WallTime() - clock.start, o.out.dir.c_str()));
  for (size_t i = 0; i < files.written.size(); ++i)
    PetscCall(PetscPrintf(comm, "%s%s", i ? ", " : "", files.written[i].c_str()));
  PetscCall(PetscPrintf(comm, ")\n"));
  PetscFunctionReturn(0);
}

}  // namespace breakout
