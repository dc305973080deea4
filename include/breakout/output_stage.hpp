// The output folder of a run, and the rule that keeps a user's files safe.
//
// Everything a run writes goes to a hidden staging folder beside the output folder
// (`.NAME.partial-PID`); commit() moves it into place with rename(2) (atomic on one file
// system) only once the run has succeeded, abort() removes it. A failed run therefore leaves no
// file behind.
//
// The rule (issue 15): a run replaces only a folder that breakout wrote, and never deletes a file
// it did not write.
//   * breakout's folders carry a manifest, `.breakout-manifest`, listing every file the run (or
//     one of breakout's plot scripts, scripts/plotsave.py) put there. A folder of an older
//     version is recognised by its summary.json (breakout's version and its "files" list).
//   * open() refuses, before any work, an -output_dir that is not empty and not breakout's, or
//     breakout's but holding a file that is not in its manifest; and it refuses `/`, the current
//     directory, the home folder, the source tree, and any folder that contains one of them.
//   * commit() checks the old folder again (files may have appeared during the run) and removes
//     only the files its manifest lists.
//   * Staging folders of a run that was killed (`.NAME.partial-PID` whose process is gone) are
//     reported and removed by the next run into the same place (kept if they hold a checkpoint,
//     checkpoint.hpp, until a run continued from it has finished); an earlier output moved aside by
//     a run killed inside commit (`...partial-PID.previous`) is put back.
#pragma once
#include <petscsys.h>

#include <string>
#include <vector>

namespace breakout {

// The manifest's file name inside an output folder.
extern const char* const kOutputManifest;

// Why breakout may not write into `dir` (empty: it may). Also used by the tests.
//   `sourceDir`: the source tree to protect (BREAKOUT_SOURCE_DIR for the executable).
std::string OutputFolderRefusal(const std::string& dir, const std::string& sourceDir);

// A staging folder `.LEAF.partial-PID` whose run is gone: written on this host (its manifest says
// which), and the process `pid` is not running (a zombie is gone) or is this one (pids repeat).
// Also used by -restart to find a killed run's checkpoint (checkpoint.cpp).
bool StagingRunGone(const std::string& folder, long pid);

// The files of `dir` that breakout wrote, by its manifest (or an old version's summary.json);
// `recognised` is false when the folder is not breakout's.
std::vector<std::string> OutputFolderFiles(const std::string& dir, bool& recognised);

class OutputStage {
 public:
  OutputStage() = default;
  OutputStage(const OutputStage&) = delete;
  OutputStage& operator=(const OutputStage&) = delete;
  PetscErrorCode open(MPI_Comm comm, const std::string& finalDir);
  std::string path(const std::string& name) const { return staging_ + "/" + name; }
  const std::string& finalDir() const { return final_; }
  std::string finalPath(const std::string& name) const { return final_ + "/" + name; }
  PetscErrorCode commit();
  void abort();
  bool isOpen() const { return !staging_.empty(); }
  ~OutputStage() { abort(); }

 private:
  MPI_Comm comm_ = MPI_COMM_NULL;
  std::string final_, staging_;
};

}  // namespace breakout
