// The breakout executable as a user meets it: -help, a successful run and its reproduction from
// the output folder, and bad input. Each bad input must give a clear message that names the
// option or file, a non-zero exit, and leave no output file behind.
#include <dirent.h>
#include <hdf5.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <regex>

#include "support.hpp"

using namespace breakout;
using namespace breakout::test;

namespace {

struct RunResult {
  int exitCode;
  std::string output;
};

std::string Env(const char* name, const char* fallback) {
  const char* v = std::getenv(name);
  return v ? v : fallback;
}

RunResult Breakout(const std::string& args) {
  const std::string cmd = Env("BREAKOUT_EXE", BREAKOUT_EXE_PATH) + " " + args + " 2>&1";
  RunResult r{-1, ""};
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf;
  while (fgets(buf.data(), buf.size(), p)) r.output += buf.data();
  const int status = pclose(p);
  r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : 128;
  return r;
}

std::string Source(const std::string& rel) { return Env("BREAKOUT_SOURCE", BREAKOUT_SOURCE_DIR) + "/" + rel; }

// Small, fast case: coarse annulus, no fields unless asked.
const std::string kBase = "-mesh_h_well 0.2 -mesh_h_outer 0.4 ";

// No output folder, and no staging folder beside it.
void ExpectNothingWritten(const std::string& dir) {
  EXPECT_FALSE(FileExists(dir)) << dir << " must not exist after a failed run";
  const auto slash = dir.find_last_of('/');
  const std::string parent = dir.substr(0, slash), leaf = dir.substr(slash + 1);
  if (DIR* d = opendir(parent.c_str())) {
    while (dirent* e = readdir(d))
      EXPECT_NE(std::string(e->d_name).rfind("." + leaf + ".partial", 0), 0u) << "staging folder left: " << e->d_name;
    closedir(d);
  }
}

void ExpectFailure(const std::string& name, const std::string& args, const std::string& message) {
  const std::string dir = TempDir() + "/cli-" + name;
  const RunResult r = Breakout(kBase + args + " -output_dir " + dir);
  EXPECT_NE(r.exitCode, 0) << name << ":\n" << r.output;
  EXPECT_TRUE(std::regex_search(r.output, std::regex(message))) << name << ": expected /" << message << "/ in:\n" << r.output;
  EXPECT_NE(r.output.find("breakout: error:"), std::string::npos) << name << ": one clear error line\n" << r.output;
  ExpectNothingWritten(dir);
}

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

std::string JsonValue(const std::string& json, const std::string& key) {
  std::smatch m;
  std::regex_search(json, m, std::regex("\"" + key + "\": ([^,\\n]+)"));
  return m.size() > 1 ? m[1].str() : "";
}

std::string ReadFile(const std::string& path) {
  std::ifstream f(path);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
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

TEST(Cli, EveryOptionIsDocumented) {
  const RunResult r = Breakout("-help");
  ASSERT_EQ(r.exitCode, 0);
  const std::string doc = ReadFile(Source("docs/options.md"));
  ASSERT_FALSE(doc.empty()) << "docs/options.md";
  const std::regex option("\\n\\s+-((mesh|darcy|output)_\\w+)");
  int count = 0;
  for (auto it = std::sregex_iterator(r.output.begin(), r.output.end(), option); it != std::sregex_iterator(); ++it) {
    ++count;
    EXPECT_NE(doc.find("`-" + (*it)[1].str() + "`"), std::string::npos)
        << "-" << (*it)[1] << " is missing from docs/options.md (regenerate: scripts/options_md.py)";
  }
  EXPECT_GT(count, 40);
}
