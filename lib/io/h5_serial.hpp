// An HDF5 file written by rank 0 alone, with HDF5's POSIX driver: the
// distributed vectors are gathered to rank 0 first (in the natural ordering
// of their DMDA, the layout of PETSc's HDF5 viewer, which reads the files
// back on any number of ranks). No HDF5 call is collective, so a write that
// fails (a full disk, a quota) cannot leave a rank waiting inside HDF5:
// rank 0 records the first failure, skips the rest, and Close() shares the
// outcome, an error on every rank naming the file and the system's reason.
#pragma once

#include <hdf5.h>
#include <petscvec.h>

#include <cstdint>
#include <string>
#include <vector>

#include "core/petsc_util.hpp"

namespace rf {

// File access for rank 0's serial HDF5 files: the POSIX driver without
// HDF5's own file locks (the output directory has the run's lock; HDF5's
// flock fails on file systems without locks, such as some NFS and Lustre
// mounts). Close it with H5Pclose.
hid_t SerialFileAccess();

class SerialH5File {
 public:
  SerialH5File(MPI_Comm comm, std::string path) : comm_(comm), path_(std::move(path)) {}
  SerialH5File(const SerialH5File &) = delete;
  SerialH5File &operator=(const SerialH5File &) = delete;
  ~SerialH5File();
  // Creates (truncates) the file on rank 0. Collective.
  PetscErrorCode Create();
  // A DMDA's vector as [N][M] (dof 1) or [N][M][dof]; checksum (if not null):
  // ChecksumOf of its values in that order, on rank 0. Collective (a gather).
  PetscErrorCode WriteGrid(const std::string &name, Vec x, std::uint64_t *checksum = nullptr);
  // Numbers that every rank holds alike (rank 0's are written): [n], or
  // [n/bs][bs] for bs > 1. Not collective.
  void WriteArray(const std::string &name, const std::vector<double> &v, int bs);
  // Attributes of an object (a group or dataset path, "/" the root) already written.
  void Attribute(const std::string &object, const char *name, double value);
  void Attribute(const std::string &object, const char *name, int value);
  void Attribute(const std::string &object, const char *name, const std::string &value);
  // Closes and fsyncs the file; on a failure removes it and raises
  // "writing '<path>' failed: <reason>" on every rank. Collective.
  PetscErrorCode Close();

 private:
  bool Active() const { return file_ >= 0 && err_.empty(); }
  void Fail(const std::string &what);
  void Write(const std::string &name, const std::vector<hsize_t> &dims, const double *data);
  MPI_Comm comm_;
  std::string path_, err_;
  hid_t file_ = -1;
  int rank_ = 0;
};

}  // namespace rf
