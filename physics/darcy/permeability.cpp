#include "physics/darcy/permeability.hpp"

#include <hdf5.h>

#include <climits>
#include <cmath>
#include <random>

#include "breakout/logging.hpp"
#include "breakout/util.hpp"

namespace breakout {

const char* PermeabilityKindName(PermeabilityKind k) {
  switch (k) {
    case PermeabilityKind::Constant: return "constant";
    case PermeabilityKind::Regions: return "regions";
    case PermeabilityKind::Layers: return "layers";
    case PermeabilityKind::Hdf5: return "hdf5";
    case PermeabilityKind::LogNormal: return "lognormal";
  }
  return "?";
}

namespace {

// The parameter is named as PetscOptionsBegin names its local, so the option macros work here.
PetscErrorCode RealArrayOption(PetscOptionItems* PetscOptionsObject, const char* name, const char* help, std::vector<double>& out) {
  PetscReal values[256] = {0};  // -help shows values[0] as the default: none given means empty
  PetscInt n = 256;
  PetscBool set = PETSC_FALSE;
  PetscFunctionBeginUser;
  PetscCall(PetscOptionsRealArray(name, help, "", values, &n, &set));
  if (set) out.assign(values, values + n);
  PetscFunctionReturn(0);
}

}  // namespace

PetscErrorCode PermeabilityOptionsFromOptions(MPI_Comm comm, PermeabilityOptions& o) {
  static const char* kinds[] = {"constant", "regions", "layers", "hdf5", "lognormal"};
  PetscInt kind = static_cast<PetscInt>(o.kind);
  char file[PETSC_MAX_PATH_LEN] = "";
  PetscFunctionBeginUser;
  PetscOptionsBegin(comm, "darcy_", "Permeability field", "breakout");
  PetscCall(PetscOptionsEList("-k_field", "How k(x) is given", "", kinds, 5, kinds[kind], &kind, nullptr));
  PetscCall(PetscOptionsReal("-k", "Permeability [m^2]: the constant, the background of regions/inclusions, "
                                   "or the geometric mean of the log-normal field",
                             "", o.k, &o.k, nullptr));
  {
    char* names[64] = {nullptr};
    PetscInt n = 64;
    PetscBool set = PETSC_FALSE;
    PetscCall(PetscOptionsStringArray("-k_region_names", "Physical names of the regions with their own k (-darcy_k_field regions)",
                                      "", names, &n, &set));
    if (set) {
      o.regionNames.clear();
      for (PetscInt i = 0; i < n; ++i) {
        o.regionNames.emplace_back(names[i]);
        PetscCall(PetscFree(names[i]));
      }
    }
  }
  PetscCall(RealArrayOption(PetscOptionsObject, "-k_region_values", "k of each region in -darcy_k_region_names [m^2]", o.regionValues));
  PetscCall(RealArrayOption(PetscOptionsObject, "-k_layer_bounds", "Layer interfaces, as positions along the layer normal [m], increasing",
                            o.layerBounds));
  PetscCall(RealArrayOption(PetscOptionsObject, "-k_layer_values", "k of each layer, bottom to top (one more than the bounds) [m^2]",
                            o.layerValues));
  PetscCall(PetscOptionsReal("-k_layer_angle", "Direction of the layers, degrees from the x axis (0: horizontal)", "",
                             o.layerAngleDeg, &o.layerAngleDeg, nullptr));
  PetscCall(RealArrayOption(PetscOptionsObject, "-k_inclusion_x", "Centres x of circular inclusions [m]", o.inclusionX));
  PetscCall(RealArrayOption(PetscOptionsObject, "-k_inclusion_y", "Centres y of circular inclusions [m]", o.inclusionY));
  PetscCall(RealArrayOption(PetscOptionsObject, "-k_inclusion_r", "Radii of circular inclusions [m]", o.inclusionR));
  PetscCall(RealArrayOption(PetscOptionsObject, "-k_inclusion_k", "k inside each inclusion [m^2]", o.inclusionK));
  PetscCall(PetscOptionsString("-k_file", "HDF5 file with /cell_fields/permeability (-darcy_k_field hdf5)", "",
                               file, file, sizeof file, nullptr));
  PetscCall(PetscOptionsReal("-k_lognormal_sigma", "Standard deviation of ln k of the log-normal field", "",
                             o.sigmaLnK, &o.sigmaLnK, nullptr));
  PetscCall(PetscOptionsReal("-k_lognormal_length", "Correlation length of ln k [m] (correlation 1/e at this lag)", "",
                             o.correlationLength, &o.correlationLength, nullptr));
  PetscCall(PetscOptionsInt("-k_lognormal_seed", "Seed of the log-normal field", "", o.seed, &o.seed, nullptr));
  PetscCall(PetscOptionsInt("-k_lognormal_modes", "Number of Fourier modes of the spectral method", "", o.modes,
                            &o.modes, nullptr));
  PetscCall(PetscOptionsReal("-k_anisotropy", "k_minor / k_major (1: isotropic)", "", o.anisotropy, &o.anisotropy,
                             nullptr));
  PetscCall(PetscOptionsReal("-k_angle", "Direction of k_major, degrees from the x axis", "", o.angleDeg, &o.angleDeg,
                             nullptr));
  PetscOptionsEnd();
  o.kind = static_cast<PermeabilityKind>(kind);
  o.file = file;
  auto positive = [](double v) { return std::isfinite(v) && v > 0; };
  PetscCheck(positive(o.k), comm, PETSC_ERR_USER_INPUT, "-darcy_k must be finite and > 0, got %g", o.k);
  for (size_t i = 0; i < o.regionValues.size(); ++i)
    PetscCheck(positive(o.regionValues[i]), comm, PETSC_ERR_USER_INPUT,
               "-darcy_k_region_values: entry %zu is %g; k must be finite and > 0", i, o.regionValues[i]);
  for (size_t i = 0; i < o.layerValues.size(); ++i)
    PetscCheck(positive(o.layerValues[i]), comm, PETSC_ERR_USER_INPUT,
               "-darcy_k_layer_values: entry %zu is %g; k must be finite and > 0", i, o.layerValues[i]);
  for (size_t i = 0; i < o.inclusionK.size(); ++i)
    PetscCheck(positive(o.inclusionK[i]), comm, PETSC_ERR_USER_INPUT,
               "-darcy_k_inclusion_k: entry %zu is %g; k must be finite and > 0", i, o.inclusionK[i]);
  const size_t ni = o.inclusionK.size();
  PetscCheck(o.inclusionX.size() == ni && o.inclusionY.size() == ni && o.inclusionR.size() == ni, comm,
             PETSC_ERR_USER_INPUT,
             "-darcy_k_inclusion_x/_y/_r/_k must have the same length (got %zu, %zu, %zu, %zu)", o.inclusionX.size(),
             o.inclusionY.size(), o.inclusionR.size(), ni);
  if (o.kind == PermeabilityKind::Regions)
    PetscCheck(!o.regionNames.empty() && o.regionNames.size() == o.regionValues.size(), comm, PETSC_ERR_USER_INPUT,
               "-darcy_k_field regions needs -darcy_k_region_names and -darcy_k_region_values of equal, non-zero "
               "length (got %zu and %zu)",
               o.regionNames.size(), o.regionValues.size());
  if (o.kind == PermeabilityKind::Layers) {
    PetscCheck(o.layerValues.size() == o.layerBounds.size() + 1, comm, PETSC_ERR_USER_INPUT,
               "-darcy_k_layer_values needs one value more than -darcy_k_layer_bounds (got %zu values, %zu bounds)",
               o.layerValues.size(), o.layerBounds.size());
    for (size_t i = 1; i < o.layerBounds.size(); ++i)
      PetscCheck(o.layerBounds[i] > o.layerBounds[i - 1], comm, PETSC_ERR_USER_INPUT,
                 "-darcy_k_layer_bounds must increase (entry %zu: %g after %g)", i, o.layerBounds[i],
                 o.layerBounds[i - 1]);
  }
  if (o.kind == PermeabilityKind::Hdf5)
    PetscCheck(!o.file.empty(), comm, PETSC_ERR_USER_INPUT, "-darcy_k_field hdf5 needs -darcy_k_file FILE");
  if (o.kind == PermeabilityKind::LogNormal) {
    PetscCheck(o.sigmaLnK >= 0 && std::isfinite(o.sigmaLnK), comm, PETSC_ERR_USER_INPUT,
               "-darcy_k_lognormal_sigma must be >= 0, got %g", o.sigmaLnK);
    PetscCheck(o.correlationLength > 0, comm, PETSC_ERR_USER_INPUT, "-darcy_k_lognormal_length must be > 0, got %g",
               o.correlationLength);
    PetscCheck(o.modes > 0, comm, PETSC_ERR_USER_INPUT, "-darcy_k_lognormal_modes must be > 0, got %" PetscInt_FMT,
               o.modes);
  }
  PetscCheck(o.anisotropy > 0 && o.anisotropy <= 1, comm, PETSC_ERR_USER_INPUT,
             "-darcy_k_anisotropy (k_minor/k_major) must be in (0, 1], got %g", o.anisotropy);
  PetscFunctionReturn(0);
}

LogNormalField::LogNormalField(double geometricMean, double sigmaLnK, double correlationLength, std::uint64_t seed,
                               int modes)
    : lnMean_(std::log(geometricMean)), amplitude_(sigmaLnK * std::sqrt(2.0 / modes)) {
  // mt19937_64 is specified by the standard, and so is this Box-Muller transform: the field is
  // the same on every platform (std::normal_distribution is not).
  std::mt19937_64 gen(seed);
  auto uniform = [&gen]() { return (static_cast<double>(gen() >> 11) + 0.5) * 0x1.0p-53; };
  const double s = std::sqrt(2.0) / correlationLength;  // std of each wavenumber component
  kx_.resize(modes);
  ky_.resize(modes);
  phase_.resize(modes);
  for (int j = 0; j < modes; ++j) {
    const double r = std::sqrt(-2.0 * std::log(uniform())), t = 2.0 * M_PI * uniform();
    kx_[j] = s * r * std::cos(t);
    ky_[j] = s * r * std::sin(t);
    phase_[j] = 2.0 * M_PI * uniform();
  }
}

double LogNormalField::lnK(double x, double y) const {
  double sum = 0;
  for (size_t j = 0; j < kx_.size(); ++j) sum += std::cos(kx_[j] * x + ky_[j] * y + phase_[j]);
  return lnMean_ + amplitude_ * sum;
}

double LogNormalField::operator()(double x, double y) const { return std::exp(lnK(x, y)); }

std::vector<double> CellCentroids(const Mesh& mesh) {
  const size_t nc = mesh.cellVertices.size() / 3;
  std::vector<double> xy(2 * nc, 0.0);
  for (size_t c = 0; c < nc; ++c)
    for (int k = 0; k < 3; ++k) {
      const PetscInt v = mesh.cellVertices[3 * c + k];
      xy[2 * c] += mesh.vertexXY[2 * v] / 3.0;
      xy[2 * c + 1] += mesh.vertexXY[2 * v + 1] / 3.0;
    }
  return xy;
}

PetscErrorCode ReadCellDatasetHdf5(MPI_Comm comm, const std::string& file, const std::string& dataset,
                                   std::vector<double>& values, std::vector<std::size_t>& dims, bool required) {
  PetscMPIInt rank;
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  std::string error;
  long n = 0;
  int rankDims = 0;
  long d[2] = {0, 0};
  bool found = false;
  if (rank == 0) {
    if (!FileExists(file)) {
      error = "-darcy_k_file " + file + ": no such file";
    } else {
      H5E_auto2_t oldFunc;
      void* oldData;
      H5Eget_auto2(H5E_DEFAULT, &oldFunc, &oldData);
      H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // we report errors ourselves
      hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
      if (f < 0) {
        error = "-darcy_k_file " + file + ": not an HDF5 file";
      } else {
        if (H5Lexists(f, "/cell_fields", H5P_DEFAULT) > 0 && H5Lexists(f, dataset.c_str(), H5P_DEFAULT) > 0) {
          hid_t ds = H5Dopen2(f, dataset.c_str(), H5P_DEFAULT);
          hid_t sp = H5Dget_space(ds);
          hsize_t hd[2] = {0, 0};
          rankDims = H5Sget_simple_extent_ndims(sp);
          if (rankDims < 1 || rankDims > 2) {
            error = "-darcy_k_file " + file + ": dataset " + dataset + " must have 1 or 2 dimensions";
          } else {
            H5Sget_simple_extent_dims(sp, hd, nullptr);
            d[0] = static_cast<long>(hd[0]);
            d[1] = rankDims == 2 ? static_cast<long>(hd[1]) : 1;
            n = d[0] * d[1];
            values.resize(n);
            if (H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0)
              error = "-darcy_k_file " + file + ": cannot read " + dataset + " as doubles";
            found = true;
          }
          H5Sclose(sp);
          H5Dclose(ds);
        } else if (required) {
          error = "-darcy_k_file " + file + ": no dataset " + dataset;
        }
        H5Fclose(f);
      }
      H5Eset_auto2(H5E_DEFAULT, oldFunc, oldData);
    }
  }
  int len = static_cast<int>(error.size());
  PetscCallMPI(MPI_Bcast(&len, 1, MPI_INT, 0, comm));
  error.resize(len);
  if (len) PetscCallMPI(MPI_Bcast(error.data(), len, MPI_CHAR, 0, comm));
  PetscCheck(error.empty(), comm, PETSC_ERR_FILE_READ, "%s", error.c_str());
  int f = found;
  PetscCallMPI(MPI_Bcast(&f, 1, MPI_INT, 0, comm));
  PetscCallMPI(MPI_Bcast(d, 2, MPI_LONG, 0, comm));
  PetscCallMPI(MPI_Bcast(&n, 1, MPI_LONG, 0, comm));
  dims.clear();
  if (!f) {
    values.clear();
    PetscFunctionReturn(0);
  }
  dims = {static_cast<std::size_t>(d[0]), static_cast<std::size_t>(d[1])};
  values.resize(n);
  PetscCallMPI(MPI_Bcast(values.data(), static_cast<int>(n), MPI_DOUBLE, 0, comm));
  PetscFunctionReturn(0);
}

namespace {

// The scalar k per local cell from the field's kind, then the circular inclusions; a file may also
// give the full tensor (tensorFromFile, 3 per global cell, or empty).
PetscErrorCode ScalarPermeability(const Mesh& mesh, const PermeabilityOptions& o, const std::vector<double>& centroid,
                                  std::vector<double>& k, std::vector<double>& tensorFromFile, std::string& description) {
  MPI_Comm comm = PetscObjectComm((PetscObject)mesh.dm);
  PetscInt cStart, cEnd;
  PetscFunctionBeginUser;
  PetscCall(DMPlexGetHeightStratum(mesh.dm, 0, &cStart, &cEnd));
  const PetscInt nc = cEnd - cStart;
  k.assign(nc, o.k);
  switch (o.kind) {
    case PermeabilityKind::Constant: break;
    case PermeabilityKind::Regions:
      for (size_t r = 0; r < o.regionNames.size(); ++r) {
        PetscCall(RequireLabel(mesh, o.regionNames[r], "-darcy_k_region_names"));
        DMLabel label;
        PetscCall(DMGetLabel(mesh.dm, o.regionNames[r].c_str(), &label));
        for (PetscInt c = cStart; c < cEnd; ++c) {
          PetscInt value;
          PetscCall(DMLabelGetValue(label, c, &value));
          if (value >= 0) k[c - cStart] = o.regionValues[r];
        }
      }
      break;
    case PermeabilityKind::Layers: {
      const double a = o.layerAngleDeg * M_PI / 180.0, nx = -std::sin(a), ny = std::cos(a);
      for (PetscInt c = 0; c < nc; ++c) {
        const double s = nx * centroid[2 * c] + ny * centroid[2 * c + 1];
        size_t layer = 0;
        while (layer < o.layerBounds.size() && s > o.layerBounds[layer]) ++layer;
        k[c] = o.layerValues[layer];
      }
      description += " (" + std::to_string(o.layerValues.size()) + ")";
      break;
    }
    case PermeabilityKind::Hdf5: {
      std::vector<double> values;
      std::vector<std::size_t> dims;
      PetscCall(ReadCellDatasetHdf5(comm, o.file, "/cell_fields/permeability", values, dims, true));
      PetscCheck(values.size() == static_cast<size_t>(mesh.globalCells), comm, PETSC_ERR_USER_INPUT,
                 "-darcy_k_file %s: /cell_fields/permeability has %zu values but the mesh has %" PetscInt_FMT
                 " cells",
                 o.file.c_str(), values.size(), mesh.globalCells);
      for (PetscInt c = 0; c < nc; ++c) k[c] = values[mesh.naturalCell[c]];
      PetscCall(ReadCellDatasetHdf5(comm, o.file, "/cell_fields/permeability_tensor", tensorFromFile, dims, false));
      if (!tensorFromFile.empty())
        PetscCheck(dims[0] == static_cast<size_t>(mesh.globalCells) && dims[1] == 3, comm, PETSC_ERR_USER_INPUT,
                   "-darcy_k_file %s: /cell_fields/permeability_tensor must be %" PetscInt_FMT " x 3, got %zu x %zu",
                   o.file.c_str(), mesh.globalCells, dims[0], dims[1]);
      description += " " + o.file;
      break;
    }
    case PermeabilityKind::LogNormal: {
      LogNormalField g(o.k, o.sigmaLnK, o.correlationLength, static_cast<std::uint64_t>(o.seed),
                       static_cast<int>(o.modes));
      for (PetscInt c = 0; c < nc; ++c) k[c] = g(centroid[2 * c], centroid[2 * c + 1]);
      break;
    }
  }
  for (size_t i = 0; i < o.inclusionK.size(); ++i)
    for (PetscInt c = 0; c < nc; ++c)
      if (std::hypot(centroid[2 * c] - o.inclusionX[i], centroid[2 * c + 1] - o.inclusionY[i]) < o.inclusionR[i])
        k[c] = o.inclusionK[i];
  PetscFunctionReturn(0);
}

// Every value must be usable: reports the first bad cell (in file order, over all ranks) with its
// position.
PetscErrorCode RequirePositive(const Mesh& mesh, const PermeabilityOptions& o, const std::vector<double>& k,
                               const std::vector<double>& centroid) {
  MPI_Comm comm = PetscObjectComm((PetscObject)mesh.dm);
  PetscFunctionBeginUser;
  const PetscInt nc = static_cast<PetscInt>(k.size());
  long bad = -1;
  for (PetscInt c = 0; c < nc; ++c) {
    const bool ok = std::isfinite(k[c]) && k[c] > 0;
    if (!ok && (bad < 0 || mesh.naturalCell[c] < mesh.naturalCell[bad])) bad = c;
  }
  long badNatural = bad < 0 ? LONG_MAX : mesh.naturalCell[bad], first = badNatural;
  PetscCallMPI(MPI_Allreduce(&badNatural, &first, 1, MPI_LONG, MPI_MIN, comm));
  if (first != LONG_MAX) {
    double info[3] = {0, 0, 0}, ginfo[3];
    if (bad >= 0 && badNatural == first) info[0] = k[bad], info[1] = centroid[2 * bad], info[2] = centroid[2 * bad + 1];
    PetscCallMPI(MPI_Allreduce(info, ginfo, 3, MPI_DOUBLE, MPI_SUM, comm));
    SETERRQ(comm, PETSC_ERR_USER_INPUT,
            "permeability (-darcy_k_field %s) is %g in cell %ld at (%g, %g): k must be finite and > 0",
            PermeabilityKindName(o.kind), ginfo[0], first, ginfo[1], ginfo[2]);
  }
  PetscFunctionReturn(0);
}

// Tensor: K = k R diag(1, anisotropy) R^T (R: rotation by -darcy_k_angle), or from the file.
PetscErrorCode TensorPermeability(const Mesh& mesh, const PermeabilityOptions& o, const std::vector<double>& k,
                                  const std::vector<double>& tensorFromFile, PermeabilityField& field) {
  MPI_Comm comm = PetscObjectComm((PetscObject)mesh.dm);
  PetscFunctionBeginUser;
  const PetscInt nc = static_cast<PetscInt>(k.size());
  field.tensor.resize(3 * nc);
  field.scalar = k;
  field.anisotropic = o.anisotropy != 1.0 || !tensorFromFile.empty();
  long badTensor = LONG_MAX, firstBadTensor;
  const double a = o.angleDeg * M_PI / 180.0, ca = std::cos(a), sa = std::sin(a), r = o.anisotropy;
  for (PetscInt c = 0; c < nc; ++c) {
    double* t = &field.tensor[3 * c];
    if (!tensorFromFile.empty()) {
      const double* f = &tensorFromFile[3 * mesh.naturalCell[c]];
      t[0] = f[0], t[1] = f[1], t[2] = f[2];
      const double det = t[0] * t[1] - t[2] * t[2];
      if (!(t[0] > 0 && det > 0 && std::isfinite(det)) && badTensor == LONG_MAX) badTensor = mesh.naturalCell[c];
      // field.scalar keeps the file's /cell_fields/permeability (what breakout wrote there)
    } else {
      t[0] = k[c] * (ca * ca + r * sa * sa);
      t[1] = k[c] * (sa * sa + r * ca * ca);
      t[2] = k[c] * (1.0 - r) * ca * sa;
      field.scalar[c] = k[c] * std::sqrt(r);
    }
  }
  PetscCallMPI(MPI_Allreduce(&badTensor, &firstBadTensor, 1, MPI_LONG, MPI_MIN, comm));
  PetscCheck(firstBadTensor == LONG_MAX, comm, PETSC_ERR_USER_INPUT,
             "-darcy_k_file %s: /cell_fields/permeability_tensor of cell %ld is not positive definite", o.file.c_str(),
             firstBadTensor);
  PetscFunctionReturn(0);
}

}  // namespace

PetscErrorCode BuildPermeability(const Mesh& mesh, const PermeabilityOptions& o, PermeabilityField& field) {
  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(Events().permeability, 0, 0, 0, 0));
  const std::vector<double> centroid = CellCentroids(mesh);
  std::vector<double> k, tensorFromFile;
  field.description = PermeabilityKindName(o.kind);
  PetscCall(ScalarPermeability(mesh, o, centroid, k, tensorFromFile, field.description));
  PetscCall(RequirePositive(mesh, o, k, centroid));
  PetscCall(TensorPermeability(mesh, o, k, tensorFromFile, field));
  PetscCall(PetscLogEventEnd(Events().permeability, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

}  // namespace breakout
