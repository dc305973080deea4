// The breakout run: options -> scene -> mesh -> permeability -> Darcy -> output.
#pragma once
#include <petscsys.h>

#include <string>

namespace breakout {

struct OutputOptions {
  std::string caseName;        // -output_case (default: the options file's name, else "default")
  std::string dir;             // -output_dir (default output/<case>)
  std::string profile;         // -output_profile FILE.csv (inside -output_dir; empty: none)
  double profileAngleDeg = 0;  // -output_profile_angle
  int profilePoints = 101;     // -output_profile_points
  int profileAverage = 0;      // -output_profile_average: rays of the azimuthal average (0: one ray)
  bool fields = true;          // -output_fields: HDF5 + XDMF
  int seriesEvery = 1000;      // -output_series_every: FDEM steps between time-series snapshots (0: off)
};
PetscErrorCode OutputOptionsFromOptions(MPI_Comm comm, const std::string& optionsFile, OutputOptions& opts);

// Runs the case described by the options database. `optionsFile` is the -options_file given
// on the command line (for the default case name), or empty.
PetscErrorCode RunBreakout(MPI_Comm comm, const std::string& optionsFile);

// Prints every breakout option with its default and help (with -help), without running.
PetscErrorCode PrintHelp(MPI_Comm comm);

}  // namespace breakout
