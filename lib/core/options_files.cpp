#include "core/options_files.hpp"

#include <sys/stat.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <cctype>

namespace rf {

int LauncherRank() {
  for (const char *v : {"OMPI_COMM_WORLD_RANK", "PMI_RANK", "PMIX_RANK"})
    if (const char *r = std::getenv(v)) return std::atoi(r);
  return 0;
}

namespace {

bool FirstRank() { return LauncherRank() == 0; }

// A negative number ("-1", "-.5", "-1e3"): a value, not an option's name.
bool IsNumber(const std::string &w) {
  return w.size() > 1 && (w[0] == '-' || w[0] == '+') && (std::isdigit((unsigned char)w[1]) || w[1] == '.');
}

bool IsName(const char *w) { return w[0] == '-' && w[1] != 0 && !IsNumber(w); }

int CheckFile(const std::string &path, const std::string &from, int depth) {
  struct stat st;
  if (stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) {
    if (FirstRank()) std::fprintf(stderr, "retinaflaps: error: the options file '%s' is a directory\n", path.c_str());
    return 1;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    if (FirstRank())
      std::fprintf(stderr, "retinaflaps: error: cannot read the options file '%s'%s (run from the project's top "
                   "directory: case files name others relative to it)\n",
                   path.c_str(), from.empty() ? "" : (" named in " + from).c_str());
    return 1;
  }
  if (depth > 16) {
    if (FirstRank()) std::fprintf(stderr, "retinaflaps: error: options files nest too deeply at '%s'\n", path.c_str());
    return 1;
  }
  // Options files are text: control characters other than tab and line breaks
  // mean a binary or corrupted file.
  {
    std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    for (unsigned char c : all)
      if ((c < 0x20 && c != '\t' && c != '\n' && c != '\r') || c == 0x7f) {
        if (FirstRank())
          std::fprintf(stderr, "retinaflaps: error: the options file '%s' is not a text file (byte 0x%02x)\n",
                       path.c_str(), (unsigned)c);
        return 1;
      }
    in.clear();
    in.seekg(0);
  }
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    const std::string original = line;
    const size_t hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    std::istringstream words(line);
    std::string key, value;
    if (!(words >> key)) continue;  // blank or a comment
    if (key.size() < 2 || key[0] != '-' || IsNumber(key)) {
      if (key == "alias") continue;  // PETSc's "alias -new -old"
      if (FirstRank()) {
        std::string shown = original;
        while (!shown.empty() && (shown.back() == '\r' || shown.back() == ' ')) shown.pop_back();
        if (shown.size() > 60) shown = shown.substr(0, 57) + "...";
        std::fprintf(stderr,
                     "retinaflaps: error: the options file '%s', line %d: '%s' is not an option (a line holds "
                     "-name [value], a comment after #, or nothing)\n",
                     path.c_str(), number, shown.c_str());
      }
      return 1;
    }
    std::string extra;
    if (words >> value && value[0] != '"' && value[0] != '\'' && words >> extra) {
      // PETSc would stop with its traceback ("extra token") and MPI_Abort.
      if (FirstRank())
        std::fprintf(stderr,
                     "retinaflaps: error: the options file '%s', line %d: '%s' after %s %s (a line holds one option "
                     "and at most one value)\n",
                     path.c_str(), number, extra.c_str(), key.c_str(), value.c_str());
      return 1;
    }
    if (key == "-options_file" && !value.empty()) {
      if (CheckFile(value, path, depth + 1)) return 1;
    }
  }
  return 0;
}

}  // namespace

int CheckOptionsFiles(int argc, char **argv) {
  // Every argument is an option's name or the one value after it: a word
  // without its dash (max_steps 5) would be ignored by PETSc.
  for (int k = 1; k < argc; ++k) {
    if (IsName(argv[k])) continue;
    if (k > 1 && IsName(argv[k - 1])) continue;  // its value
    // Two words in a row: the first, taken as the value of a flag before it,
    // is the more likely option without its dash ("-run_timing max_steps 5").
    const char *w = (k > 1 && !IsName(argv[k - 1]) && std::isalpha((unsigned char)argv[k - 1][0])) ? argv[k - 1]
                                                                                                     : argv[k];
    if (FirstRank())
      std::fprintf(stderr,
                   "retinaflaps: error: the argument '%s' on the command line is neither an option (-name) nor the "
                   "value of one%s\n",
                   w, std::isalpha((unsigned char)w[0]) ? Format(" (did you mean -%s?)", w).c_str() : "");
    return 1;
  }
  for (int k = 1; k < argc; ++k) {
    if (std::strcmp(argv[k], "-options_file") == 0) {
      if (k + 1 >= argc) {
        if (FirstRank()) std::fprintf(stderr, "retinaflaps: error: -options_file needs a file name\n");
        return 1;
      }
      if (CheckFile(argv[k + 1], "", 0)) return 1;
    }
  }
  return 0;
}

namespace {
// Every integer option of the application, and PETSc's that the case files
// set. Only the type's range is checked here; each module checks its own.
const char *const kIntegerOptions[] = {
    "-max_steps", "-run_monitor_interval", "-run_warmup_steps", "-io_field_interval", "-io_timeseries_interval",
    "-io_checkpoint_interval", "-io_checkpoint_keep", "-io_checkpoint_test_abort", "-grid_nx", "-grid_ny_uniform",
    "-flap_points", "-constraint_newton_max", "-constraint_pc_interval", "-constraint_startup_levels",
    "-coupling_iterations", "-wall_forcing_iterations", "-run_periodic_cycles", "-run_average_periods",
    "-pressure_ksp_max_it", "-constraint_ksp_max_it", "-constraint_ksp_gmres_restart",
};
}  // namespace

PetscErrorCode CheckIntegerOptions(MPI_Comm comm) {
  PetscFunctionBeginUser;
  const long long lo = -(long long)PETSC_MAX_INT - 1, hi = PETSC_MAX_INT;
  for (const char *name : kIntegerOptions) {
    char value[256];
    PetscBool set = PETSC_FALSE;
    PetscCall(PetscOptionsGetString(nullptr, nullptr, name, value, sizeof value, &set));
    if (!set || !value[0]) continue;  // a missing value is CheckMissingValues' error
    errno = 0;
    char *end = nullptr;
    const long long v = std::strtoll(value, &end, 10);
    if (end && *end == 0) {
      PetscCheck(errno != ERANGE, comm, kErrInput, "%s %s is out of the range of a 64-bit integer", name, value);
      PetscCheck(v <= hi && v >= lo, comm, kErrInput, "%s %s is out of range: an integer option holds at most %lld",
                 name, value, hi);
      continue;
    }
    // Not a plain integer ("1e6", "2.5", "abc"): a whole number in range, or an error.
    const double d = std::strtod(value, &end);
    PetscCheck(end && *end == 0 && std::isfinite(d) && d == std::floor(d), comm, kErrInput,
               "%s %s is not an integer", name, value);
    PetscCheck(d <= (double)hi && d >= (double)lo, comm, kErrInput,
               "%s %s is out of range: an integer option holds at most %lld", name, value, hi);
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

}  // namespace rf
