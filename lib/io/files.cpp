#include "io/files.hpp"

#include <fcntl.h>
#include <hdf5.h>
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

std::string SysError(const char *verb, const std::string &path, int e) {
  return Format("%s '%s' failed: %s", verb, path.c_str(), std::strerror(e));
}

// Writes all of text to fd; returns 0 or errno.
int WriteAll(int fd, const std::string &text) {
  size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = write(fd, text.data() + done, text.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    done += (size_t)n;
  }
  return 0;
}

herr_t Walk(unsigned n, const H5E_error2_t *e, void *data) {
  auto *out = static_cast<std::vector<std::string> *>(data);
  (void)n;
  out->push_back(e->desc ? e->desc : "");
  return 0;
}

}  // namespace

PetscErrorCode AgreeOnOutcome(MPI_Comm comm, std::string *err) {
  PetscFunctionBeginUser;
  int size, rank;
  PetscCallMPI(MPI_Comm_size(comm, &size));
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  int first = err->empty() ? size : rank;
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &first, 1, MPI_INT, MPI_MIN, comm));
  if (first == size) {
    err->clear();
    PetscFunctionReturn(PETSC_SUCCESS);
  }
  int len = (int)err->size();
  PetscCallMPI(MPI_Bcast(&len, 1, MPI_INT, first, comm));
  err->resize(len);
  PetscCallMPI(MPI_Bcast(err->data(), len, MPI_CHAR, first, comm));
  PetscFunctionReturn(PETSC_SUCCESS);
}

std::string Hdf5ErrorReason() {
  std::vector<std::string> descs;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, Walk, &descs);
  for (const std::string &d : descs) {  // the system's reason, when a driver recorded it
    const size_t at = d.find("error message = '");
    if (at != std::string::npos) {
      const size_t from = at + std::strlen("error message = '"), to = d.find('\'', from);
      return d.substr(from, to == std::string::npos ? std::string::npos : to - from);
    }
  }
  for (const std::string &d : descs)
    if (!d.empty()) return d;
  return "";
}

void QuietHdf5() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }

bool FileExists(const std::string &path) {
  struct stat st;
  return stat(path.c_str(), &st) == 0;
}

std::string DirectoryOf(const std::string &path) {
  const size_t slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

int SyncDirectory(const std::string &dir) {
  const int fd = open(dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd < 0) return errno;
  int e = 0;
  if (fsync(fd) != 0 && errno != EINVAL) e = errno;  // some file systems cannot sync a directory
  close(fd);
  return e;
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
    if (err.empty()) {  // an existing directory may still refuse files (permissions, a read-only mount)
      const std::string probe = path + "/.write_test";
      const int fd = open(probe.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0664);
      if (fd < 0) {
        err = Format("cannot write into the output directory '%s': %s", path.c_str(), std::strerror(errno));
      } else {
        close(fd);
        unlink(probe.c_str());
      }
    }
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
    const int fd = open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0664);
    if (fd < 0) {
      err = SysError("writing", tmp, errno);
    } else {
      int e = WriteAll(fd, text);
      if (!e && fsync(fd) != 0) e = errno;
      if (close(fd) != 0 && !e) e = errno;
      if (e) {
        err = SysError("writing", tmp, e);
        unlink(tmp.c_str());
      } else if (std::rename(tmp.c_str(), path.c_str()) != 0) {
        err = Format("renaming '%s' to '%s' failed: %s", tmp.c_str(), path.c_str(), std::strerror(errno));
      } else if ((e = SyncDirectory(DirectoryOf(path)))) {
        err = SysError("syncing the directory of", path, e);
      }
    }
  }
  PetscCall(ShareOutcome(comm, &err));
  PetscCheck(err.empty(), comm, PETSC_ERR_FILE_WRITE, "%s", err.c_str());
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode AppendTextFile(MPI_Comm comm, const std::string &path, const std::string &text) {
  PetscFunctionBeginUser;
  std::string err;
  if (Rank(comm) == 0) {
    const int fd = open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0664);
    if (fd < 0) {
      err = SysError("writing", path, errno);
    } else {
      int e = WriteAll(fd, text);
      if (!e && fsync(fd) != 0) e = errno;
      if (close(fd) != 0 && !e) e = errno;
      if (e) err = SysError("writing", path, e);
    }
  }
  PetscCall(ShareOutcome(comm, &err));
  PetscCheck(err.empty(), comm, PETSC_ERR_FILE_WRITE, "%s", err.c_str());
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode RenameFile(MPI_Comm comm, const std::string &from, const std::string &to) {
  PetscFunctionBeginUser;
  std::string err;
  if (Rank(comm) == 0) {
    if (std::rename(from.c_str(), to.c_str()) != 0)
      err = Format("renaming '%s' to '%s' failed: %s", from.c_str(), to.c_str(), std::strerror(errno));
    else if (int e = SyncDirectory(DirectoryOf(to)))
      err = SysError("syncing the directory of", to, e);
  }
  PetscCall(ShareOutcome(comm, &err));
  PetscCheck(err.empty(), comm, PETSC_ERR_FILE_WRITE, "%s", err.c_str());
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode SyncFile(MPI_Comm comm, const std::string &path) {
  PetscFunctionBeginUser;
  std::string err;
  if (Rank(comm) == 0) {
    const int fd = open(path.c_str(), O_RDONLY);
    if (fd < 0) {
      err = SysError("syncing", path, errno);
    } else {
      if (fsync(fd) != 0) err = SysError("syncing", path, errno);
      close(fd);
    }
  }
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
      err = SysError("writing", path, errno);
    } else {
      errno = 0;
      if (std::fprintf(fp_, "%s\n", Join(columns, ",").c_str()) < 0 || std::fflush(fp_) != 0)
        err = SysError("writing", path, errno ? errno : EIO);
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
    struct stat st;
    const double length = stat(path.c_str(), &st) == 0 ? (double)st.st_size : 0;
    const std::string expected = Join(columns, ",");
    if (!opened)
      err = Format("cannot continue '%s' from the checkpoint (%s)", path.c_str(),
                   FileExists(path) ? std::strerror(open_errno) : "the file is missing");
    else if (header != expected)
      err = Format("'%s' has the columns\n  %s\nbut this run writes\n  %s\n(an option that sets them changed since "
                   "the checkpoint): restart with the same options, or start a new run",
                   path.c_str(), header.c_str(), expected.c_str());
    else if (length < bytes)
      err = Format("cannot continue '%s' from the checkpoint: it holds %.0f bytes, the checkpoint recorded %.0f (the "
                   "file was cut or replaced since)",
                   path.c_str(), length, bytes);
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
  std::string err;
  if (fp_) {
    errno = 0;
    if (std::fflush(fp_) != 0 || fsync(fileno(fp_)) != 0) err = SysError("syncing", path_, errno ? errno : EIO);
    b = (double)std::ftell(fp_);
  }
  PetscCall(ShareOutcome(comm_, &err));
  PetscCheck(err.empty(), comm_, PETSC_ERR_FILE_WRITE, "%s", err.c_str());
  PetscCallMPI(MPI_Bcast(&b, 1, MPI_DOUBLE, 0, comm_));
  *bytes = b;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode CsvWriter::Row(const std::vector<double> &values) {
  PetscFunctionBeginUser;
  PetscCheck(values.size() == ncol_, comm_, PETSC_ERR_PLIB, "%s: row of %zu values for %zu columns",
             path_.c_str(), values.size(), ncol_);
  std::string err;
  if (fp_) {
    const long before = std::ftell(fp_);
    bool ok = true;
    errno = 0;
    for (size_t k = 0; k < values.size() && ok; ++k) ok = std::fprintf(fp_, k ? ",%.12g" : "%.12g", values[k]) >= 0;
    ok = ok && std::fputc('\n', fp_) != EOF;
    ok = ok && std::fflush(fp_) == 0;
    if (!ok) {
      err = SysError("writing", path_, errno ? errno : EIO);
      // Cut the partial row off again: the file keeps whole rows only.
      std::clearerr(fp_);
      std::fclose(fp_);
      fp_ = nullptr;
      if (before >= 0 && truncate(path_.c_str(), (off_t)before) != 0) err += " (and cutting its last row off failed)";
    }
  }
  PetscCall(ShareOutcome(comm_, &err));
  PetscCheck(err.empty(), comm_, PETSC_ERR_FILE_WRITE, "%s", err.c_str());
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode CsvWriter::Close() {
  PetscFunctionBeginUser;
  std::string err;
  if (fp_) {
    errno = 0;
    if (std::fflush(fp_) != 0 || fsync(fileno(fp_)) != 0) err = SysError("writing", path_, errno ? errno : EIO);
    if (std::fclose(fp_) != 0 && err.empty()) err = SysError("writing", path_, errno ? errno : EIO);
  }
  fp_ = nullptr;
  if (comm_ != MPI_COMM_NULL) {
    PetscCall(ShareOutcome(comm_, &err));
    PetscCheck(err.empty(), comm_, PETSC_ERR_FILE_WRITE, "%s", err.c_str());
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

}  // namespace rf

namespace rf {

DirectoryLock::~DirectoryLock() {
  if (fd_ >= 0) {
    // A run that ends leaves an empty lock file: a holder recorded in it means one that died.
    if (ftruncate(fd_, 0) != 0) {
    }
    close(fd_);  // releases the lock
  }
}

PetscErrorCode DirectoryLock::Acquire(MPI_Comm comm, const std::string &dir) {
  PetscFunctionBeginUser;
  if (held_) PetscFunctionReturn(PETSC_SUCCESS);
  std::string err, note;
  if (Rank(comm) == 0) {
    const std::string path = dir + "/.lock";
    const int fd = open(path.c_str(), O_RDWR | O_CREAT, 0664);
    if (fd < 0) {
      err = Format("cannot write into the output directory '%s' (its lock file: %s) (option -output_dir)",
                   dir.c_str(), std::strerror(errno));
    } else {
      char buf[512] = {0};
      const ssize_t n = pread(fd, buf, sizeof buf - 1, 0);
      std::string holder = n > 0 ? std::string(buf, (size_t)n) : "";
      while (!holder.empty() && (holder.back() == '\n' || holder.back() == ' ')) holder.pop_back();
      struct flock fl {};
      fl.l_type = F_WRLCK;
      fl.l_whence = SEEK_SET;
      if (fcntl(fd, F_SETLK, &fl) != 0) {
        const int e = errno;
        close(fd);
        if (e == EACCES || e == EAGAIN)
          err = Format("-output_dir %s is in use by another run (%s; lock file %s): wait for it to end, or choose "
                       "another -output_dir",
                       dir.c_str(), holder.empty() ? "holder unknown" : holder.c_str(), path.c_str());
        else
          err = Format("cannot lock the output directory '%s' (%s): %s", dir.c_str(), path.c_str(), std::strerror(e));
      } else {
        if (!holder.empty())
          note = Format("output directory %s: took over the stale lock of a run that is no longer running (%s)\n",
                        dir.c_str(), holder.c_str());
        char host[256] = "?";
        gethostname(host, sizeof host - 1);
        const std::string me = Format("host %s pid %ld\n", host, (long)getpid());
        int e = 0;
        if (ftruncate(fd, 0) != 0 || pwrite(fd, me.data(), me.size(), 0) != (ssize_t)me.size() || fsync(fd) != 0)
          e = errno ? errno : EIO;
        if (e) {
          close(fd);
          err = Format("writing '%s' failed: %s", path.c_str(), std::strerror(e));
        } else {
          fd_ = fd;
        }
      }
    }
  }
  PetscCall(ShareOutcome(comm, &err));
  PetscCheck(err.empty(), comm, kErrInput, "%s", err.c_str());
  if (!note.empty()) PetscCall(PetscPrintf(PETSC_COMM_SELF, "%s", note.c_str()));
  held_ = true;
  PetscFunctionReturn(PETSC_SUCCESS);
}

}  // namespace rf
