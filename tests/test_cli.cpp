// The breakout executable as a user meets it: -help, a successful run and its reproduction from
// the output folder, and bad input. Each bad input must give a clear message that names the
// option or file, a non-zero exit, and leave no output file behind.
#include <dirent.h>
#include <unistd.h>
#include <hdf5.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <regex>
#include <sstream>
#include <algorithm>

#include "physics/analytic/elasticity.hpp"
#include "cli_support.hpp"

using namespace breakout;
using namespace breakout::test;

namespace {

bool WriteCellDataset(const std::string& file, const std::vector<double>& values) {
  hid_t f = H5Fcreate(file.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (f < 0) return false;
  hid_t g = H5Gcreate2(f, "/cell_fields", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  hsize_t n = values.size();
  hid_t s = H5Screate_simple(1, &n, nullptr);
  hid_t d = H5Dcreate2(f, "/cell_fields/permeability", H5T_NATIVE_DOUBLE, s, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  const bool ok = H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) >= 0;
  H5Dclose(d), H5Sclose(s), H5Gclose(g), H5Fclose(f);
  return ok;
}

// Every DataItem of the XDMF file points at a dataset of fields.h5 with the stated dimensions, and
// the connectivity indexes existing vertices: what ParaView's XDMF reader needs.
void ExpectXdmfMatchesHdf5(const std::string& dir, const std::string& stem = "fields", int minItems = 5) {
  std::ifstream f(dir + "/" + stem + ".xmf");
  const std::string xmf((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  ASSERT_NE(xmf.find("<Xdmf Version=\"3.0\">"), std::string::npos);
  ASSERT_NE(xmf.find("TopologyType=\"Triangle\""), std::string::npos);
  hid_t h5 = H5Fopen((dir + "/" + stem + ".h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(h5, 0);
  const std::regex item("<DataItem Dimensions=\"([0-9 ]+)\"[^>]*>" + stem + "\\.h5:([^<]+)</DataItem>");
  int items = 0;
  for (auto it = std::sregex_iterator(xmf.begin(), xmf.end(), item); it != std::sregex_iterator(); ++it, ++items) {
    std::istringstream dims((*it)[1].str());
    std::vector<hsize_t> expected;
    for (hsize_t d; dims >> d;) expected.push_back(d);
    const std::string path = (*it)[2].str();
    ASSERT_GT(H5Lexists(h5, path.c_str(), H5P_DEFAULT), 0) << path;
    hid_t ds = H5Dopen2(h5, path.c_str(), H5P_DEFAULT), sp = H5Dget_space(ds);
    std::vector<hsize_t> actual(H5Sget_simple_extent_ndims(sp));
    H5Sget_simple_extent_dims(sp, actual.data(), nullptr);
    EXPECT_EQ(actual, expected) << path;
    H5Sclose(sp), H5Dclose(ds);
  }
  EXPECT_GE(items, minItems) << "topology, geometry and the fields";
  // Connectivity within [0, number of vertices).
  hid_t g = H5Dopen2(h5, "/geometry/vertices", H5P_DEFAULT), gs = H5Dget_space(g);
  hsize_t gd[2];
  H5Sget_simple_extent_dims(gs, gd, nullptr);
  hid_t t = H5Dopen2(h5, "/topology/cells", H5P_DEFAULT), ts = H5Dget_space(t);
  hsize_t td[2];
  H5Sget_simple_extent_dims(ts, td, nullptr);
  std::vector<long long> cells(td[0] * td[1]);
  H5Dread(t, H5T_NATIVE_LLONG, H5S_ALL, H5S_ALL, H5P_DEFAULT, cells.data());
  EXPECT_EQ(*std::min_element(cells.begin(), cells.end()), 0);
  EXPECT_EQ(*std::max_element(cells.begin(), cells.end()), static_cast<long long>(gd[0]) - 1);
  H5Sclose(ts), H5Dclose(t), H5Sclose(gs), H5Dclose(g), H5Fclose(h5);
}

std::vector<double> ReadDoubles(const std::string& file, const std::string& path) {
  std::vector<double> out;
  hid_t h5 = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (h5 < 0) return out;
  if (H5Lexists(h5, path.c_str(), H5P_DEFAULT) > 0) {
    hid_t ds = H5Dopen2(h5, path.c_str(), H5P_DEFAULT), sp = H5Dget_space(ds);
    out.resize(H5Sget_simple_extent_npoints(sp));
    H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data());
    H5Sclose(sp), H5Dclose(ds);
  }
  H5Fclose(h5);
  return out;
}

// Runs a case file (its path in the source tree) with more options into dir: the summary.json it
// wrote, or "" if the run did not exit 0 (a failure is recorded with the run's output).
std::string RunCase(const std::string& caseFile, const std::string& options, const std::string& dir) {
  const RunResult r = Breakout("-options_file " + Source(caseFile) + " " + options + " -output_dir " + dir);
  EXPECT_EQ(r.exitCode, 0) << r.output;
  return r.exitCode == 0 ? ReadFile(dir + "/summary.json") : "";
}

}  // namespace

TEST(Cli, HelpListsEveryOptionWithItsDefault) {
  const RunResult r = Breakout("-help");
  EXPECT_EQ(r.exitCode, 0) << r.output;
  for (const char* opt : {"-mesh_geometry", "-mesh_file", "-mesh_h_well", "-mesh_refine", "-mesh_label_well",
                          "-darcy_degree", "-darcy_P_w", "-darcy_k ", "-darcy_k_field", "-darcy_k_lognormal_sigma",
                          "-darcy_k_file", "-darcy_flux_label", "-output_dir", "-output_profile", "-output_case"})
    EXPECT_NE(r.output.find(opt), std::string::npos) << opt << " missing from -help";
  EXPECT_NE(r.output.find("-darcy_mu <0.001"), std::string::npos) << "defaults are shown";
}

TEST(Cli, RunWritesEverythingAndIsReproducibleFromItsOutputFolder) {
  const std::string dir = TempDir() + "/cli-run";
  const RunResult r = Breakout("-options_file " + Source("cases/thiem/thiem.yaml") + " " + kBase + "-output_dir " + dir);
  ASSERT_EQ(r.exitCode, 0) << r.output;
  for (const char* f : {"summary.json", "options.yaml", "mesh.msh", "fields.h5", "fields.xmf", "profile.csv"})
    EXPECT_TRUE(FileExists(dir + "/" + f)) << f;
  EXPECT_NE(r.output.find("There are no unused options"), std::string::npos) << "cases run with -options_left";
  const std::string summary = ReadFile(dir + "/summary.json");
  EXPECT_EQ(JsonValue(summary, "case"), "\"thiem\"");
  EXPECT_FALSE(JsonValue(summary, "l2_relative_error").empty());
  EXPECT_EQ(ReadFile(dir + "/profile.csv").rfind("r,p\n", 0), 0u) << "profile header";
  ExpectXdmfMatchesHdf5(dir);

  // Everything in force is in options.yaml: the same run again from there.
  const std::string again = TempDir() + "/cli-run-again";
  const RunResult r2 = Breakout("-options_file " + dir + "/options.yaml -output_dir " + again);
  ASSERT_EQ(r2.exitCode, 0) << r2.output;
  const std::string summary2 = ReadFile(again + "/summary.json");
  EXPECT_EQ(JsonValue(summary2, "flow_rate_into_well_m2_per_s"), JsonValue(summary, "flow_rate_into_well_m2_per_s"));
  EXPECT_EQ(JsonValue(summary2, "cells"), JsonValue(summary, "cells"));
}

TEST(CliBadInput, MissingMeshFile) {
  ExpectFailure("missing-mesh", "-mesh_file /nonexistent/rock.msh", "-mesh_file /nonexistent/rock.msh: no such file");
}

TEST(CliBadInput, GeoWithSyntaxError) {
  ExpectFailure("broken-geo", "-mesh_file " + Source("tests/data/broken.geo"), "broken.geo.*syntax error");
}

TEST(CliBadInput, RequiredLabelMissing) {
  ExpectFailure("missing-label", "-mesh_file " + Source("tests/data/two_rings.geo"),
                "no physical group 'well'.*borehole.*-mesh_label_well");
}

// Found by tests/fuzz: a damaged .msh crashed PETSc's reader, and extreme sizes aborted gmsh.
TEST(CliBadInput, DamagedMeshFileAndExtremeSizesEndInACleanError) {
  const std::string good = TempDir() + "/cli-damaged-source";
  ASSERT_EQ(Breakout("-options_file " + Source("cases/thiem/thiem.yaml") + " " + kBase + "-mesh_format msh22 "
                     "-mesh_binary -output_dir " + good).exitCode, 0);
  std::string msh = ReadFile(good + "/mesh.msh");
  ASSERT_GT(msh.size(), 2000u);
  const auto elements = msh.find("$Elements");
  ASSERT_NE(elements, std::string::npos);
  for (size_t i = elements + 40; i < elements + 200 && i < msh.size(); i += 7) msh[i] = static_cast<char>(msh[i] ^ 0x5a);
  const std::string damaged = TempDir() + "/damaged.msh";
  std::ofstream(damaged, std::ios::binary) << msh;
  ExpectFailure("damaged-msh", "-mesh_file " + damaged, "cannot read .*damaged.msh \\(-mesh_file\\)");
  ExpectFailure("h-tiny", "-mesh_h_well 1e-300", "-mesh_h_well 1e-300: the scene's mesh could have up to inf triangles");
  ExpectFailure("h-inf", "-mesh_h_outer inf", "-mesh_h_outer must be a finite length, got inf");
  ExpectFailure("h-huge", "-mesh_h_well 1e300", "the scene 'disc': gmsh stopped on signal 6 \\(Aborted\\)");
}

TEST(CliBadInput, AValueThatIsNotANumberNamesItsOption) {
  ExpectFailure("nan-word", "-mesh_h_well abc", "^breakout: error: -mesh_h_well abc: Input string abc has no numeric value");
  ExpectFailure("int-real", "-mesh_refine 1.5", "breakout: error: -mesh_refine 1.5: Input string 1.5 has no integer value");
  ExpectFailure("array-word", "-mech fdem -load_schedule 1,abc", "breakout: error: -load_schedule 1,abc: Input string abc");
  ExpectFailure("bool-word", "-output_fields maybe", "breakout: error: -output_fields maybe: Unknown logical value: maybe");
  ExpectFailure("factor-package", "-darcy_pc_factor_mat_solver_type petscx",
                "breakout: error: -darcy_pc_factor_mat_solver_type petscx: Could not locate solver type petscx");
  const RunResult r = Breakout(kBase + "-mesh_h_well abc -output_dir " + TempDir() + "/cli-nan-word-2");
  EXPECT_EQ(r.output.find("PETSC ERROR"), std::string::npos) << "one clear line, no traceback:\n" << r.output;
}

TEST(CliBadInput, GeoWithoutAPhysicalSurface) {
  const std::string geo = TempDir() + "/no-surface.geo";
  std::ofstream(geo) << "Point(1) = {0, 0, 0, 0.1}; Point(2) = {1, 0, 0, 0.1}; Point(3) = {0, 1, 0, 0.1};\n"
                        "Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 1}; Curve Loop(1) = {1, 2, 3};\n"
                        "Plane Surface(1) = {1}; Physical Curve(\"outer\") = {1, 2, 3};\n";
  ExpectFailure("no-surface", "-mesh_file " + geo, "no-surface.geo has no triangles \\(its highest elements are of "
                "dimension 1\\).*needs a Physical Surface");
}

TEST(CliBadInput, NonPositivePermeability) {
  ExpectFailure("negative-k", "-darcy_k -1e-13", "-darcy_k must be finite and > 0, got -1e-13");
  ExpectFailure("zero-k-layer", "-darcy_k_field layers -darcy_k_layer_bounds 0 -darcy_k_layer_values 1e-13,0",
                "-darcy_k_layer_values: entry 1 is 0");
}

TEST(CliBadInput, NaNInHdf5Field) {
  // Learn the cell count from a good run, then hand back a field with one NaN.
  const std::string good = TempDir() + "/cli-count";
  const RunResult r = Breakout(kBase + "-output_dir " + good + " -output_fields false");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const long cells = std::stol(JsonValue(ReadFile(good + "/summary.json"), "cells"));
  std::vector<double> k(cells, 1e-13);
  k[cells / 2] = NAN;
  const std::string file = TempDir() + "/nan.h5";
  ASSERT_TRUE(WriteCellDataset(file, k));
  ExpectFailure("nan-k", "-darcy_k_field hdf5 -darcy_k_file " + file,
                "permeability \\(-darcy_k_field hdf5\\) is nan\\.? in cell " + std::to_string(cells / 2));
}

TEST(CliBadInput, Hdf5FieldOfWrongLength) {
  const std::string file = TempDir() + "/short.h5";
  ASSERT_TRUE(WriteCellDataset(file, std::vector<double>(10, 1e-13)));
  ExpectFailure("short-k", "-darcy_k_field hdf5 -darcy_k_file " + file,
                "short.h5: /cell_fields/permeability has 10 values but the mesh has [0-9]+ cells");
  ExpectFailure("missing-k-file", "-darcy_k_field hdf5 -darcy_k_file /nonexistent/k.h5",
                "-darcy_k_file /nonexistent/k.h5: no such file");
}

TEST(CliBadInput, UnknownSolverName) {
  ExpectFailure("unknown-pc", "-darcy_pc_type nosuchpc", "PC type nosuchpc");
  ExpectFailure("unknown-ksp", "-darcy_ksp_type nosuchksp", "KSP type nosuchksp");
}

TEST(CliBadInput, InconsistentGeometry) {
  ExpectFailure("bad-geometry", "-mesh_R_w 4 -mesh_R_o 3", "-mesh_R_o \\(3\\.?\\) must exceed -mesh_R_w \\(4\\.?\\)");
  ExpectFailure("bad-scene", "-mesh_geometry hexagon", "hexagon for -mesh_geometry");
}

// Mechanics (-mech fdem on the quarter annulus): each bad value is refused with its option.
const std::string kFdem = "-mech fdem -mesh_geometry quarter_disc -load_rollers bottom:y,left:x -load_convention effective "
                          "-fdem_fracture_radius 0 ";

TEST(CliBadInput, MechanicsMaterial) {
  ExpectFailure("bad-E", kFdem + "-mech_E -1", "-mech_E must be > 0, got -1");
  ExpectFailure("bad-E0", kFdem + "-mech_E 0", "-mech_E must be > 0, got 0");
  ExpectFailure("bad-nu", kFdem + "-mech_nu 0.5", "-mech_nu must lie in \\(-1, 0.5\\), got 0.5");
  ExpectFailure("bad-nu-low", kFdem + "-mech_nu -1", "-mech_nu must lie in \\(-1, 0.5\\), got -1");
  ExpectFailure("bad-rho", kFdem + "-mech_rho 0", "-mech_rho must be > 0, got 0");
  ExpectFailure("bad-fe-nu", "-mech fe -mesh_geometry quarter_disc -load_rollers bottom:y,left:x -mech_nu 0.7",
                "-mech_nu must lie in \\(-1, 0.5\\), got 0.7");
}

TEST(CliBadInput, JointPenalties) {
  ExpectFailure("bad-pn", kFdem + "-fdem_pn -1", "-fdem_pn must be > 0, got -1");
  ExpectFailure("bad-pt", kFdem + "-fdem_pt 0", "-fdem_pt must be > 0, got 0");
}

// Fracture, contact, removal and staged loading: each bad value is refused with its option.
TEST(CliBadInput, FractureAndStagedLoading) {
  ExpectFailure("bad-law", kFdem + "-fdem_joint_law crumbly", "-fdem_joint_law crumbly is not a registered law");
  ExpectFailure("bad-GI", kFdem + "-fdem_GI 0", "-fdem_GI and -fdem_GII must be > 0, got 0\\.? and 30");
  ExpectFailure("bad-cohesion", kFdem + "-fdem_cohesion -1", "-fdem_cohesion must be > 0, got -1");
  ExpectFailure("bad-friction", kFdem + "-fdem_joint_friction -0.1", "-fdem_joint_friction must be >= 0, got -0.1");
  ExpectFailure("bad-contact-penalty", kFdem + "-fdem_contact_penalty -1", "-fdem_contact_penalty must be >= 0, got -1");
  ExpectFailure("bad-removal", kFdem + "-fdem_removal_diameter -1", "-fdem_removal_diameter must be >= 0, got -1");
  ExpectFailure("removal-without-zone", kFdem + "-fdem_removal_diameter 0.8",
                "-fdem_removal_diameter 0.8: only fracture-zone elements can be removed");
  ExpectFailure("static-fe-from-zero", kFdem + "-fdem_initial_state static_fe -load_ramp_time 1",
                "-fdem_initial_state static_fe starts from the equilibrium of the loads at t = 0: the load factor must "
                "be > 0 there");
  ExpectFailure("removal-above-hole", kFdem + "-fdem_fracture_radius 2 -fdem_removal_diameter 1.2",
                "-fdem_removal_diameter 1.2 m must be smaller than the hole's diameter 1\\.? m");
  ExpectFailure("bad-collapse", kFdem + "-fdem_collapse_solids 0", "-fdem_collapse_solids must lie in \\(0, 100\\], got 0");
  ExpectFailure("bad-stage-increase", kFdem + "-load_confinement 1e6 -load_staged -load_stage_increase 0",
                "-load_stage_increase must be > 0, got 0");
  ExpectFailure("bad-stage-first", kFdem + "-load_confinement 1e6 -load_staged -load_stage_first 2e6",
                "-load_stage_first 2e\\+06 is above -load_stage_max 1e\\+06");
  ExpectFailure("staged-and-ramp", kFdem + "-load_confinement 1e6 -load_staged -load_ramp_time 1",
                "give -load_staged or -load_ramp_time/-load_schedule, not both");
  ExpectFailure("onset-without-removal", kFdem + "-fdem_stop_at_onset",
                "-fdem_stop_at_onset needs a definition of produced to define the onset: -fdem_removal_diameter is 0\\.? "
                "and -fdem_produced is circle");
  ExpectFailure("bad-produced", kFdem + "-fdem_produced washed", "washed for -fdem_produced");
  ExpectFailure("solids-without-removal", kFdem + "-fdem_stop_at_solids 0.1",
                "-fdem_stop_at_solids 0.1 needs a definition of produced: -fdem_removal_diameter is 0\\.? and "
                "-fdem_produced is circle");
  ExpectFailure("bad-stop-solids", kFdem + "-fdem_produced transport -fdem_stop_at_solids -1",
                "-fdem_stop_at_solids must lie in \\[0, 100\\] \\(a share of the sample \\[%\\]; 0: never\\), got -1");
  ExpectFailure("pause-without-stages", kFdem + "-load_stage_transport_pause",
                "-load_stage_transport_pause pauses the staged ramp while a fragment travels to the hole: it needs "
                "-load_staged");
  ExpectFailure("circle-without-diameter", kFdem + "-fdem_produced circle",
                "-fdem_produced circle needs the circle: -fdem_removal_diameter is 0");
  ExpectFailure("transport-without-zone", kFdem + "-fdem_joint_law munjiza-mixed -fdem_produced transport",
                "-fdem_produced transport: only fracture-zone elements can come loose, and -fdem_fracture_radius is 0");
  ExpectFailure("transport-and-circle", kFdem + "-fdem_joint_law munjiza-mixed -fdem_produced transport "
                "-fdem_removal_diameter 0.5",
                "-fdem_removal_diameter 0.5 is the removal circle, the other definition of produced: -fdem_produced "
                "transport does not use it");
  ExpectFailure("transport-without-hole", "-options_file " + Source("cases/ucs/ucs.yaml") + " -mesh_h 10e-3 "
                "-fdem_produced transport",
                "-fdem_produced transport needs a hole \\(-mesh_geometry rectangle has none\\)");
  ExpectFailure("bad-seed", kFdem + "-fdem_perturb_seed -3", "-fdem_perturb_seed must be >= 0, got -3");
  ExpectFailure("speed-log-without-fracture", kFdem + "-fdem_speed_log",
                "-fdem_speed_log writes a row per row of solids.csv, which only a run that counts fracture writes");
  ExpectFailure("bad-growth", kFdem + "-fdem_joint_law munjiza-mixed -fdem_fracture_radius 0 -fdem_zone_growth 1.5",
                "-fdem_zone_growth must lie in \\[0, 1\\) .*got 1.5");
  ExpectFailure("growth-elastic", kFdem + "-fdem_fracture_radius 0 -fdem_zone_growth 0.3",
                "-fdem_zone_growth 0.3 needs a breaking joint law \\(-fdem_joint_law munjiza-mixed\\)");
  ExpectFailure("growth-ts", kFdem + "-fdem_joint_law munjiza-mixed -fdem_fracture_radius 0 -fdem_zone_growth 0.3 "
                "-fdem_ts basicsymplectic", "-fdem_zone_growth 0.3 runs with breakout's own time stepper \\(-fdem_ts cd\\)");
  ExpectFailure("growth-relax", kFdem + "-fdem_joint_law munjiza-mixed -fdem_fracture_radius 0 -fdem_zone_growth 0.3 "
                "-fdem_zone_growth_relax_steps -2", "-fdem_zone_growth_relax_steps must be >= 0, got -2");
  ExpectFailure("bad-perturb-size", kFdem + "-fdem_perturb_seed 1 -fdem_perturb_size 0.01",
                "-fdem_perturb_size must lie in \\(0, 1e-3\\) .*got 0.01");
}

TEST(CliBadInput, DegenerateElementAtTheStart) {
  ExpectFailure("degenerate", "-mech fdem -darcy_P_o 0 -mesh_file " + Source("tests/data/degenerate.msh"),
                "element 2 is inverted or degenerate at the start: nodes \\(0, 0\\), \\(0.5, 0\\), \\(1, 0\\)");
}

TEST(CliBadInput, TimeStepAboveTheCriticalStep) {
  ExpectFailure("dt-above", kFdem + "-fdem_dt 1e-3",
                "-fdem_dt 0.001 s is above the critical time step [0-9.e-]+ s .*use at most [0-9.e-]+ s.*-fdem_dt_override");
}

// Forced past the limit, the run becomes unstable: stopped with the step and the element.
TEST(CliBadInput, UnstableRunNamesStepAndElement) {
  ExpectFailure("unstable", kFdem + "-fdem_dt 1e-3 -fdem_dt_override",
                "FDEM step [0-9]+ \\(t = [0-9.e-]+ s\\): element [0-9]+ at \\([-0-9.e]+, [-0-9.e]+\\) "
                "(inverted|has NaN or Inf values)");
}

TEST(CliBadInput, LoadOnAMissingLabel) {
  // 'foo' is the user's own name, given to -load_rollers: there is no -mesh_label_foo to offer.
  ExpectFailure("missing-roller", kFdem + "-load_rollers foo:x",
                "no physical group 'foo'.*Name one of them in the option that asked for it");
  ExpectFailure("bad-roller", kFdem + "-load_rollers bottom:z", "-load_rollers: 'bottom:z' is not label:x or label:y");
  ExpectFailure("bad-velocity", kFdem + "-load_velocity top:y:abc", "-load_velocity: 'top:y:abc'");
}

// The report's field well (6.1) before failure, the case file as it is: a 40 D square under the
// far-field stresses, explicit FDEM. The hoop stress at the wall on the x axis must be within 2 %
// of Kirsch's 3 sigma_max - sigma_min (the finite square and the O(h^2) wall strain).
TEST(Cli, KirschCaseHoopStressAtTheWall) {
  const std::string dir = TempDir() + "/cli-kirsch";
  const std::string summary = RunCase("cases/kirsch/kirsch.yaml", "", dir);
  ASSERT_FALSE(summary.empty());
  std::smatch m;
  ASSERT_TRUE(std::regex_search(summary, m, std::regex("\"wall_hoop_stress_relative_error\": ([0-9.eE+-]+)"))) << summary;
  const double error = std::stod(m[1]);
  EXPECT_LT(error, 0.02);
  ASSERT_TRUE(std::regex_search(summary, m, std::regex("\"wall_hoop_effective_stress_Pa\": ([0-9.eE+-]+)")));
  EXPECT_NEAR(std::stod(m[1]), -(3 * 25.51e6 - 12.76e6), 0.02 * (3 * 25.51e6 - 12.76e6));
  PetscPrintf(PETSC_COMM_WORLD, "Kirsch case (40 D square, FDEM): wall hoop stress %.5g Pa, relative error %.3e\n",
              std::stod(m[1]), error);

  // The time series: a snapshot at step 0, every 1000 steps (-output_series_every's default) and
  // at the end, at increasing times; its XDMF points at datasets that exist, and its last state is
  // the state of fields.h5 (bonded: one node per vertex, so the largest |u| components agree).
  ExpectXdmfMatchesHdf5(dir, "series", 2 + 13 * 2);
  const std::string xmf = ReadFile(dir + "/series.xmf");
  const std::regex time("<Time Value=\"([0-9.eE+-]+)\"/>");
  std::vector<double> times;
  for (auto it = std::sregex_iterator(xmf.begin(), xmf.end(), time); it != std::sregex_iterator(); ++it)
    times.push_back(std::stod((*it)[1]));
  const long steps = std::stol(JsonValue(summary, "steps"));
  ASSERT_EQ(times.size(), static_cast<size_t>(1 + (steps + 999) / 1000)) << "snapshots at 0, 1000, ..., and the end";
  EXPECT_EQ(times[0], 0.0);
  EXPECT_TRUE(std::is_sorted(times.begin(), times.end()) && std::adjacent_find(times.begin(), times.end()) == times.end());
  EXPECT_NEAR(times.back(), std::stod(JsonValue(summary, "time_s")), 1e-12);
  auto maxAbs = [](const std::vector<double>& v) {
    double m = 0;
    for (double x : v) m = std::max(m, std::fabs(x));
    return m;
  };
  const double uLast = maxAbs(ReadDoubles(dir + "/series.h5",
                                          "/steps/" + std::to_string(times.size() - 1) + "/vertex_fields/displacement"));
  const double uFinal = maxAbs(ReadDoubles(dir + "/fields.h5", "/vertex_fields/displacement"));
  EXPECT_GT(uFinal, 0);
  EXPECT_NEAR(uLast, uFinal, 1e-12 * uFinal);
  EXPECT_EQ(maxAbs(ReadDoubles(dir + "/series.h5", "/steps/0/vertex_fields/displacement")), 0.0);
  // series.csv: one row per snapshot; the last meets the stop rule's out-of-balance tolerance,
  // and the energy balance (external work = damping + stored) closes within the 2 % the issue
  // asks of fracture runs (here, with no fracture, it is a check of the bookkeeping).
  std::istringstream csv(ReadFile(dir + "/series.csv"));
  std::string line, header, last;
  std::getline(csv, header);
  int rows = 0;
  while (std::getline(csv, line)) ++rows, last = line;
  EXPECT_EQ(rows, static_cast<int>(times.size()));
  const auto names = SplitString(header, ','), values = SplitString(last, ',');
  ASSERT_EQ(names.size(), values.size());
  auto column = [&](const std::string& name) {
    const auto it = std::find(names.begin(), names.end(), name);
    return it == names.end() ? NAN : std::stod(values[it - names.begin()]);
  };
  EXPECT_LT(column("out_of_balance"), 1e-6);
  EXPECT_LT(column("energy_balance_error"), 0.02);
  EXPECT_GT(column("damping_J"), 0.0);
}

TEST(Cli, EveryOptionIsDocumented) {
  const RunResult r = Breakout("-help");
  ASSERT_EQ(r.exitCode, 0);
  const std::string doc = ReadFile(Source("docs/options.md"));
  ASSERT_FALSE(doc.empty()) << "docs/options.md";
  const std::regex option("\\n\\s+-((mesh|darcy|output|mech|load|fdem|couple|checkpoint|restart|unused|quiet)(_\\w+)?)[ :<]");
  int count = 0;
  for (auto it = std::sregex_iterator(r.output.begin(), r.output.end(), option); it != std::sregex_iterator(); ++it) {
    ++count;
    EXPECT_NE(doc.find("`-" + (*it)[1].str() + "`"), std::string::npos)
        << "-" << (*it)[1] << " is missing from docs/options.md (regenerate: scripts/options_md.py)";
  }
  EXPECT_GT(count, 80);
}

// The same case on two ranks writes the same fields, in the same (file) order.
TEST(Cli, TwoRanksWriteTheSameOutputAsOne) {
  const std::string one = TempDir() + "/cli-np1", two = TempDir() + "/cli-np2";
  const std::string args = " -options_file " + Source("cases/heterogeneous/heterogeneous.yaml") + " " + kBase;
  const RunResult r1 = Breakout(args + "-output_dir " + one);
  ASSERT_EQ(r1.exitCode, 0) << r1.output;
  // This test process is an MPI singleton: its OMPI_/PMIX_ variables would confuse a nested mpiexec.
  std::string clean = "env";
  for (char** e = environ; *e; ++e) {
    const std::string kv = *e, name = kv.substr(0, kv.find('='));
    if ((name.rfind("OMPI_", 0) == 0 || name.rfind("PMIX_", 0) == 0) && name.rfind("OMPI_ALLOW_RUN_AS_ROOT", 0) != 0)
      clean += " -u " + name;
  }
  const std::string cmd = clean + " " + std::string(MPIEXEC_PATH) + " --allow-run-as-root --oversubscribe -n 2 " +
                          Env("BREAKOUT_EXE", BREAKOUT_EXE_PATH) + args + "-output_dir " + two + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  ASSERT_TRUE(p);
  std::string out;
  std::array<char, 4096> buf;
  while (fgets(buf.data(), buf.size(), p)) out += buf.data();
  ASSERT_EQ(pclose(p), 0) << out;
  ASSERT_NE(out.find("on 2 ranks"), std::string::npos) << out;
  auto read = [](const std::string& file, const char* path) {
    std::vector<double> v;
    hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    if (f < 0) return v;
    hid_t d = H5Dopen2(f, path, H5P_DEFAULT), s = H5Dget_space(d);
    v.resize(H5Sget_simple_extent_npoints(s));
    H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
    H5Sclose(s), H5Dclose(d), H5Fclose(f);
    return v;
  };
  for (const char* path : {"/geometry/vertices", "/vertex_fields/p", "/cell_fields/permeability"}) {
    const auto a = read(one + "/fields.h5", path), b = read(two + "/fields.h5", path);
    ASSERT_EQ(a.size(), b.size()) << path;
    ASSERT_FALSE(a.empty()) << path;
    double scale = 0, diff = 0;
    for (size_t i = 0; i < a.size(); ++i) scale = std::max(scale, std::fabs(a[i])), diff = std::max(diff, std::fabs(a[i] - b[i]));
    EXPECT_LE(diff, 1e-12 * scale) << path;
  }
  const std::string s1 = ReadFile(one + "/summary.json"), s2 = ReadFile(two + "/summary.json");
  EXPECT_NEAR(std::stod(JsonValue(s2, "flow_rate_into_well_m2_per_s")) / std::stod(JsonValue(s1, "flow_rate_into_well_m2_per_s")),
              1.0, 1e-12);
  EXPECT_EQ(JsonValue(s2, "ranks"), "2");
}

// The profile of case c (FDEM, 75 mm) against the exact poroelastic cylinder: the single ray at
// 45 degrees and the azimuthal average over 16 rays. The P1 stress is constant per cell, so along a
// ray it scatters by O(h |grad s|) around the exact curve; averaging over angles removes the
// scatter of uncorrelated cells and must not do worse than one ray. Both are bounded by the mesh's
// L2 error of the hoop stress (summary.json) times a factor 2 for pointwise against L2 sampling.
TEST(Cli, AzimuthalAverageProfileFollowsTheExactSolution) {
  analytic::PoroCylinder exact;  // report 3.5 rock, case c, effective convention
  exact.m.E = 4.7e9;
  exact.m.nu = 0.26;
  exact.flow.R_w = 0.5, exact.flow.R_o = 3.0, exact.flow.P_w = 0, exact.flow.P_o = 1e6;
  exact.S_c = 1e6;
  double rms[2], uMax[2], hoopL2 = 0;
  for (int avg = 0; avg < 2; ++avg) {
    const std::string dir = TempDir() + "/cli-profile-" + std::to_string(avg);
    const RunResult r = Breakout("-options_file " + Source("cases/poro-cylinder/c.yaml") + " -output_series_every 0 " +
                                 (avg ? "-output_profile_average 16 " : "") + "-output_dir " + dir);
    ASSERT_EQ(r.exitCode, 0) << r.output;
    hoopL2 = std::stod(JsonValue(ReadFile(dir + "/summary.json"), "hoop_effective_stress_l2_relative_error"));
    std::istringstream csv(ReadFile(dir + "/profile.csv"));
    std::string line;
    std::getline(csv, line);
    ASSERT_EQ(line, "r,p,u_r,sigma_rr,sigma_tt,sigma_rr_eff,sigma_tt_eff");
    double e2 = 0, n2 = 0, ue = 0;
    int rows = 0;
    while (std::getline(csv, line)) {
      std::vector<double> v;
      for (const auto& x : SplitString(line, ',')) v.push_back(std::stod(x));
      ASSERT_EQ(v.size(), 7u);
      const double want = exact.effectiveStress(v[0]).tt;
      e2 += (v[6] - want) * (v[6] - want), n2 += want * want;
      ue = std::max(ue, std::fabs(v[2] - exact.u_r(v[0])) / std::fabs(exact.u_r(v[0])));
      EXPECT_NEAR(v[1], exact.flow.pressure(v[0]), 1e-6 * exact.flow.P_o);
      ++rows;
    }
    EXPECT_EQ(rows, 101);
    rms[avg] = std::sqrt(e2 / n2), uMax[avg] = ue;
  }
  PetscPrintf(PETSC_COMM_WORLD, "case c profile against the exact solution: sigma_tt_eff RMS relative error %.3e (ray "
              "at 45 deg), %.3e (average of 16 rays); max u_r error %.3e, %.3e; hoop L2 error of the mesh %.3e\n",
              rms[0], rms[1], uMax[0], uMax[1], hoopL2);
  EXPECT_LT(rms[1], 2 * hoopL2);
  EXPECT_LT(rms[0], 2 * hoopL2);
  EXPECT_LE(rms[1], rms[0]);
  EXPECT_LT(uMax[1], 1e-2);
}

TEST(Cli, AzimuthalAverageIsRefusedOnASquare) {
  const RunResult r = Breakout("-options_file " + Source("cases/kirsch/kirsch.yaml") +
                               " -output_profile_average 8 -output_dir " + TempDir() + "/cli-avg-square");
  EXPECT_NE(r.exitCode, 0);
  EXPECT_NE(r.output.find("-output_profile_average 8"), std::string::npos) << r.output;
}

// Solid specimens (no hole): bad sizes are refused with the option and the value, and so is what
// needs the hole or the well.
TEST(CliBadInput, SolidSpecimenValues) {
  ExpectFailure("bad-width", "-mesh_geometry rectangle -mesh_width 0", "-mesh_width must be > 0, got 0");
  ExpectFailure("bad-width-neg", "-mesh_geometry rectangle -mesh_width -0.05", "-mesh_width must be > 0, got -0.05");
  ExpectFailure("bad-height", "-mesh_geometry rectangle -mesh_height 0", "-mesh_height must be > 0, got 0");
  ExpectFailure("bad-platen-0", "-mesh_geometry solid_disc -mesh_platen_angle 0",
                "-mesh_platen_angle must lie in \\(0, 90\\) degrees, got 0");
  ExpectFailure("bad-platen-90", "-mesh_geometry solid_disc -mesh_platen_angle 90",
                "-mesh_platen_angle must lie in \\(0, 90\\) degrees, got 90");
  ExpectFailure("bad-platen-neg", "-mesh_geometry solid_disc -mesh_platen_angle -5",
                "-mesh_platen_angle must lie in \\(0, 90\\) degrees, got -5");
  ExpectFailure("bad-h", "-mesh_geometry rectangle -mesh_h -0.001", "-mesh_h must be >= 0 .*got -0.001");
  ExpectFailure("bad-disc-R", "-mesh_geometry solid_disc -mesh_R_o 0",
                "-mesh_R_o must be > 0 for -mesh_geometry solid_disc, got 0");
}

TEST(CliBadInput, WhatNeedsAHoleIsRefusedOnASolidSpecimen) {
  ExpectFailure("solid-flow", "-mesh_geometry rectangle",
                "-mesh_geometry rectangle is a solid specimen.*-darcy_P_w \\(0\\.?\\) must equal -darcy_P_o \\(1e\\+06\\)");
  ExpectFailure("solid-profile", "-mesh_geometry solid_disc -darcy_P_o 0 -output_profile p.csv",
                "-output_profile p.csv: the profile ray .*-mesh_geometry solid_disc is a solid specimen with no hole");
  ExpectFailure("solid-average", "-mesh_geometry solid_disc -darcy_P_o 0 -output_profile_average 8",
                "-output_profile_average 8");
  ExpectFailure("solid-flux", "-mesh_geometry rectangle -darcy_P_o 0 -darcy_flux_label top -darcy_flux 1e-6",
                "-darcy_flux_label top: -mesh_geometry rectangle is a solid specimen with no well");
  ExpectFailure("solid-darcy-once", "-mesh_geometry rectangle -darcy_P_o 0 -mech fe -couple_flow darcy_once",
                "-couple_flow darcy_once: -mesh_geometry rectangle is a solid specimen");
  ExpectFailure("solid-kirsch", "-mesh_geometry rectangle -darcy_P_o 0 -mech fe -load_outer far_field",
                "-load_outer far_field: .*-mesh_geometry rectangle is a solid specimen");
  ExpectFailure("solid-well-pressure", "-mesh_geometry solid_disc -darcy_P_o 0 -mech fdem -load_well_pressure 1e6",
                "-load_well_pressure 1e\\+06: -mesh_geometry solid_disc is a solid specimen with no well");
  ExpectFailure("solid-transport-pause",
                "-mesh_geometry solid_disc -darcy_P_o 0 -mech fdem -load_confinement 1e6 -load_staged "
                "-load_stage_transport_pause",
                "-load_stage_transport_pause pauses the staged ramp while a fragment travels to the hole: this scene "
                "has no hole");
}

// A solid specimen without mechanics: no Darcy solve (p = P_o on the whole boundary and no well
// give the uniform P_o), the mesh, the fields and the summary with the specimen's geometry.
TEST(Cli, SolidSpecimenRunsWithAUniformPorePressure) {
  struct Case {
    std::string name, args;
    double area, p;
  };
  const double R = 0.025;
  for (const Case& c : {Case{"rectangle", "-mesh_geometry rectangle -darcy_P_o 0", 0.05 * 0.1, 0.0},
                        Case{"solid_disc", "-mesh_geometry solid_disc -mesh_R_o 0.025 -darcy_P_o 1e5 -darcy_P_w 1e5",
                             M_PI * R * R, 1e5}}) {
    const std::string dir = TempDir() + "/cli-solid-" + c.name;
    const RunResult r = Breakout(c.args + " -output_dir " + dir);
    ASSERT_EQ(r.exitCode, 0) << c.name << "\n" << r.output;
    EXPECT_EQ(r.output.find("darcy:"), std::string::npos) << c.name << ": no Darcy solve\n" << r.output;
    const std::string summary = ReadFile(dir + "/summary.json");
    EXPECT_EQ(JsonValue(summary, "geometry"), "\"" + c.name + "\"");
    EXPECT_EQ(JsonValue(summary, "R_w_m"), "") << "no hole radius";
    EXPECT_EQ(JsonValue(summary, "unknowns"), "") << "no Darcy block";
    EXPECT_EQ(JsonValue(summary, "h_m"), c.name == "rectangle" ? "0.0025" : "0.00125") << "the specimen height / 40";
    if (c.name == "rectangle") {
      EXPECT_EQ(JsonValue(summary, "width_m"), "0.05");
      EXPECT_EQ(JsonValue(summary, "height_m"), "0.1");
      EXPECT_NEAR(std::stod(JsonValue(summary, "area_m2")), c.area, 1e-12 * c.area);
    } else {
      EXPECT_EQ(JsonValue(summary, "platen_half_angle_deg"), "5");
      EXPECT_NEAR(std::stod(JsonValue(summary, "area_m2")), c.area, c.area * (1.0 / 20) * (1.0 / 20) / 6);
    }
    const auto p = ReadDoubles(dir + "/fields.h5", "/vertex_fields/p");
    ASSERT_FALSE(p.empty());
    for (double v : p) ASSERT_EQ(v, c.p) << c.name << ": uniform pore pressure (no NaN at the centre)";
    ExpectXdmfMatchesHdf5(dir, "fields", 4);  // topology, geometry, p, permeability
  }
}

// The UCS calibration scene (cases/ucs) on a coarse mesh (H/20): the emergent strength (the peak
// stress through the held bottom platen: what the specimen transmits; the driven top platen also
// pushes against the local damping's drag on the failing region after the onset) lies within the issue's 25 % of Mohr-Coulomb's 2 c cos(phi)/(1 - sin(phi)) = 10.25 MPa for the
// Table 3.2.3.1 rock, the specimen softens after the peak (the last stress below 80 % of the
// peak), the driven platen's peak is within 15 % of the held one's and the energy balance closes
// within 2 %.
TEST(Cli, UcsSceneFailsNearTheMohrCoulombStrength) {
  const std::string dir = TempDir() + "/cli-ucs";
  const std::string summary = RunCase("cases/ucs/ucs.yaml",
                                      "-mesh_h 5e-3 -output_series_every 0 -fdem_monitor_seconds 0", dir);
  ASSERT_FALSE(summary.empty());
  const double top = std::stod(JsonValue(summary, "peak_platen_stress_Pa_top"));
  const double ucs = std::stod(JsonValue(summary, "peak_platen_stress_Pa_bottom"));
  const double bottom = std::stod(JsonValue(summary, "peak_platen_stress_Pa_bottom"));
  const double phi = std::atan(0.39), mohrCoulomb = 2 * 3.5e6 * std::cos(phi) / (1 - std::sin(phi));
  std::istringstream csv(ReadFile(dir + "/platens.csv"));
  std::string line, last;
  while (std::getline(csv, line))
    if (line.find(",top,") != std::string::npos) last = line;
  ASSERT_FALSE(last.empty());
  const double final = std::stod(last.substr(last.rfind(',') + 1));
  const double error = std::stod(JsonValue(summary, "relative_error"));
  PetscPrintf(PETSC_COMM_WORLD, "UCS (H/20): peak through the held platen %.4g MPa, Mohr-Coulomb %.4g MPa (%+.1f %%); "
              "peaks top %.4g, bottom %.4g MPa; final %.3g MPa; energy balance %.2e\n", ucs / 1e6, mohrCoulomb / 1e6,
              100 * (ucs / mohrCoulomb - 1), top / 1e6, bottom / 1e6, final / 1e6, error);
  EXPECT_NEAR(ucs, mohrCoulomb, 0.25 * mohrCoulomb);
  EXPECT_NEAR(bottom, top, 0.15 * top);
  EXPECT_LT(final, 0.8 * top);
  EXPECT_LT(error, 0.02);
}

// Brazilian test (cases/brazilian: D = 0.2 m = 2.8 l_ch, edges along the loaded diameter), here on
// D/20: the tensile strength 2P/(pi D) from the held platen's peak load within the issue's 20 %
// of f_t, and the energy balance closed. Run to 14 ms (the case's 16 ms less the tail: the peak
// comes at about 11 ms).
TEST(Cli, BrazilianSceneSplitsNearTheTensileStrength) {
  const std::string dir = TempDir() + "/cli-brazilian";
  const std::string summary = RunCase("cases/brazilian/brazilian.yaml",
                                      "-mesh_h 0.01 -fdem_max_time 14e-3 -output_series_every 0 -fdem_monitor_seconds 0",
                                      dir);
  ASSERT_FALSE(summary.empty());
  const double P = std::stod(JsonValue(summary, "peak_platen_force_N_per_m_bottom"));
  const double D = 0.2, ft = 0.81e6, strength = 2 * P / (M_PI * D);
  const double error = std::stod(JsonValue(summary, "relative_error"));
  PetscPrintf(PETSC_COMM_WORLD, "Brazilian (D 0.2 m, D/20): 2P/(pi D) %.4g MPa against f_t %.4g MPa (%+.1f %%); "
              "energy balance %.2e\n", strength / 1e6, ft / 1e6, 100 * (strength / ft - 1), error);
  EXPECT_NEAR(strength, ft, 0.2 * ft);
  EXPECT_LT(error, 0.02);
}

// Triaxial (plane-strain biaxial) compression: the UCS specimen with sigma_3 = 2 MPa on its sides
// (cases/triaxial). The peak axial stress through the held platen must lie within 25 % of
// Mohr-Coulomb's sigma_1 = UCS + sigma_3 (1 + sin phi)/(1 - sin phi) (the UCS scene's tolerance),
// above the UCS (confinement strengthens), with the energy balance closed. H/20, run to 1.3x the
// peak strain.
TEST(Cli, TriaxialSceneFailsNearTheMohrCoulombPeak) {
  const std::string dir = TempDir() + "/cli-triaxial";
  const std::string summary = RunCase("cases/triaxial/triaxial.yaml",
                                      "-mesh_h 5e-3 -fdem_max_time 8e-3 -output_series_every 0 -fdem_monitor_seconds 0",
                                      dir);
  ASSERT_FALSE(summary.empty());
  const double peak = std::stod(JsonValue(summary, "peak_platen_stress_Pa_bottom"));
  const double phi = std::atan(0.39), s3 = 2e6;
  const double ucs = 2 * 3.5e6 * std::cos(phi) / (1 - std::sin(phi));
  const double mohrCoulomb = ucs + s3 * (1 + std::sin(phi)) / (1 - std::sin(phi));
  const double error = std::stod(JsonValue(summary, "relative_error"));
  PetscPrintf(PETSC_COMM_WORLD, "triaxial (H/20, sigma_3 2 MPa): peak through the held platen %.4g MPa, Mohr-Coulomb "
              "%.4g MPa (%+.1f %%); energy balance %.2e\n", peak / 1e6, mohrCoulomb / 1e6,
              100 * (peak / mohrCoulomb - 1), error);
  EXPECT_NEAR(peak, mohrCoulomb, 0.25 * mohrCoulomb);
  EXPECT_GT(peak, 1.1 * ucs) << "the confinement must raise the peak above the UCS";
  EXPECT_LT(error, 0.02);
}

// The field well (report 6.1, cases/field-well) before failure: the full 40 D square under the
// far-field stresses (pure traction: the static FE start pins the rigid-body modes), started from
// the static FE equilibrium (-fdem_initial_state static_fe) with intact (elastic) joints, coarse
// (10 mm at the hole), run for 2.5 transits of the fracture zone while the joints take their load.
// sigma_tt at the wall on the x axis within the issue's 3 % of Kirsch's 3 sigma_y - sigma_x; the
// energy balance, whose initial term is the FE state's stored energy, closed.
TEST(Cli, FieldWellElasticStageMatchesKirsch) {
  const std::string dir = TempDir() + "/cli-field-well";
  const std::string summary = RunCase("cases/field-well/field-well.yaml",
                                      "-mesh_h_well 0.01 -fdem_joint_law elastic -load_schedule 0,1,1,1 "
                                      "-fdem_max_time 3e-4 -output_series_every 0 -fdem_monitor_seconds 0", dir);
  ASSERT_FALSE(summary.empty());
  EXPECT_EQ(JsonValue(summary, "initial_state"), "\"static_fe\"");
  const double wall = std::stod(JsonValue(summary, "wall_hoop_effective_stress_Pa"));
  const double kirsch = -(3 * 25.51e6 - 12.76e6);
  const double balance = std::stod(JsonValue(summary, "relative_error"));
  PetscPrintf(PETSC_COMM_WORLD, "field well, elastic stage (10 mm): wall hoop %.5g MPa, Kirsch %.5g MPa (%+.2f %%); "
              "energy balance %.2e\n", wall / 1e6, kirsch / 1e6, 100 * (wall / kirsch - 1), balance);
  EXPECT_NEAR(wall, kirsch, 0.03 * std::fabs(kirsch));
  EXPECT_LT(balance, 1e-3);
}

// The field well's breakout (report 6.1, cases/field-well), coarse (10 mm at the hole): from the
// static FE equilibrium at 1.4 times the in-situ stresses (started from 1.35 and ramped to 1.55,
// this mesh's wall does not break; from 1.4 its first joints break in the start transient), the
// far field rises at about the case's rate, 15 % per ms, to 1.55 times at 1 ms. The wall breaks on the sigma_min azimuth, where Kirsch's hoop stress is largest: the
// breakout's axial mean azimuth within the issue's 15 deg of the x axis (0 mod 180), its spread
// narrower than a uniform ring's, its depth inside the fracture zone; no energy created.
TEST(Cli, FieldWellBreaksOutOnTheMinimumStressAzimuth) {
  const std::string dir = TempDir() + "/cli-field-well-breakout";
  const RunResult r = Breakout("-options_file " + Source("cases/field-well/field-well.yaml") +
                               " -mesh_h_well 0.01 -load_schedule 0,1.4,1e-3,1.55 -fdem_max_time 1e-3"
                               " -output_series_every 0 -fdem_monitor_seconds 0 -output_dir " + dir);
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const std::string summary = ReadFile(dir + "/summary.json");
  ASSERT_FALSE(JsonValue(summary, "breakout_azimuth_deg").empty()) << "nothing broke:\n" << r.output;
  const double azimuth = std::stod(JsonValue(summary, "breakout_azimuth_deg"));
  const double spread = std::stod(JsonValue(summary, "breakout_spread_deg"));
  const double depth = std::stod(JsonValue(summary, "breakout_depth_m"));
  const long elements = std::stol(JsonValue(summary, "breakout_elements"));
  const double firstBreak = std::stod(JsonValue(summary, "first_break_load_factor"));
  const double balance = std::stod(JsonValue(summary, "relative_error"));
  PetscPrintf(PETSC_COMM_WORLD, "field well breakout (10 mm): %ld elements, azimuth %.1f deg, spread %.1f deg, depth "
              "%.3g m; first break at load factor %.3g; energy balance %.2e\n", elements, azimuth, spread, depth,
              firstBreak, balance);
  EXPECT_GE(elements, 10);
  EXPECT_LE(std::fabs(azimuth), 15.0) << "the breakout must centre on the sigma_min (x) azimuth";
  EXPECT_LT(spread, 30.0) << "two lobes, not a ring (a uniform ring has no defined axial mean)";
  EXPECT_GT(depth, 0.0);
  EXPECT_LT(depth, 0.2 - 0.1) << "inside the fracture zone";
  EXPECT_LT(balance, 0.02);
}

// The TWC scene itself (cases/twc), small and fast: 4 mm at the hole, to 12 ms (the staged ramp
// reaches about 10 MPa). The invariants of a solids-production run: production starts (onset
// printed and in summary.json, at a confinement within the staged range), elements are removed
// only with their centroid inside the removal circle d_r/2 = 8 mm, the solids and the confinement
// in solids.csv never decrease, and the energy balance closes within the issue's 2 %.
TEST(Cli, TwcSmallRunKeepsTheSolidsProductionInvariants) {
  const std::string dir = TempDir() + "/cli-twc-small";
  const std::string run = "-options_file " + Source("cases/twc/twc.yaml") +
                          " -mesh_h_well 4e-3 -mesh_h_outer 8e-3 -fdem_max_time 1.2e-2 -output_series_every 0"
                          " -fdem_monitor_seconds 0 -fdem_produced circle -fdem_removal_diameter 16e-3";
  const RunResult r = Breakout(run + " -output_dir " + dir);
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const std::string summary = ReadFile(dir + "/summary.json");
  ASSERT_FALSE(JsonValue(summary, "onset_confinement_Pa").empty()) << "no production:\n" << r.output;
  const double onset = std::stod(JsonValue(summary, "onset_confinement_Pa"));
  const long removed = std::stol(JsonValue(summary, "removed_elements"));
  const double rMax = std::stod(JsonValue(summary, "removed_centroid_radius_max_m"));
  const double balance = std::stod(JsonValue(summary, "relative_error"));
  EXPECT_NE(r.output.find("onset of solids production"), std::string::npos);
  EXPECT_GT(onset, 0.0);
  EXPECT_LE(onset, 11.5e6);
  EXPECT_GE(removed, 1);
  EXPECT_LT(rMax, 0.5 * 16e-3) << "an element was removed outside the removal circle";
  EXPECT_EQ(JsonValue(summary, "produced_definition"), "\"circle\"");
  // The transport onset measured beside it: an element reaching the circle (d_r/2 < R_w) is a
  // fragment (or part of one) in the hole, so the census, every check, saw one no later.
  ASSERT_FALSE(JsonValue(summary, "first_in_hole_time_s").empty()) << "the transport onset is measured beside it";
  EXPECT_LE(std::stod(JsonValue(summary, "first_in_hole_time_s")), std::stod(JsonValue(summary, "onset_time_s")));
  // ... and a fragment was cut loose no later than one was in the hole (the census sees it loose
  // at the check it enters, at the latest).
  ASSERT_FALSE(JsonValue(summary, "first_loose_time_s").empty());
  EXPECT_LE(std::stod(JsonValue(summary, "first_loose_time_s")), std::stod(JsonValue(summary, "first_in_hole_time_s")));
  EXPECT_LT(balance, 0.02);
  // The case's zone grows with the failure (docs/prediction.md): it grew, and damage never
  // reached its edge.
  EXPECT_GT(std::stol(JsonValue(summary, "zone_elements_joined")), 0);
  EXPECT_TRUE(JsonValue(summary, "zone_edge_damage_load_factor").empty()) << r.output;
  EXPECT_EQ(r.output.find("damage reached the fracture zone's edge"), std::string::npos);
  std::istringstream csv(ReadFile(dir + "/solids.csv"));
  std::string line;
  ASSERT_TRUE(std::getline(csv, line));
  EXPECT_EQ(line.rfind("t_s,confinement_Pa,removed_elements,removed_area_m2,solids_percent", 0), 0u) << line;
  double lastSolids = 0, lastConfinement = 0;
  int rows = 0;
  while (std::getline(csv, line)) {
    std::vector<double> v;
    std::istringstream row(line);
    for (std::string cell; std::getline(row, cell, ',');) v.push_back(std::stod(cell));
    ASSERT_GE(v.size(), 5u);
    EXPECT_GE(v[4], lastSolids) << "solids decreased: " << line;
    EXPECT_GE(v[1], lastConfinement * (1 - 1e-12)) << "confinement decreased: " << line;
    lastSolids = v[4], lastConfinement = v[1], ++rows;
  }
  EXPECT_GT(rows, 5);
  EXPECT_GT(lastSolids, 0.0);
  PetscPrintf(PETSC_COMM_WORLD, "TWC small (4 mm): onset %.4g MPa, %ld removed (solids %.3g %%, centroids within %.4g m), "
              "energy balance %.2e, %d solids rows\n", onset / 1e6, removed, lastSolids, rMax, balance, rows);

  // The same run ended at its onset (-fdem_stop_at_onset, for the ensembles of bench/
  // stagger_ensemble.py): the trajectory up to the onset is the same, so the onset is the same to
  // the printed digit, and the run ends on the check that found it.
  const RunResult stop = Breakout(run + " -fdem_stop_at_onset -output_dir " + dir + "-stop");
  ASSERT_EQ(stop.exitCode, 0) << stop.output;
  const std::string stopped = ReadFile(dir + "-stop/summary.json");
  EXPECT_EQ(JsonValue(stopped, "onset_confinement_Pa"), JsonValue(summary, "onset_confinement_Pa"));
  EXPECT_EQ(JsonValue(stopped, "stopped_at_onset"), "true");
  EXPECT_EQ(JsonValue(summary, "stopped_at_onset"), "false");
  EXPECT_EQ(std::stod(JsonValue(stopped, "time_s")), std::stod(JsonValue(stopped, "onset_time_s")));
  EXPECT_GE(std::stol(JsonValue(stopped, "removed_elements")), 1);
  EXPECT_LT(std::stod(JsonValue(stopped, "relative_error")), 0.02);

  // An ensemble member (-fdem_perturb_seed 1: every node displaced by up to 1e-9 of the shortest
  // edge). On this 4 mm mesh the onset is not chaotic (six members scatter by 0.24 %,
  // docs/coupling.md), so a member stays within the 2 % of the stagger's acceptance; its
  // perturbation is reported, and it starts from its own tiny strain energy, which the balance books.
  const RunResult member = Breakout(run + " -fdem_stop_at_onset -fdem_perturb_seed 1 -output_dir " + dir + "-seed1");
  ASSERT_EQ(member.exitCode, 0) << member.output;
  const std::string seeded = ReadFile(dir + "-seed1/summary.json");
  ASSERT_FALSE(JsonValue(seeded, "onset_confinement_Pa").empty()) << member.output;
  const double memberOnset = std::stod(JsonValue(seeded, "onset_confinement_Pa"));
  const double minEdge = std::stod(JsonValue(seeded, "min_edge_m")), moved = std::stod(JsonValue(seeded, "perturbation_m"));
  EXPECT_EQ(JsonValue(seeded, "perturb_seed"), "1");
  EXPECT_GT(moved, 0.5e-9 * minEdge);
  EXPECT_LE(moved, 1e-9 * minEdge * (1 + 1e-9));
  EXPECT_NE(memberOnset, onset) << "the perturbation changed nothing";
  EXPECT_LT(std::fabs(memberOnset - onset), 0.02 * onset);
  EXPECT_LT(std::stod(JsonValue(seeded, "relative_error")), 0.02);
  PetscPrintf(PETSC_COMM_WORLD, "TWC small, stopped at the onset: %s Pa; member 1 (moved %.3g m): %.4g MPa (%+.2f %%)\n",
              JsonValue(stopped, "onset_confinement_Pa").c_str(), moved, memberOnset / 1e6,
              100 * (memberOnset - onset) / onset);
}

// The same small TWC with the case's definition of produced, transport (-fdem_produced transport,
// physics/fdem/fragments.hpp): production starts, every removal is a whole fragment cut loose from
// the rock with half of its area in the hole (the removed elements are the produced fragments'),
// solids.csv ends on the summary's count, and the energy balance closes. The circle's run (above)
// reports the transport onset beside its own.
TEST(Cli, TwcSmallRunByTransportRemovesWholeFragmentsInTheHole) {
  const std::string dir = TempDir() + "/cli-twc-transport";
  const RunResult r = Breakout("-options_file " + Source("cases/twc/twc.yaml") +
                               " -mesh_h_well 4e-3 -mesh_h_outer 8e-3 -fdem_max_time 1.2e-2 -output_series_every 0"
                               " -fdem_monitor_seconds 0 -output_dir " + dir);  // the case's definition
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const std::string summary = ReadFile(dir + "/summary.json");
  EXPECT_EQ(JsonValue(summary, "produced_definition"), "\"transport\"");
  ASSERT_FALSE(JsonValue(summary, "onset_confinement_Pa").empty()) << "no production:\n" << r.output;
  const long fragments = std::stol(JsonValue(summary, "fragments_produced"));
  const long removed = std::stol(JsonValue(summary, "removed_elements"));
  EXPECT_GE(fragments, 1);
  EXPECT_EQ(removed, std::stol(JsonValue(summary, "fragment_elements_produced")));
  EXPECT_LT(std::stod(JsonValue(summary, "relative_error")), 0.02);
  // The case's transport pause (-load_stage_transport_pause): the ramp waited while the first
  // fragment cut loose travelled into the hole, so it was produced at the confinement that cut it
  // loose, a travel time later (on this mesh 0.65 ms, within one hold time).
  ASSERT_FALSE(JsonValue(summary, "first_loose_confinement_Pa").empty());
  EXPECT_EQ(JsonValue(summary, "first_loose_confinement_Pa"), JsonValue(summary, "onset_confinement_Pa"));
  EXPECT_GT(std::stod(JsonValue(summary, "onset_time_s")), std::stod(JsonValue(summary, "first_loose_time_s")) + 1e-4);
  std::istringstream csv(ReadFile(dir + "/solids.csv"));
  std::string line;
  ASSERT_TRUE(std::getline(csv, line));
  ASSERT_NE(line.find(",loose_fragments,loose_area_m2,in_hole_area_m2,produced_fragments"), std::string::npos) << line;
  long last = 0;
  std::vector<std::pair<double, double>> produced;  // (confinement, solids %) row by row
  while (std::getline(csv, line)) {
    last = std::stol(line.substr(line.rfind(',') + 1));
    std::istringstream row(line);
    std::vector<double> v;
    for (std::string cell; std::getline(row, cell, ',');) v.push_back(std::stod(cell));
    produced.emplace_back(v.at(1), v.at(4));
  }
  EXPECT_EQ(last, fragments) << "the last row of solids.csv and summary.json disagree";

  // The same run ended once the solids pass a share between the first two levels solids.csv
  // reached (below the first if there is one; -fdem_stop_at_solids, the onset read at a produced
  // mass): the trajectory up to there is the same, so it stops at the confinement of the first row
  // at that level. Between levels, not at one: the CSV's 9 digits may round a level either way.
  std::vector<double> levels;
  for (const auto& row : produced)
    if (row.second > 0 && (levels.empty() || row.second > levels.back())) levels.push_back(row.second);
  ASSERT_FALSE(levels.empty());
  const double share = levels.size() > 1 ? 0.5 * (levels[0] + levels[1]) : 0.5 * levels[0];
  double expected = NAN;
  for (const auto& [confinement, solids] : produced)
    if (solids >= share) { expected = confinement; break; }
  ASSERT_FALSE(std::isnan(expected));
  char shareText[32];
  std::snprintf(shareText, sizeof shareText, "%.17g", share);
  const RunResult stop = Breakout("-options_file " + Source("cases/twc/twc.yaml") +
                                  " -mesh_h_well 4e-3 -mesh_h_outer 8e-3 -fdem_max_time 1.2e-2 -output_series_every 0"
                                  " -fdem_monitor_seconds 0 -fdem_stop_at_solids " + std::string(shareText) + " -output_dir " +
                                  dir + "-solids");
  ASSERT_EQ(stop.exitCode, 0) << stop.output;
  const std::string stopped = ReadFile(dir + "-solids/summary.json");
  EXPECT_EQ(JsonValue(stopped, "stopped_at_solids"), "true");
  EXPECT_EQ(JsonValue(summary, "stopped_at_solids"), "false");
  EXPECT_GE(std::stod(JsonValue(stopped, "solids_percent")), share);
  EXPECT_NEAR(std::stod(JsonValue(stopped, "stop_solids_confinement_Pa")), expected, 1e-9 * expected);
  EXPECT_EQ(JsonValue(stopped, "onset_confinement_Pa"), JsonValue(summary, "onset_confinement_Pa"));
  EXPECT_LT(std::stod(JsonValue(stopped, "time_s")), std::stod(JsonValue(summary, "time_s")));
  PetscPrintf(PETSC_COMM_WORLD, "TWC small by transport: onset %.4g MPa, %ld fragments (%ld elements) produced, %s "
              "loose at the end\n", std::stod(JsonValue(summary, "onset_confinement_Pa")) / 1e6, fragments, removed,
              JsonValue(summary, "loose_fragments").c_str());
}

// The staged confinement (the TWC procedure, -load_staged) on a coarse TWC disc with intact
// joints (nothing breaks, nothing is removed): ramp to the first level, then +10 % per stage up to
// the last: 2, 2.2, 2.42, 2.662 MPa, four stages; solids.csv's confinement never decreases and ends
// at the last level; the run ends by itself (stages_done) with its energy balance closed.
TEST(Cli, StagedConfinementRaisesTenPercentPerStageToTheLastLevel) {
  const std::string dir = TempDir() + "/cli-staged";
  const RunResult r = Breakout("-options_file " + Source("cases/twc/twc.yaml") +
                               " -mesh_h_well 6e-3 -mesh_h_outer 8e-3 -fdem_joint_law elastic -fdem_zone_growth 0"
                               " -fdem_fracture_radius 25e-3 -load_stage_first 2e6"
                               " -load_stage_max 2.662e6 -output_series_every 0 -fdem_monitor_seconds 0 -output_dir " +
                               dir);
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const std::string summary = ReadFile(dir + "/summary.json");
  EXPECT_EQ(JsonValue(summary, "stages"), "4");
  EXPECT_EQ(JsonValue(summary, "stages_done"), "true");
  EXPECT_NEAR(std::stod(JsonValue(summary, "final_confinement_Pa")), 2.662e6, 1e-6 * 2.662e6);
  EXPECT_LT(std::stod(JsonValue(summary, "relative_error")), 0.02);
  std::istringstream csv(ReadFile(dir + "/solids.csv"));
  std::string line;
  std::getline(csv, line);
  ASSERT_EQ(line.substr(0, 16), "t_s,confinement_");
  double previous = -1, last = 0;
  int rows = 0;
  while (std::getline(csv, line)) {
    const auto v = SplitString(line, ',');
    const double confinement = std::stod(v[1]);
    EXPECT_GE(confinement, previous - 1e-9 * std::fabs(previous)) << line;
    EXPECT_EQ(std::stod(v[4]), 0.0) << "no solids with intact joints";
    previous = last = confinement;
    ++rows;
  }
  EXPECT_GT(rows, 4);
  EXPECT_NEAR(last, 2.662e6, 1e-6 * 2.662e6);
}

// Two-way coupling, homogeneous k and nothing breaking (report 3.5 case c, the FDEM to
// equilibrium): the permeability never changes, so the run keeps its first Darcy solve (no
// re-solve), and its u_r and sigma_tt profiles differ from the analytic-Thiem run's only by the
// Darcy discretization of the seepage force: within the issue's 0.5 % of the profile's largest
// value (measured: u_r 1.0e-4, sigma_tt_eff 1.2e-4, sigma_tt 2.3e-4 on the 75 mm mesh).
TEST(Cli, TwoWayDarcyWithoutFractureMatchesTheThiemRun) {
  std::vector<std::vector<double>> profile[2];
  for (int two = 0; two < 2; ++two) {
    const std::string dir = TempDir() + "/cli-twoway-" + std::to_string(two);
    const RunResult r = Breakout("-options_file " + Source("cases/poro-cylinder/c.yaml") + " -output_series_every 0 " +
                                 (two ? "-couple_flow darcy " : "-couple_flow thiem ") + "-output_dir " + dir);
    ASSERT_EQ(r.exitCode, 0) << r.output;
    if (two) {
      EXPECT_EQ(JsonValue(ReadFile(dir + "/summary.json"), "resolves"), "0") << r.output;
      EXPECT_NE(r.output.find("pore pressure Darcy (two-way, staggered)"), std::string::npos) << r.output;
    }
    std::istringstream csv(ReadFile(dir + "/profile.csv"));
    std::string line;
    std::getline(csv, line);
    ASSERT_EQ(line, "r,p,u_r,sigma_rr,sigma_tt,sigma_rr_eff,sigma_tt_eff");
    while (std::getline(csv, line)) {
      std::vector<double> v;
      for (const auto& x : SplitString(line, ',')) v.push_back(std::stod(x));
      profile[two].push_back(v);
    }
  }
  ASSERT_EQ(profile[0].size(), profile[1].size());
  for (int col : {2, 4, 6}) {
    double diff = 0, scale = 0;
    for (size_t i = 0; i < profile[0].size(); ++i)
      diff = std::max(diff, std::fabs(profile[1][i][col] - profile[0][i][col])), scale = std::max(scale, std::fabs(profile[0][i][col]));
    PetscPrintf(PETSC_COMM_WORLD, "two-way Darcy against Thiem, column %d: largest difference %.3e of the largest value\n",
                col, diff / scale);
    EXPECT_LT(diff, 5e-3 * scale) << "column " << col;
  }
}

TEST(CliBadInput, CouplingOptionsAreChecked) {
  ExpectFailure("couple-k-change", "-couple_k_change 0", "-couple_k_change must be > 0 .*got 0");
  ExpectFailure("couple-interval", "-couple_interval -5", "-couple_interval must be > 0 \\(steps\\), got -5");
  ExpectFailure("couple-k-max", "-couple_k_max -1e-9", "-couple_k_max must be >= 0 .*got -1e-09");
  ExpectFailure("couple-flux-well", "-mech fdem -couple_flow darcy -darcy_flux_label well -darcy_flux 1e-6",
                "-couple_flow darcy with -couple_cavity: .*-darcy_flux_label well makes 'well' an inflow boundary");
  ExpectFailure("couple-fe", "-mech fe -couple_flow darcy", "-couple_flow darcy is the two-way coupling of an FDEM run: it needs -mech fdem");
  ExpectFailure("couple-p2", "-mech fdem -couple_flow darcy -darcy_degree 2", "-couple_flow darcy needs -darcy_degree 1");
  ExpectFailure("couple-solid", "-mesh_geometry rectangle -darcy_P_o 0 -mech fdem -couple_flow darcy",
                "-couple_flow darcy: -mesh_geometry rectangle is a solid specimen");
}

// The stagger's convergence on the small TWC (4 mm, to 12 ms, cracks opening: the cubic law
// re-solves the flow hundreds of times): halving the re-solve interval moves the onset by less
// than the issue's 2 % (measured 0.06-0.16 %; docs/coupling.md, with the tightly coupled run at 0.2 %).
// Each run's flow balances to the direct solver's precision at the end.
TEST(Cli, TwoWayTwcOnsetConvergesInTheReSolveInterval) {
  double onset[2];
  for (int half = 0; half < 2; ++half) {
    const std::string dir = TempDir() + "/cli-twc-twoway-" + std::to_string(half);
    const RunResult r = Breakout("-options_file " + Source("cases/twc/twc.yaml") +
                                 " -mesh_h_well 4e-3 -mesh_h_outer 8e-3 -fdem_max_time 1.2e-2 -output_series_every 0"
                                 " -fdem_monitor_seconds 0 -couple_flow darcy -couple_interval " +
                                 (half ? "25" : "50") + " -output_dir " + dir);
    ASSERT_EQ(r.exitCode, 0) << r.output;
    const std::string summary = ReadFile(dir + "/summary.json");
    ASSERT_FALSE(JsonValue(summary, "onset_confinement_Pa").empty()) << "no production:\n" << r.output;
    onset[half] = std::stod(JsonValue(summary, "onset_confinement_Pa"));
    EXPECT_GT(std::stol(JsonValue(summary, "resolves")), 50) << "the cracks' permeability never re-solved the flow";
    EXPECT_LT(std::stod(JsonValue(summary, "mass_balance")), 1e-10);
    EXPECT_LT(std::stod(JsonValue(summary, "relative_error")), 0.02) << "energy balance";
  }
  PetscPrintf(PETSC_COMM_WORLD, "TWC 4 mm two-way: onset %.4g MPa (interval 50), %.4g MPa (interval 25): %.2f %%\n",
              onset[0] / 1e6, onset[1] / 1e6, 100 * std::fabs(onset[1] - onset[0]) / onset[0]);
  EXPECT_LT(std::fabs(onset[1] - onset[0]), 0.02 * onset[0]);
}
