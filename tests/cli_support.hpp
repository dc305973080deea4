// Running the breakout executable from a test as a user would: its exit code and output, the
// checks every failed run must pass (one clear error line, nothing written), and small readers
// of what a run wrote. Shared by the CLI suites.
#pragma once
#include <dirent.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <string>

#include "support.hpp"

namespace breakout::test {

struct RunResult {
  int exitCode;
  std::string output;
};

inline std::string Env(const char* name, const char* fallback) {
  const char* v = std::getenv(name);
  return v ? v : fallback;
}

inline RunResult Breakout(const std::string& args) {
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

inline std::string Source(const std::string& rel) { return Env("BREAKOUT_SOURCE", BREAKOUT_SOURCE_DIR) + "/" + rel; }

// Small, fast case: coarse annulus, no fields unless asked.
inline const std::string kBase = "-mesh_h_well 0.2 -mesh_h_outer 0.4 ";

// No output folder, and no staging folder beside it.
inline void ExpectNothingWritten(const std::string& dir) {
  EXPECT_FALSE(FileExists(dir)) << dir << " must not exist after a failed run";
  const auto slash = dir.find_last_of('/');
  const std::string parent = dir.substr(0, slash), leaf = dir.substr(slash + 1);
  if (DIR* d = opendir(parent.c_str())) {
    while (dirent* e = readdir(d))
      EXPECT_NE(std::string(e->d_name).rfind("." + leaf + ".partial", 0), 0u) << "staging folder left: " << e->d_name;
    closedir(d);
  }
}

inline void ExpectFailure(const std::string& name, const std::string& args, const std::string& message) {
  const std::string dir = TempDir() + "/cli-" + name;
  const RunResult r = Breakout(kBase + args + " -output_dir " + dir);
  EXPECT_NE(r.exitCode, 0) << name << ":\n" << r.output;
  EXPECT_TRUE(std::regex_search(r.output, std::regex(message))) << name << ": expected /" << message << "/ in:\n" << r.output;
  EXPECT_NE(r.output.find("breakout: error:"), std::string::npos) << name << ": one clear error line\n" << r.output;
  ExpectNothingWritten(dir);
}

inline std::string JsonValue(const std::string& json, const std::string& key) {
  std::smatch m;
  std::regex_search(json, m, std::regex("\"" + key + "\": ([^,\\n]+)"));
  return m.size() > 1 ? m[1].str() : "";
}

inline std::string ReadFile(const std::string& path) {
  std::ifstream f(path);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

}  // namespace breakout::test
