#include "io/h5_serial.hpp"

#include <fcntl.h>
#include <petscdmda.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "io/checkpoint.hpp"
#include "io/files.hpp"

namespace rf {

hid_t SerialFileAccess() {
  const hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
  H5Pset_fapl_sec2(fapl);
  H5Pset_file_locking(fapl, 0, 1);
  return fapl;
}

SerialH5File::~SerialH5File() {
  if (file_ >= 0) {
    H5Fclose(file_);
    std::remove(path_.c_str());
  }
}

void SerialH5File::Fail(const std::string &what) {
  if (!err_.empty()) return;
  const int sys = errno;
  const std::string h5 = Hdf5ErrorReason();
  std::string why = h5;
  if (sys && h5.find(std::strerror(sys)) == std::string::npos)
    why = std::string(std::strerror(sys)) + (h5.empty() ? "" : "; HDF5: " + h5);
  err_ = why.empty() ? what : why + " (" + what + ")";
  H5Eclear2(H5E_DEFAULT);
}

PetscErrorCode SerialH5File::Create() {
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(comm_, &rank_));
  std::string err;
  if (rank_ == 0) {
    errno = 0;
    const hid_t fapl = SerialFileAccess();
    file_ = H5Fcreate(path_.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
    H5Pclose(fapl);
    if (file_ < 0) {
      Fail("creating the file");
      err = err_;
    }
  }
  PetscCall(AgreeOnOutcome(comm_, &err));
  PetscCheck(err.empty(), comm_, PETSC_ERR_FILE_WRITE, "writing '%s' failed: %s", path_.c_str(), err.c_str());
  PetscFunctionReturn(PETSC_SUCCESS);
}

void SerialH5File::Write(const std::string &name, const std::vector<hsize_t> &dims, const double *data) {
  if (!Active()) return;
  errno = 0;
  const hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
  H5Pset_create_intermediate_group(lcpl, 1);
  const hid_t space = H5Screate_simple((int)dims.size(), dims.data(), nullptr);
  const hid_t d = space >= 0 ? H5Dcreate2(file_, name.c_str(), H5T_NATIVE_DOUBLE, space, lcpl, H5P_DEFAULT, H5P_DEFAULT)
                             : -1;
  if (d < 0) Fail("creating " + name);
  else if (H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0) Fail("writing " + name);
  if (d >= 0 && H5Dclose(d) < 0) Fail("writing " + name);
  if (space >= 0) H5Sclose(space);
  H5Pclose(lcpl);
}

PetscErrorCode SerialH5File::WriteGrid(const std::string &name, Vec x, std::uint64_t *checksum) {
  PetscFunctionBeginUser;
  DM dm;
  PetscCall(VecGetDM(x, &dm));
  PetscCheck(dm, comm_, PETSC_ERR_ARG_WRONG, "%s: the vector has no DMDA", name.c_str());
  PetscInt M, N, dof;
  PetscCall(DMDAGetInfo(dm, nullptr, &M, &N, nullptr, nullptr, nullptr, nullptr, &dof, nullptr, nullptr, nullptr,
                        nullptr, nullptr));
  Vec natural, seq;
  VecScatter to0;
  PetscCall(DMDACreateNaturalVector(dm, &natural));
  PetscCall(DMDAGlobalToNaturalBegin(dm, x, INSERT_VALUES, natural));
  PetscCall(DMDAGlobalToNaturalEnd(dm, x, INSERT_VALUES, natural));
  PetscCall(VecScatterCreateToZero(natural, &to0, &seq));
  PetscCall(VecScatterBegin(to0, natural, seq, INSERT_VALUES, SCATTER_FORWARD));
  PetscCall(VecScatterEnd(to0, natural, seq, INSERT_VALUES, SCATTER_FORWARD));
  if (rank_ == 0) {
    const PetscScalar *a;
    PetscInt n;
    PetscCall(VecGetLocalSize(seq, &n));
    PetscCall(VecGetArrayRead(seq, &a));
    std::vector<hsize_t> dims = {(hsize_t)N, (hsize_t)M};
    if (dof > 1) dims.push_back((hsize_t)dof);
    Write(name, dims, (const double *)a);
    if (checksum) *checksum = ChecksumOf((const double *)a, (size_t)n);
    PetscCall(VecRestoreArrayRead(seq, &a));
  }
  PetscCall(VecScatterDestroy(&to0));
  PetscCall(VecDestroy(&seq));
  PetscCall(VecDestroy(&natural));
  PetscFunctionReturn(PETSC_SUCCESS);
}

void SerialH5File::WriteArray(const std::string &name, const std::vector<double> &v, int bs) {
  if (rank_ != 0) return;
  std::vector<hsize_t> dims = {(hsize_t)(v.size() / (bs > 1 ? bs : 1))};
  if (bs > 1) dims.push_back((hsize_t)bs);
  const double none = 0;
  Write(name, dims, v.empty() ? &none : v.data());
}

namespace {
bool PutAttribute(hid_t file, const std::string &object, const char *name, hid_t type, const void *value) {
  const hid_t space = H5Screate(H5S_SCALAR);
  const hid_t a = H5Acreate_by_name(file, object.c_str(), name, type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  const bool ok = a >= 0 && H5Awrite(a, type, value) >= 0;
  if (a >= 0) H5Aclose(a);
  H5Sclose(space);
  return ok;
}
}  // namespace

void SerialH5File::Attribute(const std::string &object, const char *name, double value) {
  if (Active() && !PutAttribute(file_, object, name, H5T_NATIVE_DOUBLE, &value)) Fail(object + ":" + name);
}

void SerialH5File::Attribute(const std::string &object, const char *name, int value) {
  if (Active() && !PutAttribute(file_, object, name, H5T_NATIVE_INT, &value)) Fail(object + ":" + name);
}

void SerialH5File::Attribute(const std::string &object, const char *name, const std::string &value) {
  if (!Active()) return;
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, value.size() + 1);
  if (!PutAttribute(file_, object, name, type, value.c_str())) Fail(object + ":" + name);
  H5Tclose(type);
}

PetscErrorCode SerialH5File::Close() {
  PetscFunctionBeginUser;
  std::string err;
  if (rank_ == 0) {
    if (file_ >= 0) {
      errno = 0;
      if (H5Fclose(file_) < 0) Fail("closing the file");
      file_ = -1;
    }
    if (err_.empty()) {  // on disk before the caller renames it into place
      const int fd = open(path_.c_str(), O_RDONLY);
      if (fd < 0 || fsync(fd) != 0) err_ = std::string(std::strerror(errno)) + " (syncing the file)";
      if (fd >= 0) close(fd);
    }
    if (!err_.empty()) std::remove(path_.c_str());
    err = err_;
  }
  PetscCall(AgreeOnOutcome(comm_, &err));
  PetscCheck(err.empty(), comm_, PETSC_ERR_FILE_WRITE, "writing '%s' failed: %s", path_.c_str(), err.c_str());
  PetscFunctionReturn(PETSC_SUCCESS);
}

}  // namespace rf
