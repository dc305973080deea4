// What a run must never do to a user (issue 15): delete or overwrite a file it did not write,
// run on with an option nobody read, or give the mechanics a pore pressure that belongs to
// another geometry.
#include <hdf5.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <sstream>
#include <thread>

#include "breakout/options_check.hpp"
#include "breakout/output_stage.hpp"
#include "cli_support.hpp"

using namespace breakout;
using namespace breakout::test;

namespace {

void WriteText(const std::string& path, const std::string& text) {
  std::ofstream f(path);
  f << text;
}

std::string ThiemRun(const std::string& dir) {
  return "-options_file " + Source("cases/thiem/thiem.yaml") + " " + kBase + "-output_dir " + dir;
}

}  // namespace

TEST(CliOutputFolder, AFolderWithTheUsersFilesIsRefusedAndKeepsThem) {
  const std::string dir = TempDir() + "/safety-users-folder";
  MakeDirs(dir);
  WriteText(dir + "/thesis.tex", "my thesis\n");
  const RunResult r = Breakout(ThiemRun(dir));
  EXPECT_NE(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("breakout: error: -output_dir " + dir + " holds files that breakout did not write (thesis.tex)"),
            std::string::npos)
      << r.output;
  EXPECT_EQ(r.output.find("mesh:"), std::string::npos) << "refused before any work:\n" << r.output;
  EXPECT_EQ(ReadFile(dir + "/thesis.tex"), "my thesis\n");
  bool recognised = true;
  OutputFolderFiles(dir, recognised);
  EXPECT_FALSE(recognised);
}

TEST(CliOutputFolder, AnEarlierOutputIsReplacedWhole) {
  const std::string dir = TempDir() + "/safety-replaced";
  ASSERT_EQ(Breakout(ThiemRun(dir)).exitCode, 0);
  ASSERT_TRUE(FileExists(dir + "/profile.csv"));
  bool recognised = false;
  auto files = OutputFolderFiles(dir, recognised);
  EXPECT_TRUE(recognised);
  EXPECT_NE(std::find(files.begin(), files.end(), "summary.json"), files.end());
  // A plot script's figure, registered as scripts/plotsave.py does.
  WriteText(dir + "/profile.png", "png");
  std::ofstream(dir + "/" + kOutputManifest, std::ios::app) << "profile.png\n";
  // The second run writes no profile: nothing of the first may survive beside its files.
  const RunResult r = Breakout(ThiemRun(dir) + " -output_profile_points 2 -output_fields false");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_FALSE(FileExists(dir + "/fields.h5")) << "the earlier run's file is gone";
  EXPECT_FALSE(FileExists(dir + "/profile.png")) << "the registered figure went with it";
  EXPECT_TRUE(FileExists(dir + "/summary.json"));
  EXPECT_EQ(OutputFolderRefusal(dir, ""), "") << "and the new folder is breakout's";
  // An earlier output that gained a file of the user's is refused, and the file stays.
  WriteText(dir + "/notes.txt", "mine\n");
  const RunResult again = Breakout(ThiemRun(dir));
  EXPECT_NE(again.exitCode, 0);
  EXPECT_NE(again.output.find("also holds files breakout did not write (notes.txt)"), std::string::npos) << again.output;
  EXPECT_EQ(ReadFile(dir + "/notes.txt"), "mine\n");
  EXPECT_TRUE(FileExists(dir + "/summary.json")) << "the refused run leaves the earlier output as it was";
}

TEST(CliOutputFolder, AnOlderVersionsOutputIsRecognisedByItsSummary) {
  const std::string dir = TempDir() + "/safety-legacy";
  ASSERT_EQ(Breakout(ThiemRun(dir)).exitCode, 0);
  ASSERT_EQ(unlink((dir + "/" + kOutputManifest).c_str()), 0);  // as an older version left it
  WriteText(dir + "/profile.png", "png");                       // and its plot script, beside its data
  EXPECT_EQ(OutputFolderRefusal(dir, ""), "");
  WriteText(dir + "/solids.png", "png");  // a figure without its data (solids.csv) is not taken for breakout's
  EXPECT_NE(OutputFolderRefusal(dir, "").find("also holds files breakout did not write (solids.png)"), std::string::npos);
  ASSERT_EQ(unlink((dir + "/solids.png").c_str()), 0);
  EXPECT_EQ(Breakout(ThiemRun(dir)).exitCode, 0);
  EXPECT_FALSE(FileExists(dir + "/profile.png"));
}

TEST(CliOutputFolder, TheRootTheWorkingFolderTheHomeAndTheSourceTreeAreRefused) {
  // The rule itself, on paths a test must never hand to a run.
  const std::string source = TempDir() + "/safety-source";  // stands for the tree (which holds the cwd here)
  MakeDirs(source);
  EXPECT_NE(OutputFolderRefusal("/", source).find("is the root folder"), std::string::npos);
  EXPECT_NE(OutputFolderRefusal(source + "/", source).find("is breakout's source tree"), std::string::npos);
  EXPECT_NE(OutputFolderRefusal(source + "/../safety-source/..", source).find("a folder that contains breakout's source tree"),
            std::string::npos);
  EXPECT_NE(OutputFolderRefusal(Source(""), BREAKOUT_SOURCE_DIR), "") << "the real tree";
  EXPECT_NE(OutputFolderRefusal(".", "").find("is the current directory"), std::string::npos);
  EXPECT_NE(OutputFolderRefusal("..", "").find("contains the current directory"), std::string::npos);
  EXPECT_EQ(OutputFolderRefusal(source + "/output/twc", source), "") << "a folder inside the tree is fine";

  // The executable, in a folder of the test's own: `.` and the home folder, each with a canary.
  const std::string work = TempDir() + "/safety-cwd", home = TempDir() + "/safety-home";
  MakeDirs(work), MakeDirs(home);
  WriteText(work + "/canary", "1"), WriteText(home + "/canary", "1");
  const std::string exe = Env("BREAKOUT_EXE", BREAKOUT_EXE_PATH), thiem = Source("cases/thiem/thiem.yaml");
  for (const auto& [where, dir, expected] :
       {std::tuple<std::string, std::string, std::string>{work, ".", "is the current directory"},
        {work, work, "is the current directory"},
        {work, home, "is the home folder"},
        {work, work + "/..", "contains the current directory"}}) {
    const std::string cmd = "cd " + where + " && HOME=" + home + " " + exe + " -options_file " + thiem + " " + kBase +
                            "-output_dir " + dir + " 2>&1";
    std::string out;
    FILE* p = popen(cmd.c_str(), "r");
    ASSERT_TRUE(p);
    std::array<char, 4096> buf;
    while (fgets(buf.data(), buf.size(), p)) out += buf.data();
    const int status = pclose(p);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) != 0) << dir << ":\n" << out;
    const std::string named = dir == work + "/.." ? TempDir() : dir;  // the message names the folder meant
    EXPECT_NE(out.find("breakout: error: -output_dir " + named + " " + (expected[0] == 'c' ? "is a folder that " : "") +
                       expected),
              std::string::npos)
        << out;
  }
  EXPECT_EQ(ReadFile(work + "/canary"), "1");
  EXPECT_EQ(ReadFile(home + "/canary"), "1");
}

TEST(CliOutputFolder, AKilledRunsStagingFolderIsCleanedByTheNextRun) {
  const std::string parent = TempDir() + "/safety-killed", dir = parent + "/twc";
  MakeDirs(parent);
  // A run that takes longer than a second, killed (SIGKILL: nothing of its own cleans up).
  const std::string exe = Env("BREAKOUT_EXE", BREAKOUT_EXE_PATH);
  const std::string cmd = exe + " -options_file " + Source("cases/twc/twc.yaml") +
                          " -mesh_h_well 4e-3 -mesh_h_outer 8e-3 -fdem_monitor_seconds 0 -output_dir " + dir +
                          " > /dev/null 2>&1 & echo $!";
  FILE* p = popen(cmd.c_str(), "r");
  ASSERT_TRUE(p);
  long pid = 0;
  ASSERT_EQ(fscanf(p, "%ld", &pid), 1);
  pclose(p);
  const std::string staging = parent + "/.twc.partial-" + std::to_string(pid);
  for (int i = 0; i < 300 && !FileExists(staging + "/mesh.msh"); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_TRUE(FileExists(staging + "/mesh.msh")) << "the run has started writing";
  ASSERT_EQ(kill(static_cast<pid_t>(pid), SIGKILL), 0);
  for (int i = 0; i < 200 && kill(static_cast<pid_t>(pid), 0) == 0; ++i)  // reaped by the shell's init
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_TRUE(FileExists(staging)) << "a killed run leaves its staging folder";
  ASSERT_FALSE(FileExists(dir));

  const RunResult r = Breakout(ThiemRun(dir));
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("output: removed the staging folder " + staging + " of run " + std::to_string(pid)),
            std::string::npos)
      << r.output;
  EXPECT_FALSE(FileExists(staging));
  EXPECT_TRUE(FileExists(dir + "/summary.json"));
}

TEST(CliOptions, ATypoStopsTheRunBeforeMeshingAndNamesTheClosestOption) {
  const std::string dir = TempDir() + "/safety-typo";
  for (const auto& [typo, expected] : {std::pair<std::string, std::string>{"-load_bogus 3", "-load_bogus 3: no such option (the nearest registered option is -load_"},
                                       {"-load_p_outer 1e6", "-load_p_outer 1e6: no such option, did you mean -load_outer?"}}) {
    // Before meshing: no "mesh:" line (a wall-clock bound here failed on a loaded machine; speed is
    // the benchmarks' business).
    const RunResult r = Breakout(ThiemRun(dir) + " " + typo);
    EXPECT_NE(r.exitCode, 0) << r.output;
    EXPECT_NE(r.output.find("breakout: error: " + expected), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("mesh:"), std::string::npos) << "stopped before meshing:\n" << r.output;
    ExpectNothingWritten(dir);
  }
  // The switch lets the run go on, and the option is still named.
  const RunResult warned = Breakout(ThiemRun(dir) + " -load_bogus 3 -unused_options warn");
  EXPECT_EQ(warned.exitCode, 0) << warned.output;
  EXPECT_NE(warned.output.find("breakout: warning: an option that nothing read"), std::string::npos) << warned.output;
  EXPECT_NE(warned.output.find("-load_bogus 3: no such option"), std::string::npos) << warned.output;
  EXPECT_TRUE(FileExists(dir + "/summary.json"));
  ExpectFailure("unused-mode", "-unused_options maybe", "-unused_options");
}

TEST(CliOptions, ThePetscObjectsOptionsAreCheckedOnceTheObjectHasReadThem) {
  // The Darcy solver's KSP reads darcy_ksp_* at its set-up: a typo there is named then.
  ExpectFailure("late-ksp", "-darcy_ksp_typ cg", "-darcy_ksp_typ cg: not read by this run \\(such options are read at "
                "the Darcy solver's set-up, if the run has one\\), did you mean -darcy_ksp_type\\?");
  // The FDEM's TS reads fdem_ts_* before the first step.
  ExpectFailure("late-ts", "-options_file " + Source("cases/kirsch/kirsch.yaml") + " -fdem_ts_monitr",
                "-fdem_ts_monitr: not read by this run .*did you mean -fdem_ts_monitor\\?");
  // An object the run does not create has no reader: its options stop the run at once, before the
  // FDEM runs (the UCS case makes no static FE solver).
  const RunResult none = Breakout("-options_file " + Source("cases/ucs/ucs.yaml") + " -mech_ksp_rtol 1e-8 -output_dir " +
                                  TempDir() + "/safety-no-fe");
  EXPECT_NE(none.exitCode, 0);
  EXPECT_NE(none.output.find("-mech_ksp_rtol 1e-8: not read by this run"), std::string::npos) << none.output;
  EXPECT_NE(none.output.find("checked after breakout's options were read"), std::string::npos) << none.output;
  // Options the solvers read only when they solve are not refused when the solver is set up.
  const std::string solved = TempDir() + "/safety-read-at-solve";
  for (const char* o : {"-darcy_ksp_converged_reason", "-darcy_snes_view", "-darcy_mat_mumps_icntl_4 1", "-citations"}) {
    const RunResult r = Breakout(ThiemRun(solved) + " " + o);
    EXPECT_EQ(r.exitCode, 0) << o << ":\n" << r.output;
  }
  const RunResult view = Breakout("-options_file " + Source("cases/kirsch/kirsch.yaml") + " -fdem_ts_view -output_dir " +
                                  TempDir() + "/safety-ts-view");
  EXPECT_EQ(view.exitCode, 0) << view.output;
  EXPECT_NE(view.output.find("TS Object: (fdem_)"), std::string::npos) << view.output;
  // A real solver option is accepted.
  const std::string dir = TempDir() + "/safety-gamg";
  const RunResult r = Breakout(ThiemRun(dir) + " -darcy_ksp_type cg -darcy_pc_type gamg -darcy_ksp_rtol 1e-10");
  EXPECT_EQ(r.exitCode, 0) << r.output;
  EXPECT_EQ(r.output.find("(one of)"), std::string::npos) << "the name capture prints nothing:\n" << r.output;
}

TEST(CliOptions, EveryCaseFileUsesOnlyOptionsThatAreRead) {
  // The first check runs before the output folder is opened: a folder the run must refuse ends
  // each case right after it, so the whole list costs well under a second a case.
  const std::string refused = TempDir() + "/safety-every-case";
  MakeDirs(refused);
  WriteText(refused + "/canary", "1");
  int cases = 0;
  for (const char* scene : {"brazilian", "field-well", "heterogeneous", "kirsch", "lame", "poro-cylinder", "thiem",
                            "triaxial", "twc", "twc-heterogeneous", "ucs", "user-mesh"}) {
    DIR* d = opendir(Source(std::string("cases/") + scene).c_str());
    if (!d) continue;
    while (dirent* e = readdir(d)) {
      const std::string name = e->d_name;
      if (name.size() < 6 || name.compare(name.size() - 5, 5, ".yaml") != 0) continue;
      ++cases;
      const RunResult r = Breakout("-options_file " + Source(std::string("cases/") + scene + "/" + name) + " -output_dir " + refused);
      EXPECT_NE(r.output.find("breakout: error: -output_dir " + refused + " holds files"), std::string::npos)
          << scene << "/" << name << ":\n" << r.output;
      EXPECT_EQ(r.output.find("no such option"), std::string::npos) << scene << "/" << name << ":\n" << r.output;
    }
    closedir(d);
  }
  EXPECT_GE(cases, 15);
  EXPECT_EQ(ReadFile(refused + "/canary"), "1");
}

TEST(CliOptions, ClosestOptionIsTheNearestByEditDistance) {
  const std::vector<std::string> names = {"-load_outer", "-load_confinement", "-mesh_h_well", "-mesh_h_outer"};
  EXPECT_EQ(ClosestOption("-load_p_outer", names), "-load_outer");
  EXPECT_EQ(ClosestOption("-mesh_h_wel", names), "-mesh_h_well");
  EXPECT_EQ(ClosestOption("-load_confinment", names), "-load_confinement");
  EXPECT_EQ(ClosestOption("-completely_different", names), "") << "no typo of any";
  EXPECT_EQ(NearestOption("-load_bogus", names), "-load_outer") << "but a nearest one";
}

namespace {

// The offset, tilted elliptical opening in a block (tests/data/offset_ellipse.geo), its labels mapped.
const std::string kUserMesh = "-mesh_file " + Source("tests/data/offset_ellipse.geo") +
                              " -mesh_label_well opening -mesh_label_outer sides -mesh_label_rock block ";

std::vector<double> VertexPressure(const std::string& dir) {
  std::vector<double> p;
  hid_t h5 = H5Fopen((dir + "/fields.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (h5 < 0) return p;
  hid_t ds = H5Dopen2(h5, "/vertex_fields/p", H5P_DEFAULT), sp = H5Dget_space(ds);
  p.resize(H5Sget_simple_extent_npoints(sp));
  H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, p.data());
  H5Sclose(sp), H5Dclose(ds), H5Fclose(h5);
  return p;
}

}  // namespace

TEST(CliPorePressure, OnAUsersMeshTheDefaultIsTheDarcySolveOfThatMesh) {
  const std::string flow = TempDir() + "/safety-user-darcy", mech = TempDir() + "/safety-user-fe";
  const RunResult darcy = Breakout(kUserMesh + "-darcy_P_w 0 -darcy_P_o 1e6 -output_dir " + flow);
  ASSERT_EQ(darcy.exitCode, 0) << darcy.output;
  const RunResult fe = Breakout(kUserMesh + "-darcy_P_w 0 -darcy_P_o 1e6 -mech fe -load_convention total "
                                "-load_confinement 2e6 -output_dir " + mech);
  ASSERT_EQ(fe.exitCode, 0) << fe.output;
  EXPECT_NE(fe.output.find("pore pressure Darcy (one solve)"), std::string::npos) << fe.output;
  EXPECT_EQ(JsonValue(ReadFile(mech + "/summary.json"), "pore_pressure"), "\"darcy_once\"");
  const auto p = VertexPressure(mech), pDarcy = VertexPressure(flow);
  ASSERT_EQ(p.size(), pDarcy.size());
  ASSERT_GT(p.size(), 500u);
  // The written p is what the mechanics used: the Darcy solution of this mesh, to the last bit
  // (the same solve), and between the boundary values (the discrete maximum principle of P1 on
  // this mesh's non-obtuse-enough triangles holds to round-off).
  EXPECT_EQ(p, pDarcy);
  const auto [lo, hi] = std::minmax_element(p.begin(), p.end());
  EXPECT_GE(*lo, -1e-9 * 1e6);
  EXPECT_LE(*hi, 1e6 * (1 + 1e-9));
  EXPECT_EQ(*lo, 0.0) << "p = P_w on the opening";
  EXPECT_EQ(*hi, 1e6) << "p = P_o on the sides";
}

TEST(CliPorePressure, ThiemIsRefusedWhereItDoesNotHoldAndAcceptedWhereItDoes) {
  ExpectFailure("user-thiem", kUserMesh + "-mech fe -load_convention total -load_confinement 2e6 -couple_flow thiem",
                "-couple_flow thiem: the analytic Thiem field needs a concentric annulus centred at the origin, 'well' "
                "the circle r = -mesh_R_w 0.5 m, but the vertices of this mesh's 'well' lie at r = .* use -couple_flow "
                "darcy_once");
  // A concentric annulus of the user's (two_rings.geo: R_w 0.5, R_o 3 about the origin) passes the check.
  const std::string dir = TempDir() + "/safety-rings-thiem";
  const RunResult rings = Breakout("-mesh_file " + Source("tests/data/two_rings.geo") +
                                   " -mesh_label_well borehole -mesh_label_outer farfield -mech fe -load_convention total "
                                   "-load_confinement 2e6 -couple_flow thiem -output_dir " + dir);
  EXPECT_EQ(rings.exitCode, 0) << rings.output;
  EXPECT_NE(rings.output.find("pore pressure analytic Thiem"), std::string::npos) << rings.output;
  // ... but not with radii that are not its own.
  ExpectFailure("rings-thiem-radii", "-mesh_file " + Source("tests/data/two_rings.geo") +
                " -mesh_label_well borehole -mesh_label_outer farfield -mech fe -load_convention total "
                "-load_confinement 2e6 -couple_flow thiem -mesh_R_o 2.9",
                "'outer' the circle r = -mesh_R_o 2.9 m, but the vertices of this mesh's 'outer' lie at r = 3\\.?\\.\\.3\\.? m");
  // A uniform pore pressure (dry) needs neither: the default takes it without a solve.
  const std::string dry = TempDir() + "/safety-user-dry";
  const RunResult d = Breakout(kUserMesh + "-darcy_P_w 0 -darcy_P_o 0 -mech fe -load_convention total "
                               "-load_confinement 2e6 -output_dir " + dry);
  EXPECT_EQ(d.exitCode, 0) << d.output;
  EXPECT_NE(d.output.find("pore pressure none (dry)"), std::string::npos) << d.output;
  EXPECT_EQ(d.output.find("darcy:"), std::string::npos) << "no Darcy solve for a uniform pressure";
}

TEST(CliProgress, TheStagedTwcRunPrintsANumericEtaFromItsFirstStageOn) {
  const std::string run = "-options_file " + Source("cases/twc/twc.yaml") +
                          " -mesh_h_well 4e-3 -mesh_h_outer 8e-3 -fdem_max_time 4e-3 -output_series_every 0 ";
  const RunResult r = Breakout(run + "-fdem_monitor_seconds 0.2 -output_dir " + TempDir() + "/safety-eta");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const std::regex line("fdem: step [0-9]+ .*stage ([0-9]+).* confinement ([0-9.]+) MPa .*ETA ([0-9]+)\\.\\.([0-9]+) s\\n");
  int lines = 0;
  for (auto it = std::sregex_iterator(r.output.begin(), r.output.end(), line); it != std::sregex_iterator(); ++it) {
    ++lines;
    EXPECT_LE(std::stol((*it)[3]), std::stol((*it)[4])) << "the bounds in order: " << (*it)[0];
    if (lines == 1) {
      EXPECT_EQ((*it)[1], "1") << "from the first stage on";
    }
  }
  std::istringstream out(r.output);
  int monitorLines = 0;
  for (std::string l; std::getline(out, l);) monitorLines += l.rfind("fdem: step", 0) == 0;
  EXPECT_GE(lines, 2) << r.output;
  EXPECT_EQ(lines, monitorLines) << "every progress line has the numeric ETA:\n" << r.output;
  const RunResult quiet = Breakout(run + "-quiet -output_dir " + TempDir() + "/safety-quiet");
  ASSERT_EQ(quiet.exitCode, 0) << quiet.output;
  EXPECT_EQ(quiet.output.find("fdem: step"), std::string::npos) << "-quiet:\n" << quiet.output;
}

TEST(CliOutputFolder, PathsLinksFoldersAndARepeatedPidAreHandledBeforeAnyWork) {
  const std::string base = TempDir() + "/safety-paths";
  MakeDirs(base + "/b");
  WriteText(base + "/b/mine.txt", "1");
  // "missing/../b" is b, which holds a user's file: refused at once, and "missing" is not created.
  const RunResult dots = Breakout(ThiemRun(base + "/missing/../b"));
  EXPECT_NE(dots.exitCode, 0);
  EXPECT_NE(dots.output.find("-output_dir " + base + "/b holds files that breakout did not write (mine.txt)"),
            std::string::npos)
      << dots.output;
  EXPECT_EQ(dots.output.find("mesh:"), std::string::npos) << "before any work:\n" << dots.output;
  EXPECT_FALSE(FileExists(base + "/missing"));
  // "out/." is out.
  ASSERT_EQ(Breakout(ThiemRun(base + "/out/.")).exitCode, 0);
  EXPECT_TRUE(FileExists(base + "/out/summary.json"));
  ASSERT_EQ(Breakout(ThiemRun(base + "/out/")).exitCode, 0) << "and is replaced as out";
  // A link to nothing.
  ASSERT_EQ(symlink((base + "/nowhere").c_str(), (base + "/dangling").c_str()), 0);
  const RunResult link = Breakout(ThiemRun(base + "/dangling"));
  EXPECT_NE(link.output.find("-output_dir " + base + "/dangling is a link to a folder that does not exist"),
            std::string::npos)
      << link.output;
  // A manifest (written by hand) that lists a folder: the folder is not breakout's, refused.
  MakeDirs(base + "/out/notes");
  WriteText(base + "/out/notes/user.txt", "1");
  std::ofstream(base + "/out/" + kOutputManifest, std::ios::app) << "notes\n";
  const RunResult folder = Breakout(ThiemRun(base + "/out"));
  EXPECT_NE(folder.exitCode, 0);
  EXPECT_NE(folder.output.find("also holds files breakout did not write (notes)"), std::string::npos) << folder.output;
  EXPECT_EQ(ReadFile(base + "/out/notes/user.txt"), "1");
  // A dead run's staging folder that carries this run's own pid (pids repeat in containers).
  const std::string exe = Env("BREAKOUT_EXE", BREAKOUT_EXE_PATH);
  const std::string cmd = "cd " + base + " && bash -c 'mkdir .again.partial-$$ && echo x > .again.partial-$$/old.csv && "
                          "exec " + exe + " -options_file " + Source("cases/thiem/thiem.yaml") + " " + kBase +
                          "-output_dir again' > /dev/null 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_TRUE(FileExists(base + "/again/summary.json"));
  EXPECT_FALSE(FileExists(base + "/again/old.csv")) << "the dead run's file is not taken over";
}

// Issue 18: a fixed fracture zone must not bound the failure unseen. The run says when damage
// first reaches the zone's edge (and summary.json keeps it); a whole-mesh zone has no edge.
TEST(CliFractureZone, DamageAtTheZonesEdgeIsReportedOnce) {
  const std::string run = "-options_file " + Source("cases/twc/twc.yaml") +
                          " -mesh_h_well 4e-3 -mesh_h_outer 8e-3 -fdem_max_time 1.2e-2 -output_series_every 0 -quiet "
                          "-fdem_zone_growth 0 ";  // a fixed zone (the case's grows)
  const std::string narrow = TempDir() + "/safety-zone-narrow";
  const RunResult r = Breakout(run + "-fdem_fracture_radius 17e-3 -mesh_h_radius 19e-3 -output_dir " + narrow);
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const std::string summary = ReadFile(narrow + "/summary.json");
  EXPECT_GT(std::stol(JsonValue(summary, "zone_edge_joints")), 0);
  ASSERT_FALSE(JsonValue(summary, "zone_edge_damage_load_factor").empty()) << r.output;
  const double edgeRadius = std::stod(JsonValue(summary, "zone_edge_damage_radius_m"));
  EXPECT_GT(edgeRadius, 9.5e-3);
  EXPECT_LT(edgeRadius, 17e-3 + 4e-3) << "a joint of the zone's last element layer";
  EXPECT_FALSE(JsonValue(summary, "zone_edge_damage_on_interface").empty());
  // The broken fractions of the rings at the wall and at the zone's edge, and the warning when the
  // edge's is the larger.
  const double wallRing = std::stod(JsonValue(summary, "wall_ring_broken_fraction"));
  const double edgeRing = std::stod(JsonValue(summary, "zone_edge_ring_broken_fraction"));
  EXPECT_GE(wallRing, 0.0);
  EXPECT_LE(wallRing, 1.0);
  EXPECT_GE(edgeRing, 0.0);
  EXPECT_LE(edgeRing, 1.0);
  EXPECT_EQ(r.output.find("the ring at the fracture zone's edge broke more") != std::string::npos, edgeRing > wallRing)
      << r.output;
  const double firstDamage = std::stod(JsonValue(summary, "first_damage_load_factor"));
  EXPECT_LE(firstDamage, std::stod(JsonValue(summary, "zone_edge_damage_load_factor"))) << "damage starts at the wall";
  size_t warnings = 0;
  for (size_t at = r.output.find("damage reached the fracture zone's edge"); at != std::string::npos;
       at = r.output.find("damage reached the fracture zone's edge", at + 1))
    ++warnings;
  EXPECT_EQ(warnings, 1u) << r.output;
  // The whole mesh jointed: no edge, no warning.
  const std::string whole = TempDir() + "/safety-zone-whole";
  const RunResult w = Breakout(run + "-fdem_fracture_radius -1 -fdem_max_time 2e-3 -output_dir " + whole);
  ASSERT_EQ(w.exitCode, 0) << w.output;
  EXPECT_EQ(JsonValue(ReadFile(whole + "/summary.json"), "zone_edge_joints"), "0");
  EXPECT_EQ(w.output.find("fracture zone's edge"), std::string::npos);
  // A growing zone asked for on a mesh jointed whole: said, not ignored.
  const RunResult g = Breakout(run + "-fdem_fracture_radius -1 -fdem_zone_growth 0.3 -fdem_max_time 2e-4 -output_dir " +
                               whole + "-grow");
  ASSERT_EQ(g.exitCode, 0) << g.output;
  EXPECT_TRUE(std::regex_search(g.output, std::regex("-fdem_zone_growth 0\\.3 has nothing to grow: -fdem_fracture_radius "
                                                      "-1\\.? joints the whole mesh")))
      << g.output;
}

// An FDEM body held by tractions only turns over under compression (the tutorial's block without
// its rollers); the run says so once it has turned by 0.01 rad, and not when it is held.
TEST(CliFdemConstraints, ABodyHeldByNothingButTractionsIsReportedWhenItTurns) {
  const std::string run = "-options_file " + Source("cases/user-mesh/fdem.yaml") + " -mesh_file " +
                          Source("cases/user-mesh/tunnel.geo") + " -quiet ";
  const RunResult free = Breakout(run + "-load_rollers \"\" -output_dir " + TempDir() + "/safety-free-block");
  ASSERT_EQ(free.exitCode, 0) << free.output;
  EXPECT_NE(free.output.find("fdem: warning: the body has turned by"), std::string::npos) << free.output;
  const RunResult held = Breakout(run + "-output_dir " + TempDir() + "/safety-held-block");
  ASSERT_EQ(held.exitCode, 0) << held.output;
  EXPECT_EQ(held.output.find("the body has turned"), std::string::npos) << held.output;
}
