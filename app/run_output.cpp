// The files of a run's output folder, written into its staging folder (OutputStage): the copies
// of the input files, the fields (HDF5 + XDMF), the radial profile, summary.json and options.yaml.
#include <petscdmplex.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <sstream>

#include <unistd.h>

#include "app/run_phases.hpp"
#include "breakout/logging.hpp"
#include "breakout/output.hpp"

namespace breakout {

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

// Input files are copied into the output folder, so that the folder alone reproduces the run.
PetscErrorCode WriteInputCopies(MPI_Comm comm, const RunOptions& o, const OutputStage& stage, RunFiles& files) {
  PetscMPIInt rank;
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  std::vector<std::pair<std::string, std::string>> inputs;  // option, file
  if (o.mesh.kind == SceneKind::File) inputs.emplace_back("mesh_file", o.mesh.file);
  if (o.perm.kind == PermeabilityKind::Hdf5) inputs.emplace_back("darcy_k_file", o.perm.file);
  int ok = 1;
  for (const auto& [option, file] : inputs) {
    const std::string name = "input-" + BaseName(file) + "." + FileExtension(file);
    if (rank == 0) ok &= CopyFile(file, stage.path(name));
    files.inputCopies.emplace_back(option, AbsolutePath(stage.finalPath(name)));
    files.written.push_back(name);
  }
  PetscCallMPI(MPI_Bcast(&ok, 1, MPI_INT, 0, comm));
  PetscCheck(ok, comm, PETSC_ERR_FILE_WRITE, "cannot copy the input files into %s", o.out.dir.c_str());
  PetscFunctionReturn(0);
}

PetscErrorCode WriteFields(const Mesh& mesh, const RunOptions& o, const RunPlan& plan, const FlowState& flow,
                           const MechanicsOutcome& mech, const OutputStage& stage, RunFiles& files) {
  PetscFunctionBeginUser;
  std::vector<Field> vfields = {{"p", 1, flow.pv}};
  std::vector<Field> cfields = {{"permeability", 1, flow.k.scalar}};
  if (plan.runDarcy) cfields.push_back({"velocity", 2, flow.vel});
  if (flow.k.anisotropic) cfields.push_back({"permeability_tensor", 3, flow.k.tensor});
  if (plan.mech) {
    // Stresses tension-positive; unsuffixed ones are total (sigma = sigma_eff - alpha p I).
    vfields.push_back({"displacement", 2, mech.result.vertexDisplacement});
    for (auto& f : StressFields(mech.result.cellStress, mech.result.cellPressure, o.mech.problem.alpha))
      cfields.push_back(std::move(f));
  }
  PetscCall(PetscLogEventBegin(Events().writeFields, 0, 0, 0, 0));
  PetscCall(WriteHdf5Xdmf(mesh, vfields, cfields, stage.path("fields.h5"), stage.path("fields.xmf"), "fields.h5"));
  PetscCall(PetscLogEventEnd(Events().writeFields, 0, 0, 0, 0));
  files.written.push_back("fields.xmf");
  files.written.push_back("fields.h5");
  PetscFunctionReturn(0);
}

// One ray of the profile: p and the mechanics columns (u_r from the cell's vertex displacements,
// linear; the cell's stress, rotated to polar components) at its points.
PetscErrorCode EvaluateRay(MPI_Comm comm, const Mesh& mesh, const RunOptions& o, const RunPlan& plan,
                           FlowState& flow, const MechanicsOutcome& mech, double angle, RayPoints& ray,
                           std::vector<double>& p, std::vector<std::vector<double>>& m) {
  PetscFunctionBeginUser;
  PetscCall(SampleRay(mesh, angle, o.out.profilePoints, ray));
  if (plan.runDarcy) {
    PetscCall(flow.darcy.evaluate(ray.xy, ray.cell, p));
  } else {
    p.assign(ray.r.size(), 0.0);
    for (size_t i = 0; i < p.size(); ++i)
      if (ray.cell[i] >= 0) p[i] = flow.thiem.pressure(ray.r[i]);
  }
  PetscCall(ReduceRayValues(comm, ray, p));
  m.assign(5, std::vector<double>(ray.r.size(), 0.0));
  if (!plan.mech) PetscFunctionReturn(0);
  const auto& u = mech.result.vertexDisplacement;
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
    for (int q = 0; q < 3; ++q) ux += w[q] * u[2 * vs[q]], uy += w[q] * u[2 * vs[q] + 1];
    const double cs = px / ray.r[i], sn = py / ray.r[i];
    const double* t = &mech.result.cellStress[3 * c];
    // The total stress with the pressure at the point (the p column), not the cell's mean: the
    // same field the column shows, and no O(h grad p) offset against the Thiem run.
    const double ap = o.mech.problem.alpha * p[i];
    const double rr = t[0] * cs * cs + t[1] * sn * sn + 2 * t[2] * sn * cs;
    const double tt = t[0] * sn * sn + t[1] * cs * cs - 2 * t[2] * sn * cs;
    m[0][i] = ux * cs + uy * sn, m[1][i] = rr - ap, m[2][i] = tt - ap, m[3][i] = rr, m[4][i] = tt;
  }
  for (auto& col : m) PetscCall(ReduceRayValues(comm, ray, col));
  PetscFunctionReturn(0);
}

// The radial profile (-output_profile): one ray, or the azimuthal average over rays at the
// midpoints of equal sectors of the domain's angle (the circles r = const lie inside the mesh:
// refused on square domains). Written on rank 0.
PetscErrorCode WriteProfile(MPI_Comm comm, const Mesh& mesh, const RunOptions& o, const RunPlan& plan,
                            FlowState& flow, const MechanicsOutcome& mech, const OutputStage& stage,
                            RunFiles& files) {
  PetscMPIInt rank;
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscCall(PetscLogEventBegin(Events().writeProfile, 0, 0, 0, 0));
  RayPoints ray;
  std::vector<double> p;
  std::vector<std::vector<double>> m;
  if (o.out.profileAverage == 0) {
    PetscCall(EvaluateRay(comm, mesh, o, plan, flow, mech, o.out.profileAngleDeg * M_PI / 180.0, ray, p, m));
  } else {
    const int n = o.out.profileAverage;
    for (int k = 0; k < n; ++k) {
      RayPoints rk;
      std::vector<double> pk;
      std::vector<std::vector<double>> mk;
      PetscCall(EvaluateRay(comm, mesh, o, plan, flow, mech, 2 * M_PI * mesh.geometry.sector * (k + 0.5) / n, rk, pk,
                            mk));
      if (k == 0) ray = rk, p.assign(pk.size(), 0.0), m.assign(mk.size(), std::vector<double>(pk.size(), 0.0));
      for (size_t i = 0; i < pk.size(); ++i) {
        if (k == 0) ray.r[i] = 0;
        ray.r[i] += rk.r[i] / n;  // the end points move inwards by a ray-dependent 1e-9 of the span or so
        p[i] += pk[i] / n;
        for (size_t j = 0; j < mk.size(); ++j) m[j][i] += mk[j][i] / n;
      }
    }
  }
  PetscErrorCode profileError = 0;  // written on rank 0: every rank must learn whether it worked
  if (rank == 0) {
    std::ostringstream csv;
    csv.precision(12);
    csv << (plan.mech ? "r,p,u_r,sigma_rr,sigma_tt,sigma_rr_eff,sigma_tt_eff\n" : "r,p\n");
    for (size_t i = 0; i < p.size(); ++i) {
      csv << ray.r[i] << "," << p[i];
      if (plan.mech)
        for (const auto& col : m) csv << "," << col[i];
      csv << "\n";
    }
    profileError = WriteTextFileAtomic(stage.path(o.out.profile), csv.str());
  }
  PetscCallMPI(MPI_Bcast(&profileError, 1, MPI_INT, 0, comm));
  PetscCheck(!profileError, comm, PETSC_ERR_FILE_WRITE, "cannot write the profile %s", stage.path(o.out.profile).c_str());
  files.written.push_back(o.out.profile);
  PetscCall(PetscLogEventEnd(Events().writeProfile, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

Json MeshJson(const Mesh& mesh) {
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
  return meshJson;
}

Json DarcyJson(const DarcyOptions& darcyOpts, const FlowState& flow) {
  const auto& info = flow.darcy.info();
  const auto& flux = flow.flux;
  Json darcyJson;
  darcyJson.set("degree", darcyOpts.degree)
      .set("P_w_Pa", darcyOpts.P_w)
      .set("P_o_Pa", darcyOpts.P_o)
      .set("mu_Pa_s", darcyOpts.mu)
      .set("unknowns", static_cast<long>(flow.darcy.globalDofs()))
      .set("ksp_type", info.kspType)
      .set("pc_type", info.pcType)
      .set("factor_package", info.factorPackage)
      .set("iterations", static_cast<long>(info.iterations))
      .set("converged_reason", KSPConvergedReasons[info.reason])
      .set("permeability", flow.k.description)
      .set("k_min_m2", flow.kMin)
      .set("k_max_m2", flow.kMax)
      .set("flow_rate_into_well_m2_per_s", flux.intoWell)
      .set("flow_rate_in_outer_m2_per_s", flux.inOuter)
      .set("flow_rate_in_prescribed_m2_per_s", flux.inNeumann)
      .set("net_flux_m2_per_s", flux.net)
      .set("mass_balance", flux.massBalance)
      .set("p_min_Pa", flow.pMin)
      .set("p_max_Pa", flow.pMax);
  return darcyJson;
}

Json MechanicsJson(const RunOptions& o, const MechanicsOutcome& mech) {
  const MechanicsResult& r = mech.result;
  Json m = r.json;
  const auto& pr = o.mech.problem;
  m.set("convention", pr.convention == analytic::TractionConvention::Total ? "total" : "effective")
      .set("pore_pressure", std::string(coupling::PoreFlowName(o.mech.flow)))
      .set("E_Pa", pr.material.E)
      .set("nu", pr.material.nu)
      .set("rho_kg_m3", pr.rho)
      .set("alpha", pr.alpha)
      .set("confinement_Pa", pr.confinement)
      .set("well_pressure_Pa", pr.wellPressure);
  m.set("wall_hoop_effective_stress_Pa", mech.wallHoop).set("profile_angle_deg", o.out.profileAngleDeg);
  if (r.reference != Reference::None) {
    Json e;
    e.set("reference", ReferenceName(r.reference))
        .set("u_l2_relative_error", r.uError)
        .set("hoop_effective_stress_l2_relative_error", r.hoopError)
        .set("wall_hoop_effective_stress_exact_Pa", mech.wallHoopExact)
        .set("wall_hoop_stress_relative_error", std::fabs(mech.wallHoop - mech.wallHoopExact) / std::fabs(mech.wallHoopExact));
    m.set("errors", e);
  }
  return m;
}

}  // namespace

PetscErrorCode WriteRunFiles(MPI_Comm comm, const Mesh& mesh, const RunOptions& o, const RunPlan& plan,
                             FlowState& flow, const MechanicsOutcome& mech, const OutputStage& stage,
                             RunFiles& files) {
  PetscFunctionBeginUser;
  PetscCall(WriteInputCopies(comm, o, stage, files));
  if (mesh.mshPath == stage.path("mesh.msh")) files.written.push_back("mesh.msh");
  for (const auto& f : mech.seriesFiles) files.written.push_back(f);
  if (o.out.fields) PetscCall(WriteFields(mesh, o, plan, flow, mech, stage, files));
  if (!o.out.profile.empty()) PetscCall(WriteProfile(comm, mesh, o, plan, flow, mech, stage, files));
  PetscFunctionReturn(0);
}

// summary.json (every figure of the run, the options in force, the files) and options.yaml (the
// options that reproduce it), on rank 0; every rank learns whether they were written.
PetscErrorCode WriteSummary(MPI_Comm comm, const Mesh& mesh, const RunOptions& o, const RunPlan& plan,
                            const FlowState& flow, const MechanicsOutcome& mech, const RunClock& clock,
                            const OutputStage& stage, const RunFiles& files) {
  PetscMPIInt rank, size;
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscCallMPI(MPI_Comm_size(comm, &size));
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
    Json timing;
    for (const auto& [name, seconds] : clock.stages.stages()) timing.set(name, seconds);
    timing.set("darcy_assembly", flow.assembly).set("darcy_linear_solve", flow.linear);
    Json summary;
    summary.set("case", o.out.caseName)
        .set("ranks", size)
        .set("versions", versions)
        .set("options", opts)
        .set("mesh", MeshJson(mesh));
    if (plan.runDarcy) summary.set("darcy", DarcyJson(o.darcy, flow));
    if (plan.mech) summary.set("mechanics", MechanicsJson(o, mech));
    if (flow.thiemScene) summary.set("thiem", flow.thiemJson);
    summary.set("wall_time_s", timing);
    Json fileJson;
    for (const auto& f : files.written) fileJson.set(f, stage.finalPath(f));
    summary.set("files", fileJson);
    PetscCall(WriteTextFileAtomic(stage.path("summary.json"), summary.str() + "\n"));
    PetscCall(WriteTextFileAtomic(stage.path("options.yaml"), OptionsYaml(options, files.inputCopies)));
    PetscFunctionReturn(0);
  }();
  PetscCallMPI(MPI_Bcast(&summaryError, 1, MPI_INT, 0, comm));
  PetscCheck(!summaryError, comm, PETSC_ERR_FILE_WRITE, "cannot write summary.json / options.yaml in %s",
             stage.path("").c_str());
  PetscFunctionReturn(0);
}

}  // namespace breakout
