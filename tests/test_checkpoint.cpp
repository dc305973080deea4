// Checkpoint and restart (include/breakout/checkpoint.hpp, docs/checkpoint.md): the archive's
// round trip; N + N steps through a checkpoint, a SIGTERM's checkpoint and a hard kill's each
// repeat the straight 2N steps bit for bit (the state's fingerprint and solids.csv); bad input
// refused with a message that names it.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <regex>
#include <sstream>

#include "breakout/archive.hpp"
#include "breakout/util.hpp"
#include "cli_support.hpp"

using namespace breakout;
using namespace breakout::test;

namespace {

struct Pod {
  double a;
  std::int32_t b;
};
struct Nested {
  std::vector<double> v;
  std::string s;
  Pod p;
  template <class Ar>
  void archive(Ar& ar) {
    ar(v, s, p);
  }
};

TEST(Archive, RoundTripAndShortBuffers) {
  Nested in{{1.5, -2.25, 1e-300}, "stage 3", {3.14, -7}};
  std::vector<std::uint8_t> flags = {0, 1, 3};
  std::size_t n = 42;
  ArchiveWriter w;
  w(in, flags, n);
  Nested out;
  std::vector<std::uint8_t> flagsOut;
  std::size_t nOut = 0;
  ArchiveReader r(w.bytes().data(), w.bytes().size());
  r(out, flagsOut, nOut);
  ASSERT_FALSE(r.failed());
  EXPECT_EQ(r.left(), 0u);
  EXPECT_EQ(out.v, in.v);
  EXPECT_EQ(out.s, in.s);
  EXPECT_EQ(out.p.a, in.p.a);
  EXPECT_EQ(out.p.b, in.p.b);
  EXPECT_EQ(flagsOut, flags);
  EXPECT_EQ(nOut, n);
  // Every truncation fails, never reads past the end, and zero-fills what it could not read.
  for (std::size_t cut = 0; cut < w.bytes().size(); ++cut) {
    Nested o;
    std::vector<std::uint8_t> f;
    std::size_t k = 7;
    ArchiveReader t(w.bytes().data(), cut);
    t(o, f, k);
    EXPECT_TRUE(t.failed()) << "cut at " << cut;
    EXPECT_EQ(k, 0u);
  }
  // A corrupt length (longer than what is left) fails instead of allocating it.
  std::string bad = w.bytes();
  const std::uint64_t huge = 1ull << 60;
  std::memcpy(bad.data(), &huge, sizeof huge);
  Nested o;
  ArchiveReader t(bad.data(), bad.size());
  t(o);
  EXPECT_TRUE(t.failed());
  EXPECT_TRUE(o.v.empty());
}

// The 4 mm TWC disc of the case with the ramp 10 times faster (the kinetic-energy pause at 1e-2):
// first damage near step 27 000, the first broken joint near 31 500, contact, the zone's growth
// and fragments by 35 000 (one joint broken through), the first fragment produced near 51 600.
const std::string kTwc = "-options_file " + Source("cases/twc/twc.yaml") +
                         " -mesh_h_well 4e-3 -mesh_h_outer 8e-3 -output_series_every 0 -fdem_monitor_seconds 0"
                         " -load_stage_rate 1.3e10 -load_stage_kinetic_ratio 1e-2";
constexpr long kHalf = 35000, kWhole = 70000;

std::string Fingerprint(const std::string& dir) { return JsonValue(ReadFile(dir + "/summary.json"), "state_fingerprint"); }

// Runs breakout in the background; once its time stepping has started (its set-up line is in the
// log) and `delay` seconds more have passed, sends `sig`. Returns the exit status as the shell
// gives it (128 + signal for a killed run).
// `ready`: a shell condition to wait for instead (a line in the log, a checkpoint file), so that
// the signal comes at a state of the run, not after a time that depends on how fast it steps.
int RunAndSignal(const std::string& args, const std::string& log, int sig, double delay,
                 const std::string& ready = "") {
  const std::string exe = Env("BREAKOUT_EXE", BREAKOUT_EXE_PATH);
  const std::string until = ready.empty() ? "grep -q '; TS cd' " + log : ready;
  std::ostringstream cmd;
  cmd << "( " << exe << " " << args << " > " << log << " 2>&1 & p=$!; n=0; until " << until
      << " || [ $n -ge 2400 ]; do sleep 0.05; n=$((n+1)); done; sleep " << delay << "; kill -" << sig
      << " $p; wait $p; exit $? )";
  const int status = std::system(cmd.str().c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(Checkpoint, RestartsRepeatTheStraightRunBitForBit) {
  const std::string root = TempDir() + "/checkpoint";
  const std::string straight = root + "-straight", first = root + "-first", second = root + "-second";
  const RunResult s = Breakout(kTwc + " -fdem_max_steps " + std::to_string(kWhole) + " -output_dir " + straight);
  ASSERT_EQ(s.exitCode, 0) << s.output;
  const std::string summary = ReadFile(straight + "/summary.json");
  ASSERT_GE(std::stol(JsonValue(summary, "broken_joints")), 10) << "the window must hold fracture and contact";
  ASSERT_GE(std::stol(JsonValue(summary, "removed_elements")), 1) << "... and production";
  const std::string want = Fingerprint(straight);
  ASSERT_FALSE(want.empty());

  // N steps with a checkpoint at the end, then N more from it.
  const RunResult a = Breakout(kTwc + " -fdem_max_steps " + std::to_string(kHalf) + " -checkpoint_every " +
                               std::to_string(kHalf) + " -output_dir " + first);
  ASSERT_EQ(a.exitCode, 0) << a.output;
  const std::string sa = ReadFile(first + "/summary.json");
  EXPECT_EQ(JsonValue(sa, "last_step"), std::to_string(kHalf));
  ASSERT_TRUE(RegularFileExists(first + "/checkpoint.bin"));
  ASSERT_GE(std::stol(JsonValue(sa, "broken_joints")), 1) << "the checkpoint must hold broken joints and contact";
  const RunResult b = Breakout(kTwc + " -fdem_max_steps " + std::to_string(kWhole) + " -restart " + first +
                               " -output_dir " + second);
  ASSERT_EQ(b.exitCode, 0) << b.output;
  EXPECT_NE(b.output.find("restarted from " + first + "/checkpoint.bin at step " + std::to_string(kHalf)),
            std::string::npos) << b.output;
  EXPECT_EQ(Fingerprint(second), want) << "N + N steps through a checkpoint differ from 2N straight ones";
  EXPECT_EQ(ReadFile(second + "/solids.csv"), ReadFile(straight + "/solids.csv"));
  EXPECT_EQ(JsonValue(ReadFile(second + "/summary.json"), "restart_step"), std::to_string(kHalf));
  // The stop at a produced mass is part of the length: a restart may set it, and then stops at the
  // first production (one element is about 0.1 % of this disc) on the straight run's row.
  const std::string stopped = root + "-stop-at-solids";
  const RunResult e = Breakout(kTwc + " -fdem_max_steps " + std::to_string(kWhole) + " -fdem_stop_at_solids 0.01 -restart " +
                               first + " -output_dir " + stopped);
  ASSERT_EQ(e.exitCode, 0) << e.output;
  const std::string se = ReadFile(stopped + "/summary.json");
  EXPECT_EQ(JsonValue(se, "stopped_at_solids"), "true") << se;
  EXPECT_LT(std::stol(JsonValue(se, "last_step")), kWhole);
  const std::string rows = ReadFile(stopped + "/solids.csv");
  EXPECT_EQ(ReadFile(straight + "/solids.csv").substr(0, rows.size()), rows) << "the stopped run left the straight one";

  // SIGTERM mid-run: a checkpoint, the output kept, exit 0; the restart completes the same run.
  const std::string termed = root + "-sigterm", termedOn = root + "-sigterm-continued";
  const int rc = RunAndSignal(kTwc + " -fdem_max_steps " + std::to_string(kWhole) + " -output_dir " + termed,
                              root + "-sigterm.log", SIGTERM, 0.0,  // at the first broken joint (~31 500)
                              "grep -q 'first joint broken' " + root + "-sigterm.log");
  const std::string log = ReadFile(root + "-sigterm.log");
  ASSERT_EQ(rc, 0) << log;
  ASSERT_TRUE(std::regex_search(log, std::regex("fdem: SIGTERM at step [0-9]+ .*checkpoint written"))) << log;
  const std::string st = ReadFile(termed + "/summary.json");
  EXPECT_EQ(JsonValue(st, "stopped_by_signal"), "\"SIGTERM\"");
  const long stoppedAt = std::stol(JsonValue(st, "steps"));
  EXPECT_GT(stoppedAt, 0);
  EXPECT_LT(stoppedAt, kWhole) << "the signal came too late to test anything";
  EXPECT_NE(log.find("fdem: first joint broken"), std::string::npos) << "the signal came before the fracture";
  const RunResult c = Breakout(kTwc + " -fdem_max_steps " + std::to_string(kWhole) + " -restart " + termed +
                               " -output_dir " + termedOn);
  ASSERT_EQ(c.exitCode, 0) << c.output;
  EXPECT_EQ(Fingerprint(termedOn), want) << "the run continued after a SIGTERM differs from the straight run";

  // A hard kill (SIGKILL: no handler runs): the staging folder keeps the last periodic checkpoint,
  // the next run into the same folder keeps it, and -restart of that folder continues from it and
  // then removes it.
  const std::string killed = root + "-killed";
  const int rk = RunAndSignal(kTwc + " -fdem_max_steps " + std::to_string(kWhole) + " -checkpoint_every " +
                              std::to_string(kHalf) + " -output_dir " + killed, root + "-killed.log", SIGKILL, 0.0,
                              "ls " + TempDir() + "/.checkpoint-killed.partial-*/checkpoint.bin > /dev/null 2>&1");
  // (killed after the checkpoint at step 35 000, with broken joints and contact, before the end)
  ASSERT_EQ(rk, 128 + SIGKILL) << ReadFile(root + "-killed.log");
  const RunResult d = Breakout(kTwc + " -fdem_max_steps " + std::to_string(kWhole) + " -restart " + killed +
                               " -output_dir " + killed);
  ASSERT_EQ(d.exitCode, 0) << d.output;
  EXPECT_TRUE(std::regex_search(d.output, std::regex("restarted from .*\\.checkpoint-killed\\.partial-[0-9]+/checkpoint\\.bin")))
      << d.output;
  EXPECT_NE(d.output.find("the killed run this one continued"), std::string::npos) << d.output;
  EXPECT_EQ(Fingerprint(killed), want) << "the run continued after a hard kill differs from the straight run";
  if (DIR* dir = opendir(TempDir().c_str())) {  // the killed run's staging folder is gone
    while (dirent* e = readdir(dir)) EXPECT_NE(std::string(e->d_name).rfind(".checkpoint-killed.partial", 0), 0u);
    closedir(dir);
  }
}

TEST(CheckpointBadInput, RefusedWithAMessageAndNothingWritten) {
  const std::string source = TempDir() + "/checkpoint-source";
  const std::string shortRun = kTwc + " -fdem_max_steps 200";
  const RunResult a = Breakout(shortRun + " -checkpoint_every 100 -output_dir " + source);
  ASSERT_EQ(a.exitCode, 0) << a.output;
  auto refused = [&](const std::string& name, const std::string& args, const std::string& message) {
    const std::string dir = TempDir() + "/checkpoint-bad-" + name;
    const RunResult r = Breakout(args + " -output_dir " + dir);
    EXPECT_NE(r.exitCode, 0) << name << ":\n" << r.output;
    EXPECT_TRUE(std::regex_search(r.output, std::regex(message))) << name << ": expected /" << message << "/ in:\n"
                                                                  << r.output;
    EXPECT_NE(r.output.find("breakout: error:"), std::string::npos) << name << "\n" << r.output;
    ExpectNothingWritten(dir);
  };
  refused("missing", shortRun + " -restart " + TempDir() + "/no-such-run", "-restart .*no-such-run: no such folder");
  const std::string empty = TempDir() + "/checkpoint-empty";
  MakeDirs(empty);
  refused("none", shortRun + " -restart " + empty, "-restart .*checkpoint-empty: the folder holds no checkpoint\\.bin");
  refused("options", shortRun + " -mech_E 5e9 -restart " + source,
          "options differ from those of the run that wrote the checkpoint[^]*-mech_E: checkpoint '4\\.7e9', now '5e9'");
  refused("negative-every", shortRun + " -checkpoint_every -1", "-checkpoint_every must be >= 0 \\(steps\\), got -1");
  refused("static-fe", kBase + "-mech fe -restart " + source, "-restart: checkpoints are of FDEM runs");
  // A truncated and a corrupted copy of the checkpoint.
  const std::string bytes = ReadFile(source + "/checkpoint.bin");
  ASSERT_GT(bytes.size(), 1000u);
  for (const auto& [name, text] : {std::pair<std::string, std::string>{"truncated", bytes.substr(0, bytes.size() / 2)},
                                   {"corrupt", bytes.substr(0, 600) + char(bytes[600] ^ 0x5a) + bytes.substr(601)}}) {
    const std::string dir = TempDir() + "/checkpoint-" + name;
    MakeDirs(dir);
    std::ofstream(dir + "/checkpoint.bin", std::ios::binary) << text;
    refused(name, shortRun + " -restart " + dir, "-restart .*checkpoint-" + name + ": .*checkpoint\\.bin is " + name);
  }
  // A checkpoint of another build (its payload's layout hash differs; the checksum made valid
  // again): refused by name once the system is built, not read as shifted bytes.
  {
    const std::size_t body = bytes.size() - sizeof(std::uint64_t);
    ArchiveReader header(bytes.data(), body);
    char magic[8];
    std::uint32_t format, order, sizeT, sizeD;
    std::string version, options;
    std::uint64_t mesh, length;
    header(magic, format, order, sizeT, sizeD, version, options, mesh, length);
    ASSERT_FALSE(header.failed());
    ASSERT_EQ(header.left(), length);
    std::string other = bytes.substr(0, body);
    other[body - length] ^= 0x01;  // the first byte of the layout hash
    const std::uint64_t sum = Fnv1a(other.data(), other.size());
    other.append(reinterpret_cast<const char*>(&sum), sizeof sum);
    const std::string dir = TempDir() + "/checkpoint-other-build";
    MakeDirs(dir);
    std::ofstream(dir + "/checkpoint.bin", std::ios::binary) << other;
    refused("other-build", shortRun + " -restart " + dir,
            "-restart .*checkpoint-other-build: the checkpoint was written by a build of breakout whose FDEM state "
            "has other members than this build's");
    // A checkpoint of a build that recorded an option now free to change on a restart (the stop at
    // a produced mass, before it counted as the run's length): accepted with another value.
    std::string recorded = options + "fdem_stop_at_solids 0.5\n";
    ArchiveWriter w;
    w(magic, format, order, sizeT, sizeD, version, recorded, mesh, length);
    std::string older = w.bytes() + bytes.substr(body - length, length);
    const std::uint64_t olderSum = Fnv1a(older.data(), older.size());
    older.append(reinterpret_cast<const char*>(&olderSum), sizeof olderSum);
    const std::string olderDir = TempDir() + "/checkpoint-older-build";
    MakeDirs(olderDir);
    std::ofstream(olderDir + "/checkpoint.bin", std::ios::binary) << older;
    const RunResult o = Breakout(shortRun + " -fdem_stop_at_solids 0.2 -restart " + olderDir + " -output_dir " +
                                 TempDir() + "/checkpoint-older-continued");
    EXPECT_EQ(o.exitCode, 0) << o.output;
    EXPECT_NE(o.output.find("restarted from " + olderDir + "/checkpoint.bin"), std::string::npos) << o.output;
  }
}

}  // namespace
