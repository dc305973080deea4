// Output: HDF5 + XDMF (opens in ParaView as it is), the radial profile CSV, summary.json.
// Every file is written into the run's staging folder (see OutputStage) and appears in the
// output folder only when the run succeeds.
#pragma once
#include <petscsys.h>

#include <cstdint>
#include <string>
#include <vector>

#include "breakout/mesh.hpp"

namespace breakout {

// A field on the local vertices or cells of a Mesh; `components` values per entity.
struct Field {
  std::string name;
  int components = 1;
  std::vector<double> values;
};

// Writes mesh and fields in natural (file) order:
//   /geometry/vertices      Nv x 2      (float64, m)
//   /topology/cells         Nc x 3      (int64, 0-based vertex indices)
//   /vertex_fields/<name>   Nv [x 3]    (2-component fields padded to 3 for ParaView vectors)
//   /cell_fields/<name>     Nc [x 3]
// and an XDMF file that points at these datasets.
PetscErrorCode WriteHdf5Xdmf(const Mesh& mesh, const std::vector<Field>& vertexFields,
                             const std::vector<Field>& cellFields, const std::string& h5Path,
                             const std::string& xmfPath, const std::string& h5NameInXmf);

// A time series of fields on one fixed mesh, in one HDF5 file and an XDMF temporal collection
// that ParaView plays as an animation:
//   /geometry/vertices, /topology/cells                 written once, at open()
//   /steps/<k>/vertex_fields/<name>, .../cell_fields/<name>   snapshot k
// Serial: the data given are the whole mesh (the FDEM runs on one rank). The XDMF is rewritten
// after every snapshot, so a run stopped by an error still leaves a readable series in the
// staging folder (it reaches the output folder only when the run succeeds, see OutputStage).
class TimeSeriesWriter {
 public:
  TimeSeriesWriter() = default;
  TimeSeriesWriter(const TimeSeriesWriter&) = delete;
  TimeSeriesWriter& operator=(const TimeSeriesWriter&) = delete;
  ~TimeSeriesWriter() { close(); }
  PetscErrorCode open(const std::string& h5Path, const std::string& xmfPath, const std::string& h5NameInXmf,
                      const std::vector<double>& vertexXY, const std::vector<std::int32_t>& triangles);
  PetscErrorCode write(double time, const std::vector<Field>& vertexFields, const std::vector<Field>& cellFields);
  PetscErrorCode close();
  int snapshots() const { return count_; }
  bool isOpen() const { return file_ >= 0; }

 private:
  long long file_ = -1;  // hid_t
  std::string xmf_, h5Name_, grids_;
  std::size_t nv_ = 0, nc_ = 0;
  int count_ = 0;
};

// Points along a ray from the hole wall to the outer boundary, located in local cells.
struct RayPoints {
  std::vector<double> r, xy;      // radius and coordinates of each sample
  std::vector<PetscInt> cell;     // local cell containing it on this rank, or -1
  std::vector<int> owner;         // the rank that evaluates it
};
PetscErrorCode SampleRay(const Mesh& mesh, double angleRad, int count, RayPoints& ray);

// Sums per-point values evaluated by their owner rank onto every rank.
PetscErrorCode ReduceRayValues(MPI_Comm comm, const RayPoints& ray, std::vector<double>& values);

}  // namespace breakout
