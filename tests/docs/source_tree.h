#pragma once
/// @file
/// Reading the source tree for the repository checks of tests/docs: the root is SHC_SOURCE_DIR
/// (a compile definition of every shc test). Paths are returned relative to the root, with '/'.

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace shc::test {

inline std::filesystem::path SourceRoot() { return std::filesystem::path(SHC_SOURCE_DIR); }

/// The whole file, or "" if it cannot be read.
inline std::string ReadSourceFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Regular files under `dir` (relative to the root) whose names end in one of `suffixes`, sorted.
inline std::vector<std::string> SourceFiles(const std::string& dir, const std::vector<std::string>& suffixes) {
  std::vector<std::string> out;
  const std::filesystem::path root = SourceRoot();
  if (!std::filesystem::is_directory(root / dir)) return out;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(root / dir)) {
    if (!entry.is_regular_file()) continue;
    const std::string name = entry.path().filename().string();
    for (const std::string& s : suffixes) {
      if (name.size() >= s.size() && name.compare(name.size() - s.size(), s.size(), s) == 0) {
        out.push_back(std::filesystem::relative(entry.path(), root).generic_string());
        break;
      }
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace shc::test
