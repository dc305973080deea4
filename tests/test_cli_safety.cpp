// What a run must never do to a user (issue 15): delete or overwrite a file it did not write,
// run on with an option nobody read, or give the mechanics a pore pressure that belongs to
// another geometry.
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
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
  WriteText(dir + "/solids.png", "png");                        // and its plot script
  EXPECT_EQ(OutputFolderRefusal(dir, ""), "");
  EXPECT_EQ(Breakout(ThiemRun(dir)).exitCode, 0);
  EXPECT_FALSE(FileExists(dir + "/solids.png"));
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
    EXPECT_NE(out.find("breakout: error: -output_dir " + dir + " " + (expected[0] == 'c' ? "is a folder that " : "") +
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
  for (const auto& [typo, expected] : {std::pair<std::string, std::string>{"-load_bogus 3", "-load_bogus 3: no such option"},
                                       {"-load_p_outer 1e6", "-load_p_outer 1e6: no such option, did you mean -load_outer?"}}) {
    const auto t0 = std::chrono::steady_clock::now();
    const RunResult r = Breakout(ThiemRun(dir) + " " + typo);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_NE(r.exitCode, 0) << r.output;
    EXPECT_NE(r.output.find("breakout: error: " + expected), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("mesh:"), std::string::npos) << "stopped before meshing:\n" << r.output;
    EXPECT_LT(seconds, 1.0) << typo;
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
  ExpectFailure("late-ksp", "-darcy_ksp_typ cg", "-darcy_ksp_typ cg: no such option \\(read by the Darcy solver's "
                "set-up\\), did you mean -darcy_ksp_type\\?");
  // The FDEM's TS reads fdem_ts_* before the first step.
  ExpectFailure("late-ts", "-options_file " + Source("cases/kirsch/kirsch.yaml") + " -fdem_ts_monitr",
                "-fdem_ts_monitr: no such option .*did you mean -fdem_ts_monitor\\?");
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
  EXPECT_EQ(ClosestOption("-completely_different", names), "") << "no suggestion when nothing is close";
}
