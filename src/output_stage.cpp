// The output folder rule: see include/breakout/output_stage.hpp.
#include "breakout/output_stage.hpp"

#include <dirent.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <set>
#include <sstream>

#include "breakout/util.hpp"

namespace breakout {

const char* const kOutputManifest = ".breakout-manifest";

namespace {

const char* const kManifestHeader =
    "# breakout output folder: breakout (a run, or one of its plot scripts) wrote every file listed here.\n"
    "# The next run into this folder replaces them; it refuses the folder if it holds any other file.\n";

// Plot files that scripts/ wrote into output folders before the manifest existed (old versions),
// each with the data file it is drawn from: a figure counts as breakout's only beside its data.
const std::pair<const char*, const char*> kLegacyPlots[] = {{"profile.png", "profile.csv"},
                                                            {"fields.png", "fields.h5"},
                                                            {"solids.png", "solids.csv"},
                                                            {"fracture.png", "series.h5"},
                                                            {"coupling.png", "fields.h5"}};

std::vector<std::string> ListFolder(const std::string& dir) {
  std::vector<std::string> names;
  if (DIR* d = opendir(dir.c_str())) {
    while (dirent* e = readdir(d))
      if (std::strcmp(e->d_name, ".") && std::strcmp(e->d_name, "..")) names.emplace_back(e->d_name);
    closedir(d);
  }
  std::sort(names.begin(), names.end());
  return names;
}

std::string CurrentDirectory() {
  char cwd[PATH_MAX];
  return getcwd(cwd, sizeof cwd) ? cwd : "";
}

// `path` with "." and "x/.." taken out and no trailing slash, as written (relative stays relative).
std::string LexicallyNormal(const std::string& path) {
  const bool absolute = !path.empty() && path[0] == '/';
  std::vector<std::string> parts;
  for (const auto& part : SplitString(path, '/')) {
    if (part.empty() || part == ".") continue;
    if (part == ".." && !parts.empty() && parts.back() != "..") parts.pop_back();
    else if (!(part == ".." && absolute && parts.empty())) parts.push_back(part);
  }
  std::string out = absolute ? "/" : "";
  for (size_t i = 0; i < parts.size(); ++i) out += (i ? "/" : "") + parts[i];
  return out.empty() ? "." : out;
}

// The absolute path with symbolic links resolved, for a path that may not exist yet (its nearest
// existing ancestor is resolved and the rest appended).
std::string ResolvedPath(const std::string& path) {
  std::string abs = LexicallyNormal(!path.empty() && path[0] == '/' ? path : CurrentDirectory() + "/" + path);
  std::string rest;
  while (true) {
    char buf[PATH_MAX];
    if (realpath(abs.c_str(), buf)) {
      std::string r = buf;
      if (!rest.empty()) r += (r == "/" ? "" : "/") + rest;
      return r;
    }
    const auto slash = abs.find_last_of('/');
    if (slash == std::string::npos || abs.size() <= 1) return path;
    const std::string leaf = abs.substr(slash + 1);
    abs = slash == 0 ? "/" : abs.substr(0, slash);
    if (leaf.empty() || leaf == ".") continue;
    if (leaf == "..") return path;  // cannot resolve a missing folder's parent: leave it as given
    rest = rest.empty() ? leaf : leaf + "/" + rest;
  }
}

// `ancestor` is `path` or a folder that contains it.
bool Contains(const std::string& ancestor, const std::string& path) {
  if (ancestor.empty()) return false;
  if (ancestor == "/" || ancestor == path) return true;
  return path.size() > ancestor.size() && path.compare(0, ancestor.size(), ancestor) == 0 && path[ancestor.size()] == '/';
}

std::string ReadText(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

// The keys of summary.json's "files" object (written by Json::str: "name": "path" pairs).
std::vector<std::string> SummaryFiles(const std::string& text, bool& isBreakout) {
  std::vector<std::string> names;
  const auto files = text.find("\"files\": {");
  isBreakout = text.find("\"versions\"") != std::string::npos && text.find("\"breakout\":") != std::string::npos &&
               files != std::string::npos;
  if (!isBreakout) return names;
  const auto end = text.find('}', files);
  std::vector<std::string> strings;
  for (size_t i = text.find('{', files) + 1; i < end && i < text.size(); ++i) {
    if (text[i] != '"') continue;
    std::string s;
    for (++i; i < text.size() && text[i] != '"'; ++i) s += text[i] == '\\' && i + 1 < text.size() ? text[++i] : text[i];
    strings.push_back(s);
  }
  for (size_t i = 0; i < strings.size(); i += 2) names.push_back(strings[i]);
  return names;
}

bool SafeName(const std::string& name) {
  return !name.empty() && name != "." && name != ".." && name.find('/') == std::string::npos;
}

std::string NameList(const std::vector<std::string>& names) {
  std::string s;
  for (size_t i = 0; i < names.size() && i < 4; ++i) s += (i ? ", " : "") + names[i];
  if (names.size() > 4) s += " and " + std::to_string(names.size() - 4) + " more";
  return s;
}

std::string HostName() {
  char host[256] = "";
  gethostname(host, sizeof host - 1);
  return host;
}

// A zombie (killed, not yet reaped by its parent) is gone for this purpose.
bool ProcessAlive(long pid) {
  if (pid <= 0 || (kill(static_cast<pid_t>(pid), 0) != 0 && errno != EPERM)) return false;
  const std::string stat = ReadText("/proc/" + std::to_string(pid) + "/stat");
  const auto paren = stat.rfind(')');
  return paren == std::string::npos || paren + 2 >= stat.size() || stat[paren + 2] != 'Z';
}

// Removes the files of an earlier breakout output that its manifest lists, then the folder if
// it is empty. Returns false when the folder had to stay (it holds other files).
bool RemoveBreakoutFolder(const std::string& dir) {
  bool recognised = false;
  for (const auto& name : OutputFolderFiles(dir, recognised)) {
    struct stat st;
    // breakout writes files only: a listed name that is a folder is not removed (nor what it holds).
    for (const std::string& file : {dir + "/" + name, dir + "/." + name + ".tmp"})
      if (SafeName(name) && lstat(file.c_str(), &st) == 0 && !S_ISDIR(st.st_mode)) unlink(file.c_str());
  }
  unlink((dir + "/" + kOutputManifest).c_str());
  return rmdir(dir.c_str()) == 0;
}

}  // namespace

bool StagingRunGone(const std::string& folder, long pid) {
  // A staging folder written on another host (a shared file system) is not ours to judge.
  const std::string manifest = ReadText(folder + "/" + kOutputManifest), host = HostName();
  const auto at = manifest.find(" on host ");
  if (at != std::string::npos && manifest.compare(at + 9, host.size() + 1, host + "\n") != 0) return false;
  // Our own pid: a dead run's folder (pids repeat, in containers from run to run).
  return pid == static_cast<long>(getpid()) || !ProcessAlive(pid);
}

namespace {

// Staging folders `.LEAF.partial-PID[.previous]` beside the output folder whose run is gone:
// removed (or, for an earlier output moved aside inside a commit, put back). Returns the report.
std::string CleanStaleStaging(const std::string& parent, const std::string& leaf, const std::string& finalDir) {
  const std::string prefix = "." + leaf + ".partial-";
  std::string report;
  for (const auto& name : ListFolder(parent)) {
    if (name.compare(0, prefix.size(), prefix) != 0) continue;
    std::string rest = name.substr(prefix.size());
    const bool previous = rest.size() > 9 && rest.compare(rest.size() - 9, 9, ".previous") == 0;
    if (previous) rest.resize(rest.size() - 9);
    if (rest.empty() || rest.find_first_not_of("0123456789") != std::string::npos) continue;
    const long pid = std::atol(rest.c_str());
    const std::string path = parent + "/" + name;
    if (!StagingRunGone(path, pid)) continue;  // (we have not made ours yet)
    struct stat st;
    // An earlier output moved aside a moment ago may be another host's commit in progress.
    if (previous && lstat(path.c_str(), &st) == 0 && std::time(nullptr) - st.st_ctime < 600) continue;
    if (previous && !FileExists(finalDir) && std::rename(path.c_str(), finalDir.c_str()) == 0) {
      report += "output: put back " + finalDir + ", an earlier output that run " + rest + " had moved aside when it was killed\n";
    } else if (previous) {
      if (RemoveBreakoutFolder(path)) report += "output: removed " + path + ", an earlier output left by run " + rest + "\n";
    } else if (RegularFileExists(path + "/checkpoint.bin")) {  // a killed run's state: kept for -restart
      // Under our own pid (pids repeat) it moves aside, or this run would write into it.
      std::string kept = path;
      if (pid == static_cast<long>(getpid())) {
        kept = path + ".kept" + std::to_string(static_cast<long>(std::time(nullptr)));
        if (std::rename(path.c_str(), kept.c_str()) != 0) kept = path;
      }
      report += "output: kept the staging folder " + kept + " of run " + rest + ", which did not finish: it holds a "
                "checkpoint (continue the run with -restart " + finalDir + "; the folder goes once a run continued "
                "from it has finished)\n";
    } else if (RemoveTree(path) == 0) {
      report += "output: removed the staging folder " + path + " of run " + rest + ", which did not finish\n";
    }
  }
  return report;
}

std::string SplitParent(const std::string& path, std::string& leaf) {
  const auto slash = path.find_last_of('/');
  leaf = slash == std::string::npos ? path : path.substr(slash + 1);
  return slash == std::string::npos ? "." : slash == 0 ? "/" : path.substr(0, slash);
}

}  // namespace

std::vector<std::string> OutputFolderFiles(const std::string& dir, bool& recognised) {
  std::vector<std::string> names;
  recognised = false;
  const std::string manifest = dir + "/" + kOutputManifest;
  if (RegularFileExists(manifest)) {
    recognised = true;
    std::istringstream in(ReadText(manifest));
    for (std::string line; std::getline(in, line);)
      if (!line.empty() && line[0] != '#') names.push_back(line);
    return names;
  }
  if (RegularFileExists(dir + "/summary.json")) {
    names = SummaryFiles(ReadText(dir + "/summary.json"), recognised);
    if (recognised) {
      const std::set<std::string> data(names.begin(), names.end());
      for (const auto& [plot, from] : kLegacyPlots)
        if (data.count(from)) names.emplace_back(plot);
    }
  }
  return names;
}

std::string OutputFolderRefusal(const std::string& dir, const std::string& sourceDir) {
  const std::string real = ResolvedPath(dir);
  const char* home = std::getenv("HOME");
  const std::pair<std::string, const char*> guarded[] = {
      {"/", "the root folder"},
      {ResolvedPath(CurrentDirectory()), "the current directory"},
      {home && *home ? ResolvedPath(home) : "", "the home folder"},
      {sourceDir.empty() ? "" : ResolvedPath(sourceDir), "breakout's source tree"}};
  for (const auto& [path, what] : guarded)
    if (Contains(real, path))
      return "-output_dir " + dir + " is " + (real == path ? std::string("") : "a folder that contains ") + what + " (" +
             path + "): a run replaces its output folder whole, so it needs a folder of its own, e.g. -output_dir " +
             "output/<case>";
  struct stat st, parent;
  if (lstat(dir.c_str(), &st) == 0 && S_ISLNK(st.st_mode) && stat(dir.c_str(), &st) != 0)
    return "-output_dir " + dir + " is a link to a folder that does not exist";
  if (stat(dir.c_str(), &st) != 0) return "";
  if (!S_ISDIR(st.st_mode)) return "-output_dir " + dir + " exists and is not a folder";
  // The output folder is replaced by a rename beside it, which a mount point does not allow.
  if (stat((real + "/..").c_str(), &parent) == 0 && parent.st_dev != st.st_dev)
    return "-output_dir " + dir + " is a mount point: a run replaces its output folder whole, so give a folder inside "
           "it, e.g. -output_dir " + dir + "/run1";
  const auto entries = ListFolder(dir);
  if (entries.empty()) return "";
  bool recognised = false;
  const auto listed = OutputFolderFiles(dir, recognised);
  if (!recognised)
    return "-output_dir " + dir + " holds files that breakout did not write (" + NameList(entries) +
           "); a run replaces only a folder of its own. Give a new folder (e.g. -output_dir " + dir +
           "/run1) or move those files away";
  std::vector<std::string> foreign;
  const std::set<std::string> mine(listed.begin(), listed.end());
  for (const auto& e : entries) {
    // A plot script's temporary file (".NAME.tmp") of a listed figure, left by an interrupted save.
    const bool tmp = e.size() > 5 && e[0] == '.' && e.compare(e.size() - 4, 4, ".tmp") == 0 &&
                     mine.count(e.substr(1, e.size() - 5));
    struct stat es;
    const bool folder = lstat((dir + "/" + e).c_str(), &es) == 0 && S_ISDIR(es.st_mode);
    if (e != kOutputManifest && ((!mine.count(e) && !tmp) || folder)) foreign.push_back(e);
  }
  if (!foreign.empty())
    return "-output_dir " + dir + " is an earlier breakout output but also holds files breakout did not write (" +
           NameList(foreign) + "), which a run would delete: move them away or give another -output_dir";
  return "";
}

PetscErrorCode OutputStage::open(MPI_Comm comm, const std::string& finalDir) {
  PetscFunctionBeginUser;
  comm_ = comm;
  final_ = LexicallyNormal(finalDir);  // "out/." and "a/../out" name the folder they mean
  PetscMPIInt rank;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  long pid = rank == 0 ? static_cast<long>(getpid()) : 0;
  PetscCallMPI(MPI_Bcast(&pid, 1, MPI_LONG, 0, comm));
  std::string refusal, report;
  if (rank == 0) {
    refusal = OutputFolderRefusal(final_, BREAKOUT_SOURCE_DIR);
    struct stat st;
    // An -output_dir that is a link to a folder: the folder is replaced, the link stays.
    if (refusal.empty() && lstat(final_.c_str(), &st) == 0 && S_ISLNK(st.st_mode)) final_ = ResolvedPath(final_);
  }
  PetscCall(BroadcastString(comm, refusal));
  PetscCheck(refusal.empty(), comm, PETSC_ERR_USER_INPUT, "%s", refusal.c_str());
  PetscCall(BroadcastString(comm, final_));
  // Sibling of the final folder, so that rename() stays on one file system.
  std::string leaf;
  const std::string parent = SplitParent(final_, leaf);
  staging_ = parent + "/." + leaf + ".partial-" + std::to_string(pid);
  int err = 0;
  if (rank == 0) {
    report = CleanStaleStaging(parent, leaf, final_);
    err = MakeDirs(staging_);
    if (!err) {
      std::ofstream m(path(kOutputManifest));
      m << "# breakout staging folder of run " << pid << " on host " << HostName() << "\n";
      err = m.good() ? 0 : -1;
    }
  }
  PetscCall(BroadcastString(comm, report));
  if (!report.empty()) PetscCall(PetscPrintf(comm, "%s", report.c_str()));
  PetscCallMPI(MPI_Bcast(&err, 1, MPI_INT, 0, comm));
  if (err) {
    const std::string s = staging_;
    abort();
    SETERRQ(comm, PETSC_ERR_FILE_OPEN, "cannot create the output folder %s (-output_dir %s)", s.c_str(), final_.c_str());
  }
  PetscFunctionReturn(0);
}

PetscErrorCode OutputStage::commit() {
  PetscFunctionBeginUser;
  PetscMPIInt rank;
  PetscCallMPI(MPI_Comm_rank(comm_, &rank));
  PetscCallMPI(MPI_Barrier(comm_));
  int err = 0;
  std::string failed, note;
  if (rank == 0) {
    // Files may have appeared in the old folder while the run went on: the rule is checked again.
    failed = OutputFolderRefusal(final_, BREAKOUT_SOURCE_DIR);
    if (!failed.empty()) err = EEXIST;
    if (!err) {  // the manifest: every file of the staging folder is breakout's
      std::ofstream m(path(kOutputManifest));
      m << kManifestHeader;
      for (const auto& name : ListFolder(staging_))
        if (name != kOutputManifest) m << name << "\n";
      if (!m.good()) err = EIO, failed = "cannot write " + path(kOutputManifest);
    }
    // The staging folder becomes the output folder in one rename; an earlier output is moved aside
    // first and its files removed after, so none of them survives next to the new ones.
    const std::string old = staging_ + ".previous";
    const bool existed = FileExists(final_);
    std::string leaf;
    const std::string parent = SplitParent(final_, leaf);
    if (!err && MakeDirs(parent) != 0) err = errno, failed = "cannot create " + parent;
    if (!err && existed && std::rename(final_.c_str(), old.c_str()) != 0)
      err = errno, failed = "cannot move the earlier output aside: " + std::string(std::strerror(err));
    if (!err && std::rename(staging_.c_str(), final_.c_str()) != 0) {
      err = errno, failed = std::strerror(err);
      if (existed) std::rename(old.c_str(), final_.c_str());  // put the earlier run back
    } else if (!err && existed && !RemoveBreakoutFolder(old)) {
      note = "output: kept " + old + ": files appeared in the earlier output during the run\n";
    }
    if (err) RemoveTree(staging_);
  }
  PetscCall(BroadcastString(comm_, note));
  if (!note.empty()) PetscCall(PetscPrintf(comm_, "%s", note.c_str()));
  PetscCallMPI(MPI_Bcast(&err, 1, MPI_INT, 0, comm_));
  PetscCall(BroadcastString(comm_, failed));
  if (err) {
    staging_.clear();
    SETERRQ(comm_, err == EEXIST ? PETSC_ERR_USER_INPUT : PETSC_ERR_FILE_WRITE, "cannot move the output into %s: %s",
            final_.c_str(), failed.c_str());
  }
  staging_.clear();
  PetscFunctionReturn(0);
}

void OutputStage::abort() {
  if (staging_.empty()) return;
  int rank = 0;
  if (!MpiFinalized()) MPI_Comm_rank(comm_, &rank);
  if (rank == 0) RemoveTree(staging_);
  staging_.clear();
}

}  // namespace breakout
