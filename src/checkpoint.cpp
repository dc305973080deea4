// Checkpoint files: the header, the checks of a restart, and where a killed run's checkpoint is
// found (include/breakout/checkpoint.hpp, docs/checkpoint.md).
#include "breakout/checkpoint.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

#include "breakout/archive.hpp"
#include "breakout/output_stage.hpp"
#include "breakout/util.hpp"

namespace breakout {

const char* const kRestartMayChange[] = {"restart", "checkpoint_every", "checkpoint_wall", "output_dir",
                                         "output_series_every", "fdem_max_steps", "fdem_max_time",
                                         "fdem_stop_at_solids", "fdem_stop_at_onset",  // (the length too)
                                         "fdem_monitor_seconds", "quiet", "options_file", "log_view",
                                         // set by breakout itself (options.yaml records it): not a choice
                                         "dm_plex_gmsh_use_regions", nullptr};

namespace {

constexpr char kMagic[8] = {'B', 'R', 'K', 'C', 'K', 'P', 'T', '1'};
// The state's layout: 2 since the contact list keeps the pairs its last search excluded and the
// system its exclusion marks (ContactSearch::readmit); a format-1 file is refused by name.
constexpr std::uint32_t kFormat = 2, kByteOrder = 0x01020304u;
const char* const kFileName = "checkpoint.bin";

bool MayChange(const std::string& name) {
  for (const char* const* p = kRestartMayChange; *p; ++p)
    if (name == *p) return true;
  return false;
}

std::string ReadBinary(const std::string& path, bool& ok) {
  std::ifstream f(path, std::ios::binary);
  ok = f.good();
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

// The checkpoint of a run into DIR that was killed before it could commit: the newest
// `.LEAF.partial-PID/checkpoint.bin` beside DIR whose process is gone (output_stage.cpp's naming).
std::string KilledRunCheckpoint(const std::string& dir) {
  std::string d = dir;
  while (d.size() > 1 && d.back() == '/') d.pop_back();
  const auto slash = d.find_last_of('/');
  const std::string parent = slash == std::string::npos ? "." : slash == 0 ? "/" : d.substr(0, slash);
  const std::string leaf = slash == std::string::npos ? d : d.substr(slash + 1);
  const std::string prefix = "." + leaf + ".partial-";
  std::string best;
  time_t newest = 0;
  DIR* h = opendir(parent.c_str());
  if (!h) return "";
  while (const dirent* e = readdir(h)) {
    const std::string name = e->d_name;
    if (name.compare(0, prefix.size(), prefix) != 0) continue;
    // `PID`, or `PID.keptTIME` (moved aside by a run that had the same pid: output_stage.cpp)
    std::string pid = name.substr(prefix.size());
    const auto kept = pid.find(".kept");
    const bool movedAside = kept != std::string::npos;
    if (movedAside) pid.resize(kept);
    if (pid.empty() || pid.find_first_not_of("0123456789") != std::string::npos) continue;
    if (!movedAside && !StagingRunGone(parent + "/" + name, std::atol(pid.c_str()))) continue;  // running, or another host's
    const std::string file = parent + "/" + name + "/" + kFileName;
    struct stat st;
    if (stat(file.c_str(), &st) == 0 && S_ISREG(st.st_mode) && (best.empty() || st.st_mtime > newest))
      best = file, newest = st.st_mtime;
  }
  closedir(h);
  return best;
}

}  // namespace

std::string CheckpointedOptions(const std::vector<std::pair<std::string, std::string>>& options) {
  std::map<std::string, std::string> kept;
  for (const auto& [name, value] : options)
    if (!MayChange(name)) kept[name] = value;  // the last value given wins, as in PETSc
  std::string s;
  for (const auto& [name, value] : kept) s += name + " " + value + "\n";
  return s;
}

PetscErrorCode CheckpointOptionsFromOptions(MPI_Comm comm, FdemCheckpoint& c) {
  char dir[PETSC_MAX_PATH_LEN] = "";
  PetscFunctionBeginUser;
  PetscOptionsBegin(comm, nullptr, "Checkpoint and restart (FDEM runs, one rank)", "breakout");
  PetscCall(PetscOptionsInt("-checkpoint_every",
                            "Write the whole FDEM state to checkpoint.bin in the output folder every this many steps, and "
                            "at the end (0: only at a SIGTERM or SIGUSR1)",
                            "", c.every, &c.every, nullptr));
  PetscCall(PetscOptionsReal("-checkpoint_wall",
                             "... and every this many seconds of wall time (0: not by wall time) [s]", "", c.wallSeconds,
                             &c.wallSeconds, nullptr));
  PetscCall(PetscOptionsString("-restart",
                               "Continue the FDEM run whose output folder (or whose killed run's staging folder beside "
                               "it) holds checkpoint.bin; the same options, but for the output folder and how long to run",
                               "", dir, dir, sizeof dir, nullptr));
  PetscOptionsEnd();
  PetscCheck(c.every >= 0, comm, PETSC_ERR_USER_INPUT, "-checkpoint_every must be >= 0 (steps), got %" PetscInt_FMT,
             c.every);
  PetscCheck(c.wallSeconds >= 0, comm, PETSC_ERR_USER_INPUT, "-checkpoint_wall must be >= 0 (seconds), got %g",
             c.wallSeconds);
  c.restartDir = dir;
  PetscFunctionReturn(0);
}

PetscErrorCode WriteCheckpointFile(const FdemCheckpoint& c, std::uint64_t meshFingerprint, const std::string& payload) {
  PetscFunctionBeginUser;
  const std::string& path = c.path;
  std::string options = c.options;
  ArchiveWriter w;
  char magic[8];
  std::memcpy(magic, kMagic, 8);
  std::uint32_t format = kFormat, order = kByteOrder, sizeT = sizeof(std::size_t), sizeD = sizeof(double);
  std::string version = BREAKOUT_VERSION;
  std::uint64_t mesh = meshFingerprint, length = payload.size();
  w(magic, format, order, sizeT, sizeD, version, options, mesh, length);
  std::string& bytes = w.bytes();
  bytes += payload;
  std::uint64_t sum = Fnv1a(bytes.data(), bytes.size());
  bytes.append(reinterpret_cast<const char*>(&sum), sizeof sum);
  // Written, flushed to the disk (fsync), then renamed over the last one: a crash at any point
  // leaves the previous checkpoint or this one whole.
  const std::string tmp = path + ".tmp";
  const int fd = open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  PetscCheck(fd >= 0, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "cannot write the checkpoint %s: %s", tmp.c_str(),
             std::strerror(errno));
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    done += static_cast<std::size_t>(n);
  }
  const bool ok = done == bytes.size() && fsync(fd) == 0;
  const int err = errno;
  close(fd);
  PetscCheck(ok, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "writing the checkpoint %s failed: %s", tmp.c_str(),
             std::strerror(err));
  PetscCheck(std::rename(tmp.c_str(), path.c_str()) == 0, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE,
             "cannot rename %s to %s: %s", tmp.c_str(), path.c_str(), std::strerror(errno));
  const std::string folder = path.substr(0, path.find_last_of('/'));
  if (const int dfd = open(folder.c_str(), O_RDONLY | O_DIRECTORY); dfd >= 0) fsync(dfd), close(dfd);  // the rename
  PetscFunctionReturn(0);
}

PetscErrorCode ReadCheckpointFile(MPI_Comm comm, FdemCheckpoint& c) {
  PetscFunctionBeginUser;
  const std::string& dir = c.restartDir;
  PetscCheck(FileExists(dir) || !KilledRunCheckpoint(dir).empty(), comm, PETSC_ERR_FILE_OPEN,
             "-restart %s: no such folder", dir.c_str());
  // The folder's own checkpoint, or a killed run's into it if that is newer (the run was continued
  // into the same folder, then killed).
  const std::string own = dir + "/" + kFileName, killed = KilledRunCheckpoint(dir);
  PetscCheck(RegularFileExists(own) || !killed.empty(), comm, PETSC_ERR_FILE_OPEN,
             "-restart %s: the folder holds no %s (a run writes one with -checkpoint_every or -checkpoint_wall, or "
             "when it receives SIGTERM or SIGUSR1), and no killed run into it left one",
             dir.c_str(), kFileName);
  struct stat a, b;
  c.restartFromStaging = !killed.empty() && (!RegularFileExists(own) ||
                                             (stat(own.c_str(), &a) == 0 && stat(killed.c_str(), &b) == 0 &&
                                              b.st_mtime > a.st_mtime));
  c.restartFile = c.restartFromStaging ? killed : own;
  bool ok = false;
  const std::string bytes = ReadBinary(c.restartFile, ok);
  PetscCheck(ok, comm, PETSC_ERR_FILE_READ, "-restart %s: cannot read %s", dir.c_str(), c.restartFile.c_str());
  const char* file = c.restartFile.c_str();
  PetscCheck(bytes.size() >= 8 + sizeof(std::uint64_t) && std::memcmp(bytes.data(), kMagic, 8) == 0, comm,
             PETSC_ERR_FILE_UNEXPECTED, "-restart %s: %s is not a breakout checkpoint", dir.c_str(), file);
  std::uint64_t sum;
  std::memcpy(&sum, bytes.data() + bytes.size() - sizeof sum, sizeof sum);
  ArchiveReader r(bytes.data(), bytes.size() - sizeof sum);
  char magic[8];
  std::uint32_t format = 0, order = 0, sizeT = 0, sizeD = 0;
  std::string version, written;
  std::uint64_t length = 0;
  r(magic, format, order, sizeT, sizeD);
  PetscCheck(!r.failed() && format == kFormat, comm, PETSC_ERR_FILE_UNEXPECTED,
             "-restart %s: %s has checkpoint format %u; this breakout reads format %u", dir.c_str(), file, format, kFormat);
  PetscCheck(order == kByteOrder && sizeT == sizeof(std::size_t) && sizeD == sizeof(double), comm,
             PETSC_ERR_FILE_UNEXPECTED, "-restart %s: %s was written on another machine type (byte order or type sizes)",
             dir.c_str(), file);
  r(version, written, c.meshFingerprint, length);
  PetscCheck(!r.failed() && length == r.left(), comm, PETSC_ERR_FILE_UNEXPECTED,
             "-restart %s: %s is truncated (%zu bytes; its header announces a state of %llu bytes)", dir.c_str(), file,
             bytes.size(), static_cast<unsigned long long>(length));
  PetscCheck(Fnv1a(bytes.data(), bytes.size() - sizeof sum) == sum, comm, PETSC_ERR_FILE_UNEXPECTED,
             "-restart %s: %s is corrupt (its checksum does not match)", dir.c_str(), file);
  PetscCheck(version == BREAKOUT_VERSION, comm, PETSC_ERR_USER_INPUT,
             "-restart %s: the checkpoint was written by breakout %s; this is breakout %s, whose state may differ",
             dir.c_str(), version.c_str(), BREAKOUT_VERSION);
  const std::string& now = c.options;
  {  // a checkpoint of a build that recorded an option now free to change (a stop) keeps it out
    std::istringstream in(written);
    std::string line, kept;
    while (std::getline(in, line))
      if (!MayChange(line.substr(0, line.find(' ')))) kept += line + "\n";
    written = kept;
  }
  if (now != written) {  // name the options that differ, both ways
    std::map<std::string, std::string> a, b;
    auto parse = [](const std::string& s, std::map<std::string, std::string>& m) {
      std::istringstream in(s);
      std::string line;
      while (std::getline(in, line)) {
        const auto sp = line.find(' ');
        m[line.substr(0, sp)] = sp == std::string::npos ? "" : line.substr(sp + 1);
      }
    };
    parse(written, a), parse(now, b);
    std::string diff;
    int shown = 0;
    for (const auto& [k, v] : a) {
      const auto it = b.find(k);
      if (it == b.end() || it->second != v) {
        if (shown++ < 6) diff += "\n  -" + k + ": checkpoint '" + v + "', now " + (it == b.end() ? "not given" : "'" + it->second + "'");
      }
    }
    for (const auto& [k, v] : b)
      if (!a.count(k) && shown++ < 6) diff += "\n  -" + k + ": not in the checkpoint's run, now '" + v + "'";
    SETERRQ(comm, PETSC_ERR_USER_INPUT,
            "-restart %s: this run's options differ from those of the run that wrote the checkpoint (only the output "
            "folder, the run's length and how often it checkpoints, snapshots and reports may change; %s lists the "
            "run's options):%s",
            dir.c_str(), (dir + "/options.yaml").c_str(), diff.c_str());
  }
  c.payload.assign(bytes.data() + (bytes.size() - sizeof sum - length), length);
  PetscFunctionReturn(0);
}

}  // namespace breakout
