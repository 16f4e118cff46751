// File-system helpers. Every function is collective over comm: rank 0 does the
// work and broadcasts the outcome, so that a failure raises the same error on
// every rank (no rank is left waiting in a collective call).
#pragma once

#include <cstdio>
#include <string>
#include <vector>

#include "core/petsc_util.hpp"

namespace rf {

// mkdir -p; errors with the path and the system's reason.
PetscErrorCode MakeDirectories(MPI_Comm comm, const std::string &path);

// Writes text to path atomically: to path.tmp, then rename (a reader never sees
// a half-written file).
PetscErrorCode WriteTextFileAtomic(MPI_Comm comm, const std::string &path, const std::string &text);

// Renames from -> to on rank 0 (atomic on POSIX file systems).
PetscErrorCode RenameFile(MPI_Comm comm, const std::string &from, const std::string &to);

bool FileExists(const std::string &path);

// A CSV file written by rank 0: a header row, then one row of numbers per call.
// Rows are flushed as they are written, so the file is complete up to the last
// finished step whatever happens to the process.
class CsvWriter {
 public:
  CsvWriter() = default;
  CsvWriter(const CsvWriter &) = delete;
  CsvWriter &operator=(const CsvWriter &) = delete;
  ~CsvWriter();

  PetscErrorCode Open(MPI_Comm comm, const std::string &path, const std::vector<std::string> &columns);
  // Re-opens a file written before, truncated to `bytes` (its length at a
  // checkpoint), to append to it; an input error if its header row is not
  // `columns`.
  PetscErrorCode Reopen(MPI_Comm comm, const std::string &path, const std::vector<std::string> &columns,
                        double bytes);
  // The file's length now (rank 0's, on every rank). Collective.
  PetscErrorCode Bytes(double *bytes) const;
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
