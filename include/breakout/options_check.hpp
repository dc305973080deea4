// Unknown options are errors (issue 15): an option that nothing read stops the run with its name
// and the closest registered option, before anything is computed or written.
//
// The names breakout registers are learnt from PETSc itself: while breakout's option readers run
// for the first time, OptionsCapture turns on PETSc's help printing and collects every option
// line it prints (PetscHelpPrintf), so the list is exactly what the readers ask for.
//
// PETSc objects read their options late (KSP/SNES at the solver's set-up, TS before the first
// step, DMPlex when it reads the mesh). Options under those objects' prefixes are checked when the
// object has read them: CheckOptionsConsumed names the prefixes still to be read.
//
// `-unused_options warn` turns the error into a warning (for an option that an object reads later
// still, or a case file shared between modes).
#pragma once
#include <petscsys.h>

#include <string>
#include <vector>

namespace breakout {

// Collects the names that breakout's option readers register between its construction and
// finish() (or its destruction).
class OptionsCapture {
 public:
  // `typeLists`: also capture stdout, where PETSc prints the choices of its objects' type options
  // (around a PETSc object's SetFromOptions; breakout's own readers print only help lines).
  explicit OptionsCapture(bool typeLists = false);
  ~OptionsCapture();
  OptionsCapture(const OptionsCapture&) = delete;
  OptionsCapture& operator=(const OptionsCapture&) = delete;
  PetscErrorCode finish();  // stops capturing; the names join RegisteredOptionNames()

 private:
  bool active_ = false;
  bool helpWasSet_ = false;
};

// Every option name (with its dash) that a capture has seen, sorted.
const std::vector<std::string>& RegisteredOptionNames();

// Reads -unused_options (error | warn). Call once, inside the capture.
PetscErrorCode UnusedOptionsFromOptions(MPI_Comm comm);

// Prefixes of the PETSc objects breakout creates after its own readers ran, each with the phase
// that reads them.
struct LateOptionPrefix {
  const char* prefix;  // without the dash
  const char* readAt;  // e.g. "the Darcy solver's set-up"
};
const std::vector<LateOptionPrefix>& LateOptionPrefixes();

// Options a PETSc object of the run has still to read: under `prefix` (without the dash), all of
// them (its set-up is to come) or, `all` false, those it reads only when it solves (viewers, the
// converged-reason report, the factorisation package's options).
struct PendingOptions {
  std::string prefix;
  bool all = true;
};

// Stops the run (or warns, -unused_options warn) for every option nothing has read, except those
// still to be read (`stillToRead`). `when` names the moment, for the message.
PetscErrorCode CheckOptionsConsumed(MPI_Comm comm, const std::vector<PendingOptions>& stillToRead, const char* when);

// The registered name nearest to `name` by edit distance (Levenshtein; "" if there is none), and
// the same only when it is close enough to be a typo (at most a third of the letters differ).
std::string NearestOption(const std::string& name, const std::vector<std::string>& candidates);
std::string ClosestOption(const std::string& name, const std::vector<std::string>& candidates);

}  // namespace breakout
