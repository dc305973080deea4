// Permeability k(x) as one symmetric 2x2 tensor per cell (P0): constant, per gmsh region, layers,
// circular inclusions, an HDF5 dataset, or a seeded log-normal Gaussian random field; optionally
// anisotropic. Units: m^2.
#pragma once
#include <petscsys.h>

#include <cstdint>
#include <string>
#include <vector>

#include "breakout/mesh.hpp"

namespace breakout {

enum class PermeabilityKind { Constant, Regions, Layers, Hdf5, LogNormal };

struct PermeabilityOptions {
  PermeabilityKind kind = PermeabilityKind::Constant;
  double k = 1e-13;                        // -darcy_k: value, or geometric mean of the random field
  std::vector<std::string> regionNames;    // -darcy_k_region_names
  std::vector<double> regionValues;        // -darcy_k_region_values
  std::vector<double> layerBounds;         // -darcy_k_layer_bounds (positions along the layer normal)
  std::vector<double> layerValues;         // -darcy_k_layer_values (one more than the bounds)
  double layerAngleDeg = 0;                // -darcy_k_layer_angle: layers parallel to this direction
  std::vector<double> inclusionX, inclusionY, inclusionR, inclusionK;  // circles overlaid on any field
  std::string file;                        // -darcy_k_file
  double sigmaLnK = 1.0;                   // -darcy_k_lognormal_sigma
  double correlationLength = 0.2;          // -darcy_k_lognormal_length
  PetscInt seed = 1;                       // -darcy_k_lognormal_seed
  PetscInt modes = 1000;                   // -darcy_k_lognormal_modes
  double anisotropy = 1.0;                 // -darcy_k_anisotropy: k_minor / k_major
  double angleDeg = 0;                     // -darcy_k_angle: direction of k_major
};

PetscErrorCode PermeabilityOptionsFromOptions(MPI_Comm comm, PermeabilityOptions& opts);
const char* PermeabilityKindName(PermeabilityKind k);

// Per local cell: kxx, kyy, kxy (3 numbers per cell), and the scalar k (the isotropic value,
// or sqrt(det K) for a tensor) for output.
struct PermeabilityField {
  std::vector<double> tensor;  // 3 per local cell
  std::vector<double> scalar;  // 1 per local cell
  bool anisotropic = false;
  std::string description;
};

// Builds the field on the mesh's local cells and checks it: every value finite and > 0, an HDF5
// dataset of the right length. Errors name the option, the cell and the value.
PetscErrorCode BuildPermeability(const Mesh& mesh, const PermeabilityOptions& opts, PermeabilityField& field);

// Log-normal random field by the randomised spectral method (Shinozuka; Kraichnan 1970):
//   ln k(x) = ln k_g + sigma sqrt(2/M) sum_j cos(kappa_j . x + phi_j),
// kappa_j ~ N(0, 2/l^2 I), phi_j ~ U(0, 2 pi), which has the Gaussian covariance
//   C(h) = sigma^2 exp(-|h|^2 / l^2)   (correlation 1/e at lag l).
// A function of position only: the same seed gives the same field for any mesh or rank count.
class LogNormalField {
 public:
  LogNormalField(double geometricMean, double sigmaLnK, double correlationLength, std::uint64_t seed, int modes);
  double lnK(double x, double y) const;
  double operator()(double x, double y) const;

 private:
  double lnMean_, amplitude_;
  std::vector<double> kx_, ky_, phase_;
};

// Cell centroids (straight-sided) of the local cells, 2 per cell.
std::vector<double> CellCentroids(const Mesh& mesh);

// The HDF5 layout shared by input and output: dataset /cell_fields/permeability, one double per
// cell in the mesh file's cell order; optional /cell_fields/permeability_tensor (N x 3: kxx, kyy,
// kxy). Reads the whole dataset on every rank.
PetscErrorCode ReadCellDatasetHdf5(MPI_Comm comm, const std::string& file, const std::string& dataset,
                                   std::vector<double>& values, std::vector<std::size_t>& dims, bool required);

}  // namespace breakout
