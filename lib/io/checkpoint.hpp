// Checkpoint files: everything an exact continuation needs, in one HDF5 file.
//
//   /fluid/<name>   grid vectors (natural ordering: a checkpoint written on one
//                   number of ranks restarts on any other)
//   /state/bag      every other number of the state, flattened; the attribute
//                   /state:index lists "name offset length;" for each entry
//   /:kind = "retinaflaps checkpoint", /:step, /:time
//   <dataset>:checksum  on every dataset: a 64-bit checksum of its values in
//                   the file's order (16 hex digits; ChecksumOf), independent
//                   of the number of ranks that wrote or read it
//
// Files are written to a temporary name, fsynced, and renamed when complete
// (the directory fsynced after the rename), so a kill or a crash during the
// write leaves the previous checkpoint intact. Rank 0 writes the file alone
// (io/h5_serial.hpp): a full disk is one error on every rank, the temporary
// file removed.
#pragma once

#include <petscvec.h>
#include <petscviewer.h>

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "core/petsc_util.hpp"

namespace rf {

// The non-grid state: named arrays of doubles (integers and flags included;
// doubles hold them exactly), identical on every rank.
class StateBag {
 public:
  void Put(const std::string &name, const std::vector<double> &v) { data_[name] = v; }
  void Put(const std::string &name, double x) { data_[name] = {x}; }
  bool Has(const std::string &name) const { return data_.count(name) > 0; }
  // Errors (with the checkpoint's name) if the entry is missing.
  PetscErrorCode Get(MPI_Comm comm, const std::string &name, std::vector<double> *v) const;
  PetscErrorCode Get(MPI_Comm comm, const std::string &name, double *x) const;
  template <class T>
  PetscErrorCode GetAs(MPI_Comm comm, const std::string &name, T *x) const {
    double d;
    PetscErrorCode e = Get(comm, name, &d);
    *x = (T)d;
    return e;
  }
  const std::map<std::string, std::vector<double>> &Data() const { return data_; }
  std::map<std::string, std::vector<double>> &Data() { return data_; }
  std::string source;  // the file it came from (messages)

 private:
  std::map<std::string, std::vector<double>> data_;
};

// Writes a checkpoint: grid vectors (name -> Vec) and the bag. Collective.
PetscErrorCode WriteCheckpoint(MPI_Comm comm, const std::string &path, PetscInt step, double t,
                               const std::vector<std::pair<std::string, Vec>> &vecs, const StateBag &bag);
// Whether a checkpoint can be continued from: readable, a checkpoint, every
// dataset finite and matching its checksum. reason: "" if so, else why not
// (one line). Collective (rank 0 reads the file serially); never an error
// for a damaged file.
PetscErrorCode VerifyCheckpoint(MPI_Comm comm, const std::string &path, std::string *reason);
// The checksum of n values at positions 0..n-1 (a dataset's, in the file's order).
std::uint64_t ChecksumOf(const double *values, std::size_t n);
// Reads one in two parts: the bag first (so that the caller can check that the
// checkpoint fits the set-up before loading fields of the wrong size), then the
// named grid vectors (created by the caller on their DM). Clear errors for a
// file that is not a checkpoint. A vector named in optional may be missing
// from the file (written by an older version): it is then left as it is and
// its name appended to *missing.
PetscErrorCode ReadCheckpointState(MPI_Comm comm, const std::string &path, StateBag *bag);
PetscErrorCode ReadCheckpointVecs(MPI_Comm comm, const std::string &path,
                                  const std::vector<std::pair<std::string, Vec>> &vecs,
                                  const std::vector<std::string> &optional = {},
                                  std::vector<std::string> *missing = nullptr);

}  // namespace rf
