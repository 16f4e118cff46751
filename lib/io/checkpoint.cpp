#include "io/checkpoint.hpp"

#include <petscdmda.h>
#include <petscviewerhdf5.h>

#include <hdf5.h>

#include <cmath>
#include <cstring>
#include <sstream>

#include "io/field_writer.hpp"
#include "io/files.hpp"

namespace rf {

PetscErrorCode StateBag::Get(MPI_Comm comm, const std::string &name, std::vector<double> *v) const {
  PetscFunctionBeginUser;
  auto it = data_.find(name);
  PetscCheck(it != data_.end(), comm, kErrInput,
             "the checkpoint %s has no entry '%s': it was written by another case or version", source.c_str(),
             name.c_str());
  *v = it->second;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode StateBag::Get(MPI_Comm comm, const std::string &name, double *x) const {
  PetscFunctionBeginUser;
  std::vector<double> v;
  PetscCall(Get(comm, name, &v));
  PetscCheck(v.size() == 1, comm, kErrInput, "the checkpoint entry '%s' of %s is not a scalar", name.c_str(),
             source.c_str());
  *x = v[0];
  PetscFunctionReturn(PETSC_SUCCESS);
}

namespace {

// splitmix64's finaliser: a well-mixed 64-bit hash of one word.
std::uint64_t Mix(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

std::uint64_t Term(double value, std::uint64_t position) {
  std::uint64_t bits;
  std::memcpy(&bits, &value, sizeof bits);
  return Mix(bits ^ Mix(position));
}

std::string Hex(std::uint64_t x) { return Format("%016llx", (unsigned long long)x); }

}  // namespace

std::uint64_t ChecksumOf(const double *values, std::size_t n) {
  std::uint64_t sum = 0;
  for (std::size_t k = 0; k < n; ++k) sum += Term(values[k], k);
  return sum;
}

// The checksum of a vector as its HDF5 dataset holds it (the natural ordering
// of a DMDA's vector, the global ordering otherwise), from any rank layout.
PetscErrorCode VecChecksum(Vec x, std::uint64_t *sum) {
  PetscFunctionBeginUser;
  DM dm = nullptr;
  PetscCall(VecGetDM(x, &dm));
  PetscBool isda = PETSC_FALSE;
  if (dm) PetscCall(PetscObjectTypeCompare((PetscObject)dm, DMDA, &isda));
  PetscInt lo, n;
  PetscCall(VecGetOwnershipRange(x, &lo, nullptr));
  PetscCall(VecGetLocalSize(x, &n));
  PetscInt xs = 0, ys = 0, xm = 1, M = 1, dof = 1;
  if (isda) {
    PetscCall(DMDAGetCorners(dm, &xs, &ys, nullptr, &xm, nullptr, nullptr));
    PetscCall(DMDAGetInfo(dm, nullptr, &M, nullptr, nullptr, nullptr, nullptr, nullptr, &dof, nullptr, nullptr, nullptr,
                          nullptr, nullptr));
  }
  const PetscScalar *a;
  PetscCall(VecGetArrayRead(x, &a));
  std::uint64_t local = 0;
  for (PetscInt k = 0; k < n; ++k) {
    std::uint64_t pos = (std::uint64_t)(lo + k);
    if (isda) {
      const PetscInt c = k % dof, p = k / dof, i = xs + p % xm, j = ys + p / xm;
      pos = ((std::uint64_t)j * (std::uint64_t)M + (std::uint64_t)i) * (std::uint64_t)dof + (std::uint64_t)c;
    }
    local += Term(PetscRealPart(a[k]), pos);
  }
  PetscCall(VecRestoreArrayRead(x, &a));
  MPI_Comm comm;
  PetscCall(PetscObjectGetComm((PetscObject)x, &comm));
  unsigned long long total = 0, mine = local;
  PetscCallMPI(MPI_Allreduce(&mine, &total, 1, MPI_UNSIGNED_LONG_LONG, MPI_SUM, comm));
  *sum = total;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode WriteCheckpoint(MPI_Comm comm, const std::string &path, PetscInt step, double t,
                               const std::vector<std::pair<std::string, Vec>> &vecs, const StateBag &bag) {
  PetscFunctionBeginUser;
  const std::string tmp = path + ".tmp";
  {
    double values = 0;
    for (const auto &e : bag.Data()) values += (double)e.second.size();
    for (const auto &v : vecs) {
      PetscInt n;
      PetscCall(VecGetSize(v.second, &n));
      values += (double)n;
    }
    PetscCall(EnsureSpace(comm, tmp, 1.1 * 8.0 * values + 128e3));
  }
  CollectiveIO io(comm, tmp);
  PetscViewer viewer = nullptr;
  PetscCall(io.Step([&] { return PetscViewerHDF5Open(comm, tmp.c_str(), FILE_MODE_WRITE, &viewer); }));
  std::vector<std::string> sums;
  if (!io.Failed()) PetscCall(PetscViewerHDF5PushGroup(viewer, "/fluid"));
  for (const auto &v : vecs) {
    const char *old;
    PetscCall(PetscObjectGetName((PetscObject)v.second, &old));
    const std::string keep = old ? old : "";
    PetscCall(PetscObjectSetName((PetscObject)v.second, v.first.c_str()));
    PetscCall(io.Step([&] { return VecView(v.second, viewer); }));
    PetscCall(PetscObjectSetName((PetscObject)v.second, keep.c_str()));
    std::uint64_t sum;
    PetscCall(VecChecksum(v.second, &sum));
    sums.push_back(Hex(sum));
  }
  if (!io.Failed()) PetscCall(PetscViewerHDF5PopGroup(viewer));
  // The bag, flattened onto rank 0.
  std::ostringstream index;
  std::vector<double> flat;
  for (const auto &e : bag.Data()) {
    index << e.first << " " << flat.size() << " " << e.second.size() << ";";
    flat.insert(flat.end(), e.second.begin(), e.second.end());
  }
  PetscMPIInt rank;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  Vec x;
  PetscCall(VecCreate(comm, &x));
  PetscCall(VecSetSizes(x, rank == 0 ? (PetscInt)flat.size() : 0, (PetscInt)flat.size()));
  PetscCall(VecSetType(x, VECMPI));
  PetscCall(PetscObjectSetName((PetscObject)x, "bag"));
  if (rank == 0) {
    PetscScalar *a;
    PetscCall(VecGetArray(x, &a));
    for (size_t k = 0; k < flat.size(); ++k) a[k] = flat[k];
    PetscCall(VecRestoreArray(x, &a));
  }
  if (!io.Failed()) PetscCall(PetscViewerHDF5PushGroup(viewer, "/state"));
  PetscCall(io.Step([&] { return VecView(x, viewer); }));
  if (!io.Failed()) PetscCall(PetscViewerHDF5PopGroup(viewer));
  PetscCall(VecDestroy(&x));
  const std::string idx = index.str(), bag_sum = Hex(ChecksumOf(flat.data(), flat.size()));
  const PetscInt total = (PetscInt)flat.size();
  PetscCall(io.Step([&]() -> PetscErrorCode {
    PetscFunctionBeginUser;
    for (size_t k = 0; k < vecs.size(); ++k)
      PetscCall(PetscViewerHDF5WriteAttribute(viewer, ("/fluid/" + vecs[k].first).c_str(), "checksum", PETSC_STRING,
                                              sums[k].c_str()));
    PetscCall(PetscViewerHDF5WriteAttribute(viewer, "/state/bag", "checksum", PETSC_STRING, bag_sum.c_str()));
    PetscCall(PetscViewerHDF5WriteAttribute(viewer, "/state", "index", PETSC_STRING, idx.c_str()));
    PetscCall(PetscViewerHDF5WriteAttribute(viewer, "/state", "length", PETSC_INT, &total));
    PetscCall(PetscViewerHDF5WriteAttribute(viewer, "/", "kind", PETSC_STRING, "retinaflaps checkpoint"));
    PetscCall(PetscViewerHDF5WriteAttribute(viewer, "/", "step", PETSC_INT, &step));
    PetscCall(PetscViewerHDF5WriteAttribute(viewer, "/", "time", PETSC_REAL, &t));
    PetscFunctionReturn(PETSC_SUCCESS);
  }));
  PetscCall(CloseViewer(&io, &viewer));
  if (io.Failed() && rank == 0) std::remove(tmp.c_str());
  PetscCall(io.Finish());
  // On disk before it takes the name: a crash leaves the old checkpoint or the whole new one.
  PetscCall(SyncFile(comm, tmp));
  PetscCall(RenameFile(comm, tmp, path));
  PetscFunctionReturn(PETSC_SUCCESS);
}

namespace {

// One dataset of an open checkpoint: read whole, finite, its checksum attribute matched.
std::string VerifyDataset(hid_t file, const std::string &name, bool *had_sum) {
  *had_sum = false;
  const hid_t d = H5Dopen2(file, name.c_str(), H5P_DEFAULT);
  if (d < 0) return "no dataset " + name;
  std::string why;
  const hid_t space = H5Dget_space(d);
  const hssize_t n = space >= 0 ? H5Sget_simple_extent_npoints(space) : -1;
  if (space >= 0) H5Sclose(space);
  std::vector<double> data(n > 0 ? (size_t)n : 0);
  if (n < 0) why = "cannot read the shape of " + name;
  else if (n > 0 && H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()) < 0)
    why = "cannot read " + name + " (" + Hdf5ErrorReason() + ")";
  if (why.empty())
    for (size_t k = 0; k < data.size(); ++k)
      if (!std::isfinite(data[k])) {
        why = Format("%s holds a value that is not finite (entry %zu)", name.c_str(), k);
        break;
      }
  if (why.empty() && H5Aexists(d, "checksum") > 0) {
    *had_sum = true;
    const hid_t a = H5Aopen(d, "checksum", H5P_DEFAULT);
    const hid_t type = a >= 0 ? H5Aget_type(a) : -1;
    std::string stored;
    if (type >= 0 && H5Tget_class(type) == H5T_STRING) {
      if (H5Tis_variable_str(type) > 0) {
        char *str = nullptr;
        if (H5Aread(a, type, &str) >= 0 && str) {
          stored = str;
          H5free_memory(str);
        }
      } else {
        std::vector<char> buf(H5Tget_size(type) + 1, 0);
        if (H5Aread(a, type, buf.data()) >= 0) stored = buf.data();
      }
    }
    if (type >= 0) H5Tclose(type);
    if (a >= 0) H5Aclose(a);
    const std::string got = Hex(ChecksumOf(data.data(), data.size()));
    if (stored != got) why = Format("the checksum of %s does not match (stored %s, read %s)", name.c_str(),
                                    stored.c_str(), got.c_str());
  }
  H5Dclose(d);
  return why;
}

}  // namespace

PetscErrorCode VerifyCheckpoint(MPI_Comm comm, const std::string &path, std::string *reason) {
  PetscFunctionBeginUser;
  PetscMPIInt rank;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  std::string why;
  if (rank == 0) {
    // Serially on rank 0 with HDF5 itself (no collective call can be left waiting).
    const htri_t ok = H5Fis_hdf5(path.c_str());
    const hid_t f = ok > 0 ? H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT) : -1;
    if (!FileExists(path)) why = "no such file";
    else if (f < 0) {
      const std::string h5 = Hdf5ErrorReason();
      why = "not a readable HDF5 file (truncated, emptied or overwritten?)" + (h5.empty() ? "" : ": " + h5);
    } else {
      if (H5Aexists(f, "kind") <= 0) why = "not a retinaflaps checkpoint (no attribute 'kind')";
      std::vector<std::string> names;
      if (why.empty()) {
        // Every dataset of /fluid, then /state/bag.
        const hid_t g = H5Gopen2(f, "/fluid", H5P_DEFAULT);
        if (g >= 0) {
          H5G_info_t info;
          if (H5Gget_info(g, &info) >= 0)
            for (hsize_t k = 0; k < info.nlinks; ++k) {
              char buf[256];
              if (H5Lget_name_by_idx(g, ".", H5_INDEX_NAME, H5_ITER_INC, k, buf, sizeof buf, H5P_DEFAULT) > 0)
                names.push_back(std::string("/fluid/") + buf);
            }
          H5Gclose(g);
        }
        names.push_back("/state/bag");
      }
      bool any_sum = false;
      for (const std::string &n : names) {
        if (!why.empty()) break;
        bool had;
        why = VerifyDataset(f, n, &had);
        any_sum = any_sum || had;
      }
      (void)any_sum;  // checkpoints of older versions carry no checksums: only their readability is checked
      H5Fclose(f);
    }
    H5Eclear2(H5E_DEFAULT);
  }
  int len = (int)why.size();
  PetscCallMPI(MPI_Bcast(&len, 1, MPI_INT, 0, comm));
  why.resize(len);
  if (len) PetscCallMPI(MPI_Bcast(why.data(), len, MPI_CHAR, 0, comm));
  *reason = why;
  PetscFunctionReturn(PETSC_SUCCESS);
}

namespace {
PetscErrorCode OpenCheckpoint(MPI_Comm comm, const std::string &path, PetscViewer *viewer) {
  PetscFunctionBeginUser;
  PetscCheck(FileExists(path), comm, kErrInput, "-restart: no checkpoint file '%s'", path.c_str());
  PetscCall(PetscViewerHDF5Open(comm, path.c_str(), FILE_MODE_READ, viewer));
  PetscBool has;
  PetscCall(PetscViewerHDF5HasAttribute(*viewer, "/", "kind", &has));
  PetscCheck(has, comm, kErrInput, "-restart: '%s' is not a retinaflaps checkpoint", path.c_str());
  PetscFunctionReturn(PETSC_SUCCESS);
}
}  // namespace

PetscErrorCode ReadCheckpointVecs(MPI_Comm comm, const std::string &path,
                                  const std::vector<std::pair<std::string, Vec>> &vecs) {
  PetscFunctionBeginUser;
  PetscViewer viewer;
  PetscCall(OpenCheckpoint(comm, path, &viewer));
  PetscCall(PetscViewerHDF5PushGroup(viewer, "/fluid"));
  for (const auto &v : vecs) {
    PetscBool exists;
    PetscCall(PetscViewerHDF5HasDataset(viewer, v.first.c_str(), &exists));
    PetscCheck(exists, comm, kErrInput, "-restart: checkpoint '%s' has no field '%s' (another case?)", path.c_str(),
               v.first.c_str());
    const char *old;
    PetscCall(PetscObjectGetName((PetscObject)v.second, &old));
    const std::string keep = old ? old : "";
    PetscCall(PetscObjectSetName((PetscObject)v.second, v.first.c_str()));
    PetscCall(VecLoad(v.second, viewer));
    PetscCall(PetscObjectSetName((PetscObject)v.second, keep.c_str()));
  }
  PetscCall(PetscViewerHDF5PopGroup(viewer));
  PetscCall(PetscViewerDestroy(&viewer));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode ReadCheckpointState(MPI_Comm comm, const std::string &path, StateBag *bag) {
  PetscFunctionBeginUser;
  PetscViewer viewer;
  PetscCall(OpenCheckpoint(comm, path, &viewer));
  char *idx = nullptr;
  PetscInt total = 0;
  PetscCall(PetscViewerHDF5ReadAttribute(viewer, "/state", "index", PETSC_STRING, nullptr, &idx));
  PetscCall(PetscViewerHDF5ReadAttribute(viewer, "/state", "length", PETSC_INT, nullptr, &total));
  PetscMPIInt rank;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  Vec x;
  PetscCall(VecCreate(comm, &x));
  PetscCall(VecSetSizes(x, rank == 0 ? total : 0, total));
  PetscCall(VecSetType(x, VECMPI));
  PetscCall(PetscObjectSetName((PetscObject)x, "bag"));
  PetscCall(PetscViewerHDF5PushGroup(viewer, "/state"));
  PetscCall(VecLoad(x, viewer));
  PetscCall(PetscViewerHDF5PopGroup(viewer));
  std::vector<double> flat(total);
  if (rank == 0) {
    const PetscScalar *a;
    PetscCall(VecGetArrayRead(x, &a));
    for (PetscInt k = 0; k < total; ++k) flat[k] = PetscRealPart(a[k]);
    PetscCall(VecRestoreArrayRead(x, &a));
  }
  PetscCall(VecDestroy(&x));
  PetscCallMPI(MPI_Bcast(flat.data(), (int)total, MPI_DOUBLE, 0, comm));
  PetscCall(PetscViewerDestroy(&viewer));
  bag->Data().clear();
  bag->source = path;
  std::istringstream in(idx ? idx : "");
  std::string entry;
  while (std::getline(in, entry, ';')) {
    std::istringstream e(entry);
    std::string name;
    size_t off, len;
    if (!(e >> name >> off >> len)) continue;
    PetscCheck(off + len <= flat.size(), comm, kErrInput, "checkpoint '%s' is corrupted (entry %s)", path.c_str(),
               name.c_str());
    bag->Put(name, std::vector<double>(flat.begin() + off, flat.begin() + off + len));
  }
  PetscCall(PetscFree(idx));
  PetscFunctionReturn(PETSC_SUCCESS);
}

}  // namespace rf
