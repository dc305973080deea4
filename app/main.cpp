// breakout: solids production around boreholes. Everything is driven by PETSc options; a case
// is a YAML options file:  breakout -options_file cases/thiem/thiem.yaml [-option value ...]
#include <petscsys.h>

#include <cstdio>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include "app/driver.hpp"
#include "breakout/util.hpp"

static const char help[] =
    "breakout: solids production around boreholes: a Darcy pore-pressure solve and FDEM fracture on a gmsh/DMPlex mesh.\n"
    "Usage: breakout -options_file cases/<scene>/<scene>.yaml [-option value ...]; -help lists every option.\n\n";

// PETSc's messages for a value that is not a number or a truth value ("Input string abc has no
// numeric value", "Unknown logical value: maybe") do not name the option: find the options that
// hold that value, so that the message can.
static std::string OptionsHolding(const char* mess) {
  std::string value, m = mess ? mess : "";
  for (const char* lead : {"Input string ", "Unknown logical value: ", "Could not locate solver type "})
    if (m.rfind(lead, 0) == 0) {
      value = m.substr(std::strlen(lead));
      value = value.substr(0, value.find(' '));
    }
  if (value.empty()) return "";
  std::vector<std::pair<std::string, std::string>> options;
  if (breakout::OptionsInForce(options)) return "";
  std::string names;
  for (const auto& [name, v] : options)
    for (const auto& item : breakout::SplitString(v, ','))
      if (item == value) {
        names += (names.empty() ? "-" : ", -") + name + " " + v;
        break;
      }
  return names;
}

// Input errors get one clear line (the message names the option and the value); internal errors
// keep PETSc's traceback.
static PetscErrorCode ErrorHandler(MPI_Comm comm, int line, const char* fun, const char* file, PetscErrorCode n,
                                   PetscErrorType p, const char* mess, void* ctx) {
  // A bad value's error travels up the stack as PETSC_ERR_ARG_OUTOFRANGE without its message.
  static bool badValueSeen = false;
  const bool badValue = n == PETSC_ERR_ARG_OUTOFRANGE &&
                        (p == PETSC_ERROR_INITIAL ? mess && std::strncmp(mess, "Input string ", 13) == 0 : badValueSeen);
  if (p == PETSC_ERROR_INITIAL) badValueSeen = badValue;
  const bool inputError = n == PETSC_ERR_USER_INPUT || n == PETSC_ERR_FILE_OPEN || n == PETSC_ERR_FILE_READ ||
                          n == PETSC_ERR_FILE_UNEXPECTED || n == PETSC_ERR_FILE_WRITE || n == PETSC_ERR_NOT_CONVERGED ||
                          n == PETSC_ERR_ARG_UNKNOWN_TYPE || n == PETSC_ERR_USER || n == PETSC_ERR_ARG_WRONG ||
                          n == PETSC_ERR_SUP || n == PETSC_ERR_MISSING_FACTOR || badValue;
  if (!inputError) return PetscTraceBackErrorHandler(comm, line, fun, file, n, p, mess, ctx);
  if (p == PETSC_ERROR_INITIAL) {
    int rank = 0;
    MPI_Comm_rank(PETSC_COMM_WORLD, &rank);
    const std::string holders = OptionsHolding(mess);
    if (rank == 0 || comm == PETSC_COMM_SELF)
      std::fprintf(stderr, "breakout: error: %s%s%s\n", holders.c_str(), holders.empty() ? "" : ": ", mess ? mess : "");
  }
  return n;
}

int main(int argc, char** argv) {
  std::string optionsFile;
  for (int i = 1; i + 1 < argc; ++i)
    if (!std::strcmp(argv[i], "-options_file")) optionsFile = argv[i + 1];
  if (!optionsFile.empty()) {  // before PETSc reads it, so that a typo gets one clear line
    std::FILE* f = std::fopen(optionsFile.c_str(), "r");
    if (!f) {
      std::fprintf(stderr, "breakout: error: -options_file %s: cannot open it\n", optionsFile.c_str());
      return 1;
    }
    std::fclose(f);
  }
  breakout::QuietHwlocGlProbe();
  PetscCall(PetscInitialize(&argc, &argv, nullptr, help));
  PetscCall(PetscPushErrorHandler(ErrorHandler, nullptr));
  PetscCall(PetscLogDefaultBegin());  // stage and event times for summary.json (and -log_view)
  PetscBool helpAsked = PETSC_FALSE;
  PetscCall(PetscOptionsHasHelp(nullptr, &helpAsked));
  PetscErrorCode ierr = helpAsked ? breakout::PrintHelp(PETSC_COMM_WORLD)
                                  : breakout::RunBreakout(PETSC_COMM_WORLD, optionsFile);
  if (ierr) {
    // The error was printed by PETSc where it happened; nothing of the run's output remains.
    PetscFinalize();
    return 1;
  }
  PetscCall(PetscFinalize());
  return 0;
}
