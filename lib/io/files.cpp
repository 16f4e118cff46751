#include "io/files.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace rf {
namespace {

// Broadcasts rank 0's error text; returns it on every rank ("" = success).
PetscErrorCode ShareOutcome(MPI_Comm comm, std::string *err) {
  PetscFunctionBeginUser;
  int len = (int)err->size();
  PetscCallMPI(MPI_Bcast(&len, 1, MPI_INT, 0, comm));
  err->resize(len);
  if (len) PetscCallMPI(MPI_Bcast(err->data(), len, MPI_CHAR, 0, comm));
  PetscFunctionReturn(PETSC_SUCCESS);
}

int Rank(MPI_Comm comm) {
  int r = 0;
  MPI_Comm_rank(comm, &r);
  return r;
}

}  // namespace

bool FileExists(const std::string &path) {
  struct stat st;
  return stat(path.c_str(), &st) == 0;
}

PetscErrorCode MakeDirectories(MPI_Comm comm, const std::string &path) {
  PetscFunctionBeginUser;
  std::string err;
  if (Rank(comm) == 0) {
    std::string partial;
    for (size_t pos = 0; pos <= path.size(); ++pos) {
      if (pos == path.size() || path[pos] == '/') {
        partial = path.substr(0, pos);
        if (!partial.empty() && !FileExists(partial) && mkdir(partial.c_str(), 0775) != 0 && errno != EEXIST) {
          err = Format("cannot create the output directory '%s': %s", partial.c_str(), std::strerror(errno));
          break;
        }
      }
    }
    struct stat st;
    if (err.empty() && (stat(path.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)))
      err = Format("the output path '%s' exists and is not a directory", path.c_str());
  }
  PetscCall(ShareOutcome(comm, &err));
  PetscCheck(err.empty(), comm, kErrInput, "%s (option -output_dir)", err.c_str());
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode WriteTextFileAtomic(MPI_Comm comm, const std::string &path, const std::string &text) {
  PetscFunctionBeginUser;
  std::string err;
  if (Rank(comm) == 0) {
    const std::string tmp = path + ".tmp";
    FILE *fp = std::fopen(tmp.c_str(), "w");
    if (!fp) {
      err = Format("cannot write '%s': %s", tmp.c_str(), std::strerror(errno));
    } else {
      const bool ok = std::fwrite(text.data(), 1, text.size(), fp) == text.size();
      const bool closed = std::fclose(fp) == 0;
      if (!ok || !closed) err = Format("writing '%s' failed (disk full?)", tmp.c_str());
      else if (std::rename(tmp.c_str(), path.c_str()) != 0)
        err = Format("cannot rename '%s' to '%s': %s", tmp.c_str(), path.c_str(), std::strerror(errno));
    }
  }
  PetscCall(ShareOutcome(comm, &err));
  PetscCheck(err.empty(), comm, PETSC_ERR_FILE_WRITE, "%s", err.c_str());
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode RenameFile(MPI_Comm comm, const std::string &from, const std::string &to) {
  PetscFunctionBeginUser;
  std::string err;
  if (Rank(comm) == 0 && std::rename(from.c_str(), to.c_str()) != 0)
    err = Format("cannot rename '%s' to '%s': %s", from.c_str(), to.c_str(), std::strerror(errno));
  PetscCall(ShareOutcome(comm, &err));
  PetscCheck(err.empty(), comm, PETSC_ERR_FILE_WRITE, "%s", err.c_str());
  PetscFunctionReturn(PETSC_SUCCESS);
}

CsvWriter::~CsvWriter() {
  if (fp_) std::fclose(fp_);
}

PetscErrorCode CsvWriter::Open(MPI_Comm comm, const std::string &path, const std::vector<std::string> &columns) {
  PetscFunctionBeginUser;
  comm_ = comm;
  path_ = path;
  ncol_ = columns.size();
  std::string err;
  if (Rank(comm) == 0) {
    fp_ = std::fopen(path.c_str(), "w");
    if (!fp_) {
      err = Format("cannot write '%s': %s", path.c_str(), std::strerror(errno));
    } else {
      std::fprintf(fp_, "%s\n", Join(columns, ",").c_str());
      std::fflush(fp_);
    }
  }
  PetscCall(ShareOutcome(comm, &err));
  PetscCheck(err.empty(), comm, PETSC_ERR_FILE_WRITE, "%s", err.c_str());
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode CsvWriter::Reopen(MPI_Comm comm, const std::string &path, const std::vector<std::string> &columns,
                                 double bytes) {
  PetscFunctionBeginUser;
  comm_ = comm;
  path_ = path;
  ncol_ = columns.size();
  std::string err;
  if (Rank(comm) == 0) {
    // The header row first: rows of another set of columns (options changed
    // at the restart) would leave a file no reader can take.
    std::string header;
    FILE *f = std::fopen(path.c_str(), "r");
    const bool opened = f != nullptr;
    const int open_errno = errno;
    if (opened) {
      for (int ch; (ch = std::fgetc(f)) != EOF && ch != '\n';) header += (char)ch;
      std::fclose(f);
    }
    const std::string expected = Join(columns, ",");
    if (!opened)
      err = Format("cannot continue '%s' from the checkpoint (%s)", path.c_str(),
                   FileExists(path) ? std::strerror(open_errno) : "the file is missing");
    else if (header != expected)
      err = Format("'%s' has the columns\n  %s\nbut this run writes\n  %s\n(an option that sets them changed since "
                   "the checkpoint): restart with the same options, or start a new run",
                   path.c_str(), header.c_str(), expected.c_str());
    else if (truncate(path.c_str(), (off_t)bytes) != 0)
      err = Format("cannot continue '%s' from the checkpoint (%s)", path.c_str(), std::strerror(errno));
    else if (!(fp_ = std::fopen(path.c_str(), "a")))
      err = Format("cannot append to '%s': %s", path.c_str(), std::strerror(errno));
  }
  PetscCall(ShareOutcome(comm, &err));
  PetscCheck(err.empty(), comm, kErrInput, "-restart: %s", err.c_str());
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode CsvWriter::Bytes(double *bytes) const {
  PetscFunctionBeginUser;
  double b = 0;
  if (fp_) b = (double)std::ftell(fp_);
  PetscCallMPI(MPI_Bcast(&b, 1, MPI_DOUBLE, 0, comm_));
  *bytes = b;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode CsvWriter::Row(const std::vector<double> &values) {
  PetscFunctionBeginUser;
  PetscCheck(values.size() == ncol_, comm_, PETSC_ERR_PLIB, "%s: row of %zu values for %zu columns",
             path_.c_str(), values.size(), ncol_);
  if (fp_) {
    for (size_t k = 0; k < values.size(); ++k) std::fprintf(fp_, k ? ",%.12g" : "%.12g", values[k]);
    std::fputc('\n', fp_);
    std::fflush(fp_);
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode CsvWriter::Close() {
  PetscFunctionBeginUser;
  if (fp_) std::fclose(fp_);
  fp_ = nullptr;
  PetscFunctionReturn(PETSC_SUCCESS);
}

}  // namespace rf
