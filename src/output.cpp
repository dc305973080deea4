#include "breakout/output.hpp"

#include <hdf5.h>

#include <cmath>
#include <cstdio>
#include <sstream>

#include "breakout/util.hpp"

namespace breakout {

namespace {

// Gathers per-entity records (natural id first) onto rank 0, ordered by natural id.
PetscErrorCode GatherRecords(MPI_Comm comm, const std::vector<double>& local, int width, long globalCount,
                             std::vector<double>& ordered) {
  PetscMPIInt rank, size;
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscCallMPI(MPI_Comm_size(comm, &size));
  int n = static_cast<int>(local.size());
  std::vector<int> counts(size), displs(size, 0);
  PetscCallMPI(MPI_Gather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, comm));
  std::vector<double> all;
  if (rank == 0) {
    for (int r = 1; r < size; ++r) displs[r] = displs[r - 1] + counts[r - 1];
    all.resize(displs[size - 1] + counts[size - 1]);
  }
  PetscCallMPI(MPI_Gatherv(local.data(), n, MPI_DOUBLE, all.data(), counts.data(), displs.data(), MPI_DOUBLE, 0, comm));
  if (rank == 0) {
    ordered.assign(static_cast<size_t>(globalCount) * (width - 1), 0.0);
    for (size_t i = 0; i + width <= all.size(); i += width) {
      const long id = static_cast<long>(all[i]);
      PetscCheck(id >= 0 && id < globalCount, PETSC_COMM_SELF, PETSC_ERR_PLIB, "natural index %ld out of range", id);
      for (int j = 1; j < width; ++j) ordered[id * (width - 1) + j - 1] = all[i + j];
    }
  }
  PetscFunctionReturn(0);
}

int PaddedComponents(int components) { return components == 2 ? 3 : components; }

bool WriteDataset(hid_t file, const std::string& name, const void* data, hid_t type, hsize_t rows, hsize_t cols) {
  hsize_t dims[2] = {rows, cols};
  hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
  H5Pset_create_intermediate_group(lcpl, 1);
  hid_t space = H5Screate_simple(cols > 1 ? 2 : 1, dims, nullptr);
  hid_t ds = H5Dcreate2(file, name.c_str(), type, space, lcpl, H5P_DEFAULT, H5P_DEFAULT);
  bool ok = ds >= 0 && H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) >= 0;
  if (ds >= 0) H5Dclose(ds);
  H5Sclose(space);
  H5Pclose(lcpl);
  return ok;
}

std::string DataItem(const std::string& h5, const std::string& path, hsize_t rows, int cols, bool integer) {
  std::ostringstream s;
  s << "<DataItem Dimensions=\"" << rows;
  if (cols > 1) s << " " << cols;
  s << "\" NumberType=\"" << (integer ? "Int" : "Float") << "\" Precision=\"8\" Format=\"HDF\">" << h5 << ":" << path
    << "</DataItem>";
  return s.str();
}

}  // namespace

PetscErrorCode WriteHdf5Xdmf(const Mesh& mesh, const std::vector<Field>& vertexFields,
                             const std::vector<Field>& cellFields, const std::string& h5Path,
                             const std::string& xmfPath, const std::string& h5NameInXmf) {
  MPI_Comm comm = PetscObjectComm((PetscObject)mesh.dm);
  PetscMPIInt rank;
  PetscInt vStart, vEnd, cStart, cEnd;
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscCall(DMPlexGetDepthStratum(mesh.dm, 0, &vStart, &vEnd));
  PetscCall(DMPlexGetHeightStratum(mesh.dm, 0, &cStart, &cEnd));
  const PetscInt nv = vEnd - vStart, nc = cEnd - cStart;

  // Vertex records: id, x, y, then each field padded.
  int vwidth = 3;
  for (const auto& f : vertexFields) vwidth += PaddedComponents(f.components);
  std::vector<double> vrec;
  vrec.reserve(static_cast<size_t>(nv) * vwidth);
  for (PetscInt v = 0; v < nv; ++v) {
    vrec.push_back(static_cast<double>(mesh.naturalVertex[v]));
    vrec.push_back(mesh.vertexXY[2 * v]);
    vrec.push_back(mesh.vertexXY[2 * v + 1]);
    for (const auto& f : vertexFields) {
      for (int c = 0; c < f.components; ++c) vrec.push_back(f.values[static_cast<size_t>(v) * f.components + c]);
      if (f.components == 2) vrec.push_back(0.0);
    }
  }
  int cwidth = 4;
  for (const auto& f : cellFields) cwidth += PaddedComponents(f.components);
  std::vector<double> crec;
  crec.reserve(static_cast<size_t>(nc) * cwidth);
  for (PetscInt c = cStart; c < cEnd; ++c) {
    crec.push_back(static_cast<double>(mesh.naturalCell[c - cStart]));
    for (int k = 0; k < 3; ++k)
      crec.push_back(static_cast<double>(mesh.naturalVertex[mesh.cellVertices[3 * (c - cStart) + k]]));
    for (const auto& f : cellFields) {
      for (int j = 0; j < f.components; ++j)
        crec.push_back(f.values[static_cast<size_t>(c - cStart) * f.components + j]);
      if (f.components == 2) crec.push_back(0.0);
    }
  }
  std::vector<double> vall, call;
  PetscCall(GatherRecords(comm, vrec, vwidth, mesh.globalVertices, vall));
  PetscCall(GatherRecords(comm, crec, cwidth, mesh.globalCells, call));

  int ok = 1;
  if (rank == 0) {
    const hsize_t NV = mesh.globalVertices, NC = mesh.globalCells;
    const std::string tmp = h5Path + ".tmp";
    hid_t file = H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    ok = file >= 0;
    auto column = [](const std::vector<double>& all, int width, hsize_t rows, int first, int count) {
      std::vector<double> out(rows * count);
      for (hsize_t i = 0; i < rows; ++i)
        for (int j = 0; j < count; ++j) out[i * count + j] = all[i * (width - 1) + first + j];
      return out;
    };
    std::ostringstream attrs;
    if (ok) {
      ok &= WriteDataset(file, "/geometry/vertices", column(vall, vwidth, NV, 0, 2).data(), H5T_NATIVE_DOUBLE, NV, 2);
      const std::vector<double> conn = column(call, cwidth, NC, 0, 3);
      std::vector<long long> cells(conn.begin(), conn.end());
      ok &= WriteDataset(file, "/topology/cells", cells.data(), H5T_NATIVE_LLONG, NC, 3);
      // One dataset and one XDMF attribute per field; columns after the id and the coordinates
      // (vertices: x, y) or the connectivity (cells: 3 vertices).
      auto writeFields = [&](const std::vector<Field>& fields, const std::vector<double>& all, int width, hsize_t rows,
                             int firstColumn, const char* group, const char* center) {
        int col = firstColumn;
        for (const auto& f : fields) {
          const int pc = PaddedComponents(f.components);
          const std::string path = std::string("/") + group + "/" + f.name;
          ok &= WriteDataset(file, path, column(all, width, rows, col, pc).data(), H5T_NATIVE_DOUBLE, rows, pc);
          // 2-component fields are padded vectors; 3 components are a symmetric tensor (xx, yy, xy).
          const char* type = f.components == 2 ? "Vector" : (f.components == 1 ? "Scalar" : "Matrix");
          attrs << "      <Attribute Name=\"" << f.name << "\" AttributeType=\"" << type
                << "\" Center=\"" << center << "\">\n        " << DataItem(h5NameInXmf, path, rows, pc, false)
                << "\n      </Attribute>\n";
          col += pc;
        }
      };
      writeFields(vertexFields, vall, vwidth, NV, 2, "vertex_fields", "Node");
      writeFields(cellFields, call, cwidth, NC, 3, "cell_fields", "Cell");
      ok &= H5Fclose(file) >= 0;
    }
    if (ok) ok = std::rename(tmp.c_str(), h5Path.c_str()) == 0;
    if (ok) {
      std::ostringstream x;
      x << "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n<Xdmf Version=\"3.0\">\n  <Domain>\n"
        << "    <Grid Name=\"breakout\" GridType=\"Uniform\">\n"
        << "      <Topology TopologyType=\"Triangle\" NumberOfElements=\"" << NC << "\">\n        "
        << DataItem(h5NameInXmf, "/topology/cells", NC, 3, true) << "\n      </Topology>\n"
        << "      <Geometry GeometryType=\"XY\">\n        " << DataItem(h5NameInXmf, "/geometry/vertices", NV, 2, false)
        << "\n      </Geometry>\n"
        << attrs.str() << "    </Grid>\n  </Domain>\n</Xdmf>\n";
      ok = WriteTextFileAtomic(xmfPath, x.str()) == 0;
    }
  }
  PetscCallMPI(MPI_Bcast(&ok, 1, MPI_INT, 0, comm));
  PetscCheck(ok, comm, PETSC_ERR_FILE_WRITE, "cannot write %s", h5Path.c_str());
  PetscFunctionReturn(0);
}

PetscErrorCode TimeSeriesWriter::open(const std::string& h5Path, const std::string& xmfPath,
                                      const std::string& h5NameInXmf, const std::vector<double>& vertexXY,
                                      const std::vector<std::int32_t>& triangles) {
  PetscFunctionBeginUser;
  PetscCall(close());
  nv_ = vertexXY.size() / 2;
  nc_ = triangles.size() / 3;
  xmf_ = xmfPath;
  h5Name_ = h5NameInXmf;
  grids_.clear();
  count_ = 0;
  const hid_t file = H5Fcreate(h5Path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  PetscCheck(file >= 0, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "cannot create %s", h5Path.c_str());
  file_ = file;
  const std::vector<long long> cells(triangles.begin(), triangles.end());
  const bool ok = WriteDataset(file, "/geometry/vertices", vertexXY.data(), H5T_NATIVE_DOUBLE, nv_, 2) &&
                  WriteDataset(file, "/topology/cells", cells.data(), H5T_NATIVE_LLONG, nc_, 3);
  PetscCheck(ok, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "cannot write the mesh of the time series to %s",
             h5Path.c_str());
  PetscFunctionReturn(0);
}

PetscErrorCode TimeSeriesWriter::write(double time, const std::vector<Field>& vertexFields,
                                       const std::vector<Field>& cellFields) {
  PetscFunctionBeginUser;
  PetscCheck(file_ >= 0, PETSC_COMM_SELF, PETSC_ERR_ORDER, "time series: write() before open()");
  std::ostringstream g;
  g << "      <Grid Name=\"step_" << count_ << "\" GridType=\"Uniform\">\n"
    << "        <Time Value=\"" << FormatReal(time) << "\"/>\n"
    << "        <Topology TopologyType=\"Triangle\" NumberOfElements=\"" << nc_ << "\">\n          "
    << DataItem(h5Name_, "/topology/cells", nc_, 3, true) << "\n        </Topology>\n"
    << "        <Geometry GeometryType=\"XY\">\n          " << DataItem(h5Name_, "/geometry/vertices", nv_, 2, false)
    << "\n        </Geometry>\n";
  bool ok = true;
  auto put = [&](const std::vector<Field>& fields, std::size_t rows, const char* group, const char* center) {
    for (const auto& f : fields) {
      PetscCheck(f.values.size() == rows * f.components, PETSC_COMM_SELF, PETSC_ERR_ARG_SIZ,
                 "time series field %s: %zu values for %zu entities x %d components", f.name.c_str(), f.values.size(),
                 rows, f.components);
      const int pc = PaddedComponents(f.components);
      std::vector<double> padded(rows * pc, 0.0);
      for (std::size_t i = 0; i < rows; ++i)
        for (int c = 0; c < f.components; ++c) padded[i * pc + c] = f.values[i * f.components + c];
      const std::string path = "/steps/" + std::to_string(count_) + "/" + group + "/" + f.name;
      ok &= WriteDataset(file_, path, padded.data(), H5T_NATIVE_DOUBLE, rows, pc);
      const char* type = f.components == 2 ? "Vector" : (f.components == 1 ? "Scalar" : "Matrix");
      g << "        <Attribute Name=\"" << f.name << "\" AttributeType=\"" << type << "\" Center=\"" << center
        << "\">\n          " << DataItem(h5Name_, path, rows, pc, false) << "\n        </Attribute>\n";
    }
    return PetscErrorCode(0);
  };
  PetscCall(put(vertexFields, nv_, "vertex_fields", "Node"));
  PetscCall(put(cellFields, nc_, "cell_fields", "Cell"));
  g << "      </Grid>\n";
  ok &= H5Fflush(file_, H5F_SCOPE_GLOBAL) >= 0;
  PetscCheck(ok, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "cannot write snapshot %d of the time series", count_);
  grids_ += g.str();
  ++count_;
  const std::string x = "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n<Xdmf Version=\"3.0\">\n"
                        "  <Domain>\n    <Grid Name=\"breakout series\" GridType=\"Collection\" "
                        "CollectionType=\"Temporal\">\n" + grids_ + "    </Grid>\n  </Domain>\n</Xdmf>\n";
  PetscCall(WriteTextFileAtomic(xmf_, x));
  PetscFunctionReturn(0);
}

PetscErrorCode TimeSeriesWriter::close() {
  PetscFunctionBeginUser;
  if (file_ >= 0) {
    const bool ok = H5Fclose(file_) >= 0;
    file_ = -1;
    PetscCheck(ok, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "cannot close the time series file");
  }
  PetscFunctionReturn(0);
}

PetscErrorCode SampleRay(const Mesh& mesh, double angle, int count, RayPoints& ray) {
  MPI_Comm comm = PetscObjectComm((PetscObject)mesh.dm);
  PetscMPIInt rank, size;
  PetscInt cStart, cEnd, vStart, vEnd;
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscCallMPI(MPI_Comm_size(comm, &size));
  PetscCheck(count >= 2, comm, PETSC_ERR_USER_INPUT, "-output_profile_points must be >= 2, got %d", count);
  PetscCheck(mesh.geometry.hasHole(), comm, PETSC_ERR_USER_INPUT,
             "-output_profile: the profile ray runs from the hole wall (-mesh_R_w) outwards; -mesh_geometry %s is a solid "
             "specimen with no hole", SceneKindName(mesh.geometry.kind));
  PetscCall(DMPlexGetHeightStratum(mesh.dm, 0, &cStart, &cEnd));
  PetscCall(DMPlexGetDepthStratum(mesh.dm, 0, &vStart, &vEnd));
  // Straight-sided triangles of the local cells.
  std::vector<double> tri(6 * (cEnd - cStart));
  for (PetscInt c = cStart; c < cEnd; ++c) {
    for (int k = 0; k < 3; ++k) {
      const PetscInt v = mesh.cellVertices[3 * (c - cStart) + k];
      tri[6 * (c - cStart) + 2 * k] = mesh.vertexXY[2 * v];
      tri[6 * (c - cStart) + 2 * k + 1] = mesh.vertexXY[2 * v + 1];
    }
  }
  auto locate = [&](double x, double y) -> PetscInt {
    for (PetscInt c = 0; c < cEnd - cStart; ++c) {
      const double* t = &tri[6 * c];
      const double d = (t[3] - t[5]) * (t[0] - t[4]) + (t[4] - t[2]) * (t[1] - t[5]);
      const double l0 = ((t[3] - t[5]) * (x - t[4]) + (t[4] - t[2]) * (y - t[5])) / d;
      const double l1 = ((t[5] - t[1]) * (x - t[4]) + (t[0] - t[4]) * (y - t[5])) / d;
      const double tol = -1e-12;
      if (l0 >= tol && l1 >= tol && 1.0 - l0 - l1 >= tol) return c + cStart;
    }
    return -1;
  };
  const double r0 = mesh.geometry.R_w, r1 = mesh.geometry.outerDistance(angle), span = r1 - r0;
  ray.r.resize(count);
  ray.xy.resize(2 * count);
  ray.cell.assign(count, -1);
  ray.owner.assign(count, -1);
  for (int i = 0; i < count; ++i) {
    double r = r0 + span * i / (count - 1);
    // A point on a curved boundary may lie just outside the straight-sided cells: move it
    // inwards by a growing fraction of the span until some rank finds it.
    const double inward = i < count / 2 ? 1.0 : -1.0;
    for (int attempt = 0; attempt < 40; ++attempt) {
      const double x = r * std::cos(angle), y = r * std::sin(angle);
      const PetscInt c = locate(x, y);
      int candidate = c >= 0 ? rank : size, owner;
      PetscCallMPI(MPI_Allreduce(&candidate, &owner, 1, MPI_INT, MPI_MIN, comm));
      if (owner < size) {
        ray.r[i] = r;
        ray.xy[2 * i] = x;
        ray.xy[2 * i + 1] = y;
        ray.owner[i] = owner;
        ray.cell[i] = owner == rank ? c : -1;
        break;
      }
      r += inward * span * 1e-9 * std::pow(2.0, attempt);
    }
    PetscCheck(ray.owner[i] >= 0, comm, PETSC_ERR_USER_INPUT,
               "profile point at r = %g, angle %g rad lies outside the mesh (check -mesh_R_w/-mesh_R_o for a user mesh)",
               r0 + span * i / (count - 1), angle);
  }
  PetscFunctionReturn(0);
}

PetscErrorCode ReduceRayValues(MPI_Comm comm, const RayPoints& ray, std::vector<double>& values) {
  PetscFunctionBeginUser;
  std::vector<double> local(ray.r.size(), 0.0);
  for (size_t i = 0; i < ray.r.size(); ++i)
    if (ray.cell[i] >= 0) local[i] = values[i];
  values.assign(ray.r.size(), 0.0);
  PetscCallMPI(MPI_Allreduce(local.data(), values.data(), static_cast<int>(local.size()), MPI_DOUBLE, MPI_SUM, comm));
  PetscFunctionReturn(0);
}

}  // namespace breakout
