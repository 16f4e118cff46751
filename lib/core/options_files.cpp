#include "core/options_files.hpp"

#include <sys/stat.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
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
