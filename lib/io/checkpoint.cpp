#include "io/checkpoint.hpp"

#include <petscviewerhdf5.h>

#include <sstream>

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

PetscErrorCode WriteCheckpoint(MPI_Comm comm, const std::string &path, PetscInt step, double t,
                               const std::vector<std::pair<std::string, Vec>> &vecs, const StateBag &bag) {
  PetscFunctionBeginUser;
  const std::string tmp = path + ".tmp";
  PetscViewer viewer;
  PetscCall(PetscViewerHDF5Open(comm, tmp.c_str(), FILE_MODE_WRITE, &viewer));
  PetscCall(PetscViewerHDF5PushGroup(viewer, "/fluid"));
  for (const auto &v : vecs) {
    const char *old;
    PetscCall(PetscObjectGetName((PetscObject)v.second, &old));
    const std::string keep = old ? old : "";
    PetscCall(PetscObjectSetName((PetscObject)v.second, v.first.c_str()));
    PetscCall(VecView(v.second, viewer));
    PetscCall(PetscObjectSetName((PetscObject)v.second, keep.c_str()));
  }
  PetscCall(PetscViewerHDF5PopGroup(viewer));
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
  PetscCall(PetscViewerHDF5PushGroup(viewer, "/state"));
  PetscCall(VecView(x, viewer));
  PetscCall(PetscViewerHDF5PopGroup(viewer));
  PetscCall(VecDestroy(&x));
  const std::string idx = index.str();
  const PetscInt total = (PetscInt)flat.size();
  PetscCall(PetscViewerHDF5WriteAttribute(viewer, "/state", "index", PETSC_STRING, idx.c_str()));
  PetscCall(PetscViewerHDF5WriteAttribute(viewer, "/state", "length", PETSC_INT, &total));
  PetscCall(PetscViewerHDF5WriteAttribute(viewer, "/", "kind", PETSC_STRING, "retinaflaps checkpoint"));
  PetscCall(PetscViewerHDF5WriteAttribute(viewer, "/", "step", PETSC_INT, &step));
  PetscCall(PetscViewerHDF5WriteAttribute(viewer, "/", "time", PETSC_REAL, &t));
  PetscCall(PetscViewerDestroy(&viewer));
  PetscCall(RenameFile(comm, tmp, path));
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
