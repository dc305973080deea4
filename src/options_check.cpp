// Unknown options are errors: see include/breakout/options_check.hpp.
#include "breakout/options_check.hpp"

#include <algorithm>
#include <cstdarg>
#include <cstdio>
#include <set>
#include <sstream>

namespace breakout {

namespace {

std::string& CapturedText() {
  static std::string text;
  return text;
}

std::set<std::string>& Registered() {
  static std::set<std::string> names;
  return names;
}

std::vector<std::string>& RegisteredSorted() {
  static std::vector<std::string> names;
  return names;
}

PetscErrorCode (*SavedHelpPrintf)(MPI_Comm, const char[], ...) = nullptr;
bool warnOnly = false;
std::set<std::string> reported;  // warned about already (a warning is given once)

PetscErrorCode CaptureHelp(MPI_Comm, const char format[], ...) {
  char buf[8192];
  va_list args;
  va_start(args, format);
  std::vsnprintf(buf, sizeof buf, format, args);
  va_end(args);
  CapturedText() += buf;
  return 0;
}

// PETSc prints the choices of a type option (PetscFunctionListPrintTypes) to stdout through
// PetscVFPrintf, not PetscHelpPrintf: while capturing, stdout goes to the capture too.
PetscErrorCode (*SavedVFPrintf)(FILE*, const char[], va_list) = nullptr;

PetscErrorCode CaptureStdout(FILE* fd, const char format[], va_list args) {
  if (fd != PETSC_STDOUT) return SavedVFPrintf(fd, format, args);
  char buf[8192];
  std::vsnprintf(buf, sizeof buf, format, args);
  CapturedText() += buf;
  return 0;
}

// PETSc's help lines read "  -name <default>: text" (and "  -name <default> (choose one of) ...").
void ParseCaptured() {
  std::istringstream in(CapturedText());
  for (std::string line; std::getline(in, line);) {
    const auto dash = line.find_first_not_of(' ');
    if (dash == std::string::npos || dash == 0 || line[dash] != '-') continue;
    const auto end = line.find_first_of(" <:", dash);
    const std::string name = line.substr(dash, end == std::string::npos ? std::string::npos : end - dash);
    if (name.size() > 1) Registered().insert(name);
  }
  CapturedText().clear();
  RegisteredSorted().assign(Registered().begin(), Registered().end());
}

bool StartsWith(const std::string& s, const std::string& prefix) { return s.compare(0, prefix.size(), prefix) == 0; }

// Options PETSc itself reads only in PetscFinalize (they are never "used" during a run).
bool ReadAtFinalize(const std::string& name) {
  for (const char* n : {"options_left", "options_view", "options_monitor", "log_view", "log_summary", "log_all",
                        "log_trace", "log_mpe", "log_perfstubs", "memory_view", "malloc_dump", "malloc_view",
                        "malloc_debug", "malloc_test", "objects_dump", "help", "version", "on_error_abort", "citations",
                        "get_total_flops", "x_virtual", "mpidump", "nox_warning", "nox"})
    if (name == n || StartsWith(name, std::string(n) + "_")) return true;
  return false;
}

// Options of a PETSc object that it reads when it solves, not when it reads its options: viewers,
// the converged-reason report, the factorisation package's own options (-darcy_mat_mumps_icntl_4).
bool ReadAtSolve(const std::string& name) {
  for (const char* s : {"_view", "converged_reason", "_mat_mumps_", "_mat_superlu", "_mat_strumpack", "_mat_umfpack",
                        "_mat_cholmod", "_mat_klu", "_mat_pastix"})
    if (name.find(s) != std::string::npos) return true;
  return false;
}

size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diagonal = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

}  // namespace

OptionsCapture::OptionsCapture(bool typeLists) {
  PetscBool has = PETSC_FALSE;
  PetscOptionsHasName(nullptr, nullptr, "-help", &has);
  helpWasSet_ = has;
  if (helpWasSet_ || SavedHelpPrintf) return;  // (SavedHelpPrintf set: a capture is on)  // -help prints for the user; no nested capture
  SavedHelpPrintf = PetscHelpPrintf;
  PetscHelpPrintf = CaptureHelp;
  if (typeLists) SavedVFPrintf = PetscVFPrintf, PetscVFPrintf = CaptureStdout;
  PetscOptionsSetValue(nullptr, "-help", nullptr);
  active_ = true;
}

OptionsCapture::~OptionsCapture() { finish(); }

PetscErrorCode OptionsCapture::finish() {
  PetscFunctionBeginUser;
  if (!active_) PetscFunctionReturn(0);
  active_ = false;
  PetscHelpPrintf = SavedHelpPrintf;
  SavedHelpPrintf = nullptr;
  if (SavedVFPrintf) PetscVFPrintf = SavedVFPrintf;
  SavedVFPrintf = nullptr;
  PetscCall(PetscOptionsClearValue(nullptr, "-help"));
  ParseCaptured();
  PetscFunctionReturn(0);
}

const std::vector<std::string>& RegisteredOptionNames() { return RegisteredSorted(); }

PetscErrorCode UnusedOptionsFromOptions(MPI_Comm comm) {
  const char* modes[] = {"error", "warn"};
  PetscInt mode = warnOnly ? 1 : 0;
  PetscFunctionBeginUser;
  PetscOptionsBegin(comm, "", "Checking the options", "breakout");
  PetscCall(PetscOptionsEList("-unused_options",
                              "An option that nothing reads: error (stop before any work, naming the closest registered "
                              "option) or warn (say so and go on)",
                              "", modes, 2, modes[mode], &mode, nullptr));
  PetscOptionsEnd();
  warnOnly = mode == 1;
  PetscFunctionReturn(0);
}

const std::vector<LateOptionPrefix>& LateOptionPrefixes() {
  static const std::vector<LateOptionPrefix> prefixes = {
      {"dm_", "the mesh's reading"},
      {"petscpartitioner_", "the mesh's distribution"},
      {"darcy_snes_", "the Darcy solver's set-up"},
      {"darcy_ksp_", "the Darcy solver's set-up"},
      {"darcy_pc_", "the Darcy solver's set-up"},
      {"darcy_mat_", "the Darcy solver's set-up"},
      {"mech_snes_", "the static FE solver's set-up"},
      {"mech_ksp_", "the static FE solver's set-up"},
      {"mech_pc_", "the static FE solver's set-up"},
      {"mech_mat_", "the static FE solver's set-up"},
      {"fdem_ts_", "the FDEM time stepper's set-up"},
  };
  return prefixes;
}

std::string NearestOption(const std::string& name, const std::vector<std::string>& candidates) {
  std::string best;
  size_t bestDistance = std::string::npos;
  for (const auto& c : candidates) {
    const size_t d = EditDistance(name, c);
    if (d < bestDistance) bestDistance = d, best = c;
  }
  return best;
}

std::string ClosestOption(const std::string& name, const std::vector<std::string>& candidates) {
  const std::string best = NearestOption(name, candidates);
  // Close enough to be a typo of it: at most a third of the name's letters differ.
  return !best.empty() && EditDistance(name, best) <= std::max<size_t>(2, name.size() / 3) ? best : "";
}

PetscErrorCode CheckOptionsConsumed(MPI_Comm comm, const std::vector<PendingOptions>& stillToRead, const char* when) {
  PetscInt n = 0;
  char **names = nullptr, **values = nullptr;
  PetscFunctionBeginUser;
  PetscCall(PetscOptionsLeftGet(nullptr, &n, &names, &values));
  std::vector<std::pair<std::string, std::string>> unused;
  for (PetscInt i = 0; i < n; ++i) {
    std::string name = names[i] ? names[i] : "";
    if (!name.empty() && name[0] == '-') name.erase(0, 1);
    if (name.empty() || ReadAtFinalize(name) || reported.count(name)) continue;
    bool later = false;
    for (const auto& p : stillToRead) later |= StartsWith(name, p.prefix) && (p.all || ReadAtSolve(name));
    if (!later) unused.emplace_back(name, values[i] ? values[i] : "");
  }
  PetscCall(PetscOptionsLeftRestore(nullptr, &n, &names, &values));
  if (unused.empty()) PetscFunctionReturn(0);
  std::string message;
  for (const auto& [name, value] : unused) {
    const std::string closest = ClosestOption("-" + name, RegisteredOptionNames());
    const std::string nearest = closest.empty() ? NearestOption("-" + name, RegisteredOptionNames()) : "";
    std::string what = ": no such option";
    for (const auto& p : LateOptionPrefixes())
      if (StartsWith(name, p.prefix))
        what = std::string(": not read by this run (such options are read at ") + p.readAt + ", if the run has one)";
    message += (message.empty() ? "" : "; ") + ("-" + name) + (value.empty() ? "" : " " + value) + what +
               (!closest.empty() ? ", did you mean " + closest + "?"
                : !nearest.empty() ? " (the nearest registered option is " + nearest + "; breakout -help lists them all)"
                                   : " (breakout -help lists them)");
    reported.insert(name);
  }
  if (warnOnly) {
    PetscCall(PetscPrintf(comm, "breakout: warning: %s that nothing read (checked %s): %s (-unused_options warn: going on)\n",
                          unused.size() == 1 ? "an option" : "options", when, message.c_str()));
    PetscFunctionReturn(0);
  }
  SETERRQ(comm, PETSC_ERR_USER_INPUT, "%s (checked %s; -unused_options warn lets such a run go on)", message.c_str(), when);
}

}  // namespace breakout
