// Small utilities shared by the driver, the physics and the tests: wall-clock stage timing,
// files and folders, a tiny JSON writer, string helpers.
#pragma once
#include <petscsys.h>

#include <chrono>
#include <map>
#include <string>
#include <utility>
#include <vector>


namespace breakout {

// Wall-clock seconds since an arbitrary origin.
double WallTime();

// True once MPI is finalized: destructors of objects holding PETSc handles then leave them (a
// static or an object that outlives PetscFinalize must not call into PETSc).
inline bool MpiFinalized() {
  int finalized = 0;
  MPI_Finalized(&finalized);
  return finalized != 0;
}

// Accumulates wall time per named stage, in insertion order (written to summary.json).
class StageClock {
 public:
  void add(const std::string& stage, double seconds);
  const std::vector<std::pair<std::string, double>>& stages() const { return stages_; }

 private:
  std::vector<std::pair<std::string, double>> stages_;
};

// A minimal ordered JSON object builder (numbers, strings, booleans, nested objects/arrays).
class Json {
 public:
  Json& set(const std::string& key, double value);
  Json& set(const std::string& key, long value);
  Json& set(const std::string& key, int value) { return set(key, static_cast<long>(value)); }
  Json& set(const std::string& key, bool value);
  Json& set(const std::string& key, const std::string& value);
  Json& set(const std::string& key, const char* value) { return set(key, std::string(value)); }
  Json& set(const std::string& key, const Json& object);
  Json& set(const std::string& key, const std::vector<double>& values);
  std::string str(int indent = 0) const;
  static std::string quote(const std::string& s);

 private:
  std::vector<std::pair<std::string, std::string>> items_;  // key, already-encoded value
};

// Writes text to `path` through a temporary file and a rename (rank 0 only).
PetscErrorCode WriteTextFileAtomic(const std::string& path, const std::string& text);

bool FileExists(const std::string& path);
bool RegularFileExists(const std::string& path);
std::string FileExtension(const std::string& path);  // lower case, without the dot
std::string BaseName(const std::string& path);        // file name without folder and extension
std::string FormatReal(double v);                     // shortest round-trip decimal form
int MakeDirs(const std::string& path);                // mkdir -p; 0 on success
int RemoveTree(const std::string& path);              // rm -rf; 0 on success
std::vector<std::string> SplitString(const std::string& s, char sep);

// Rank 0's `text` on every rank (a message, a path decided on rank 0).
PetscErrorCode BroadcastString(MPI_Comm comm, std::string& text);

// MPI_Init has hwloc discover the machine; its OpenGL component probes X displays at
// "localhost:N", and where "localhost" is not in /etc/hosts (a fresh minimal Debian, a container)
// each probe waits for DNS: 5 s per process, measured in a debootstrap chroot (0.36 s without it).
// Call before PetscInitialize: excludes that component unless the user set HWLOC_COMPONENTS.
void QuietHwlocGlProbe();

// All options in force, as (name without dash, value) pairs in the order PETSc holds them.
PetscErrorCode OptionsInForce(std::vector<std::pair<std::string, std::string>>& options);

}  // namespace breakout
