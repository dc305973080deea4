// Checkpoint and restart of an FDEM run (docs/checkpoint.md; issue 17, item 5, on one rank).
//
// A checkpoint is one file, `checkpoint.bin` in the run's output folder, written atomically
// (a temporary file renamed over the last one):
//   magic "BRKCKPT1", format, byte-order mark, sizes of size_t and double, breakout's version,
//   the options in force (those a restart may change excluded, see kRestartMayChange),
//   the FDEM mesh's fingerprint, the payload's length, the payload (the TS step and time, the
//   system's state, the run's context, the CSV histories), and an FNV-1a checksum of all before.
// A restart (-restart DIR) reads it before any work and refuses, naming what differs, a folder
// without a checkpoint, a truncated or corrupt file, another version or machine type, other
// options, and (once the mesh is built) another mesh.
#pragma once
#include <petscsys.h>

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace breakout {

// The options a restart may give differently from the run it continues: where the output goes,
// how long to run on, how often to checkpoint, snapshot and report.
extern const char* const kRestartMayChange[];

struct FdemCheckpoint {
  // Writing: -checkpoint_every steps, -checkpoint_wall seconds, and at a SIGTERM or SIGUSR1.
  std::string path;      // this run's checkpoint file (in its staging folder)
  std::string options;   // CheckpointedOptions of the options given (before the run adds its own)
  PetscInt every = 0;    // 0: not by steps
  double wallSeconds = 0;  // 0: not by wall time
  // Restart: -restart DIR.
  std::string restartDir;           // as given
  std::string restartFile;          // the file read: DIR/checkpoint.bin, or a killed run's staging copy
  bool restartFromStaging = false;  // ... the latter (removed once this run has committed)
  std::string payload;              // the state, read and checked before any work
  std::uint64_t meshFingerprint = 0;  // of the run that wrote it
  // What happened in this run.
  long written = 0;         // checkpoints written
  PetscInt lastStep = -1;   // the step of the last one
  PetscInt restartStep = -1;  // the step this run continued from
  int signal = 0;           // the signal that stopped the run (0: none)
  bool wanted() const { return every > 0 || wallSeconds > 0; }
};

// -checkpoint_every, -checkpoint_wall, -restart (registered once, here).
PetscErrorCode CheckpointOptionsFromOptions(MPI_Comm comm, FdemCheckpoint& c);

// Writes the checkpoint file c.path (rank 0; atomic: a temporary file renamed over it).
PetscErrorCode WriteCheckpointFile(const FdemCheckpoint& c, std::uint64_t meshFingerprint, const std::string& payload);

// Reads the checkpoint of c.restartDir into c (payload, meshFingerprint, restartFile), or stops
// with a message naming the option and what is wrong (c.options: this run's, to compare).
PetscErrorCode ReadCheckpointFile(MPI_Comm comm, FdemCheckpoint& c);

// The options of `options` that the checkpoint records (kRestartMayChange left out), sorted,
// one "name value" per line.
std::string CheckpointedOptions(const std::vector<std::pair<std::string, std::string>>& options);

}  // namespace breakout
