#include "io/checkpoint.hpp"

#include <petscdmda.h>
#include <petscviewerhdf5.h>

#include <hdf5.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>

#include "io/files.hpp"
#include "io/h5_serial.hpp"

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

PetscErrorCode WriteCheckpoint(MPI_Comm comm, const std::string &path, PetscInt step, double t,
                               const std::vector<std::pair<std::string, Vec>> &vecs, const StateBag &bag) {
  PetscFunctionBeginUser;
  const std::string tmp = path + ".tmp";
  // Written by rank 0 alone (io/h5_serial.hpp): a failure is one error on every rank.
  SerialH5File h5(comm, tmp);
  PetscCall(h5.Create());
  std::vector<std::string> sums;
  for (const auto &v : vecs) {
    std::uint64_t sum = 0;
    PetscCall(h5.WriteGrid("/fluid/" + v.first, v.second, &sum));
    sums.push_back(Hex(sum));
  }
  // The bag, flattened (identical on every rank).
  std::ostringstream index;
  std::vector<double> flat;
  for (const auto &e : bag.Data()) {
    index << e.first << " " << flat.size() << " " << e.second.size() << ";";
    flat.insert(flat.end(), e.second.begin(), e.second.end());
  }
  h5.WriteArray("/state/bag", flat, 1);
  for (size_t k = 0; k < vecs.size(); ++k) h5.Attribute("/fluid/" + vecs[k].first, "checksum", sums[k]);
  h5.Attribute("/state/bag", "checksum", Hex(ChecksumOf(flat.data(), flat.size())));
  h5.Attribute("/state", "index", index.str());
  h5.Attribute("/state", "length", (int)flat.size());
  h5.Attribute("/", "kind", std::string("retinaflaps checkpoint"));
  h5.Attribute("/", "step", (int)step);
  h5.Attribute("/", "time", (double)t);
  PetscCall(h5.Close());  // fsynced: on disk before it takes the name
  PetscCall(RenameFile(comm, tmp, path));
  PetscFunctionReturn(PETSC_SUCCESS);
}

namespace {

// One dataset of an open checkpoint: read whole, finite (the fields), its checksum matched.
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
  // The flow's fields are finite in every checkpoint (the run stops before one
  // is written otherwise); the bag may hold NaN or inf as markers.
  if (why.empty() && name.rfind("/fluid/", 0) == 0)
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
    const hid_t fapl = SerialFileAccess();
    const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, fapl);
    H5Pclose(fapl);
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
                                  const std::vector<std::pair<std::string, Vec>> &vecs,
                                  const std::vector<std::string> &optional, std::vector<std::string> *missing) {
  PetscFunctionBeginUser;
  PetscViewer viewer;
  PetscCall(OpenCheckpoint(comm, path, &viewer));
  PetscCall(PetscViewerHDF5PushGroup(viewer, "/fluid"));
  for (const auto &v : vecs) {
    PetscBool exists;
    PetscCall(PetscViewerHDF5HasDataset(viewer, v.first.c_str(), &exists));
    if (!exists && std::find(optional.begin(), optional.end(), v.first) != optional.end()) {
      if (missing) missing->push_back(v.first);
      continue;
    }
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
