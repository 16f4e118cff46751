#include "core/options_files.hpp"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

namespace rf {
namespace {

bool FirstRank() {
  const char *vars[] = {"OMPI_COMM_WORLD_RANK", "PMI_RANK", "PMIX_RANK"};
  for (const char *v : vars) {
    const char *r = std::getenv(v);
    if (r) return std::strcmp(r, "0") == 0;
  }
  return true;
}

int CheckFile(const std::string &path, const std::string &from, int depth) {
  std::ifstream in(path);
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
  std::string line;
  while (std::getline(in, line)) {
    const size_t hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    std::istringstream words(line);
    std::string key, value;
    if (words >> key && key == "-options_file" && words >> value) {
      if (CheckFile(value, path, depth + 1)) return 1;
    }
  }
  return 0;
}

}  // namespace

int CheckOptionsFiles(int argc, char **argv) {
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

}  // namespace rf
