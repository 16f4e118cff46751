// File-system helpers. Every function is collective over comm: rank 0 does the
// work (or every rank does its part) and the outcome is shared, so that a
// failure on any rank raises the same error on every rank (no rank is left
// waiting in a collective call). A failed write is PETSC_ERR_FILE_WRITE (exit
// status 2) with the file and the system's reason (strerror) in the message.
#pragma once

#include <cstdio>
#include <string>
#include <vector>

#include "core/petsc_util.hpp"

namespace rf {

// Every rank's outcome ("" = success) becomes the same on every rank: if any
// rank failed, every rank gets the message of the lowest-numbered failing rank.
PetscErrorCode AgreeOnOutcome(MPI_Comm comm, std::string *err);

// The most specific reason HDF5 recorded for its last failure (its error
// stack), with the system's error when it names one; "" if none.
std::string Hdf5ErrorReason();
// Turns off HDF5's printing of its error stack (the errors are reported as one
// line by the callers). Call once on every rank.
void QuietHdf5();

// mkdir -p, then a check that files can be created in it; errors with the path
// and the system's reason, on every rank.
PetscErrorCode MakeDirectories(MPI_Comm comm, const std::string &path);

// Writes text to path atomically: to path.tmp, fsync, rename, fsync of the
// directory (a reader never sees a half-written file, a crash leaves the old
// one or the new one).
PetscErrorCode WriteTextFileAtomic(MPI_Comm comm, const std::string &path, const std::string &text);
// Appends text to path (creates it), fsynced.
PetscErrorCode AppendTextFile(MPI_Comm comm, const std::string &path, const std::string &text);

// Renames from -> to on rank 0 (atomic on POSIX file systems), then fsyncs the
// directory of `to`.
PetscErrorCode RenameFile(MPI_Comm comm, const std::string &from, const std::string &to);
// fsync of a file (rank 0); errors with the system's reason.
PetscErrorCode SyncFile(MPI_Comm comm, const std::string &path);
// fsync of a directory (rank 0 only; returns errno, 0 on success). Not collective.
int SyncDirectory(const std::string &dir);
// The directory part of a path ("." if none).
std::string DirectoryOf(const std::string &path);

bool FileExists(const std::string &path);

// A CSV file written by rank 0: a header row, then one row of numbers per call.
// Rows are flushed as they are written, so the file is complete up to the last
// finished step whatever happens to the process. A failed write (disk full,
// quota) is an error on every rank naming the file and the reason; the row
// that failed is cut off again, so the file holds only whole rows.
class CsvWriter {
 public:
  CsvWriter() = default;
  CsvWriter(const CsvWriter &) = delete;
  CsvWriter &operator=(const CsvWriter &) = delete;
  ~CsvWriter();

  PetscErrorCode Open(MPI_Comm comm, const std::string &path, const std::vector<std::string> &columns);
  // Re-opens a file written before, truncated to `bytes` (its length at a
  // checkpoint), to append to it; an input error if its header row is not
  // `columns`, or if it is shorter than `bytes`.
  PetscErrorCode Reopen(MPI_Comm comm, const std::string &path, const std::vector<std::string> &columns,
                        double bytes);
  // The file's length now (rank 0's, on every rank), after an fsync (so that a
  // checkpoint never records rows that are not on disk). Collective.
  PetscErrorCode Bytes(double *bytes) const;
  // One row. Collective (the outcome of rank 0's write is shared).
  PetscErrorCode Row(const std::vector<double> &values);
  PetscErrorCode Close();
  size_t Columns() const { return ncol_; }

 private:
  MPI_Comm comm_ = MPI_COMM_NULL;
  FILE *fp_ = nullptr;
  size_t ncol_ = 0;
  std::string path_;
};

}  // namespace rf

namespace rf {

// An advisory lock (fcntl) on <dir>/.lock, held by rank 0 for the life of the
// object: the file records the holder's host and PID. A second run into the
// same directory is refused naming them; a lock file whose holder has died
// (the system released its lock) is taken over, with a message.
class DirectoryLock {
 public:
  DirectoryLock() = default;
  DirectoryLock(const DirectoryLock &) = delete;
  DirectoryLock &operator=(const DirectoryLock &) = delete;
  ~DirectoryLock();
  // Collective; an input error (exit status 1) if the directory is in use or
  // cannot hold the lock file. Nothing is done if this object holds it already.
  PetscErrorCode Acquire(MPI_Comm comm, const std::string &dir);
  bool Held() const { return held_; }

 private:
  int fd_ = -1;
  bool held_ = false;
};

}  // namespace rf
