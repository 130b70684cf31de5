#include "engine/io/output_path.h"

#include <sys/stat.h>

#include <filesystem>
#include <optional>
#include <utility>

namespace shc::io {
namespace {

struct Identity {
  std::optional<std::pair<dev_t, ino_t>> inode;  // if the file exists
  std::string normalised;                        // absolute, lexically normal path
};

Identity IdentityOf(const std::string& path) {
  Identity id;
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0) id.inode = std::make_pair(st.st_dev, st.st_ino);
  std::error_code ec;
  id.normalised = std::filesystem::weakly_canonical(path, ec).string();
  if (ec) id.normalised = std::filesystem::absolute(path, ec).lexically_normal().string();
  return id;
}

bool Same(const Identity& a, const Identity& b) {
  if (a.inode && b.inode) return *a.inode == *b.inode;
  return !a.inode && !b.inode && a.normalised == b.normalised;
}

}  // namespace

std::string NotARegularFile(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return "";
  if (S_ISREG(st.st_mode)) return "";
  const char* kind = S_ISDIR(st.st_mode)    ? "a directory"
                     : S_ISCHR(st.st_mode)  ? "a character device"
                     : S_ISBLK(st.st_mode)  ? "a block device"
                     : S_ISFIFO(st.st_mode) ? "a fifo"
                     : S_ISSOCK(st.st_mode) ? "a socket"
                                            : "not a regular file";
  return std::string("is ") + kind + ", not a regular file: shc writes only regular files";
}

std::vector<Diagnostic> CheckOutputTargets(const std::vector<OutputTarget>& outputs,
                                           const std::vector<std::string>& inputs) {
  std::vector<Diagnostic> out;
  std::vector<std::pair<std::string, Identity>> sources;
  for (const std::string& input : inputs) {
    if (input.empty()) continue;
    for (const char* suffix : {"", "-wal", "-shm", "-journal", ".lock"}) {
      Identity id = IdentityOf(input + suffix);
      if (id.inode || *suffix == '\0') sources.emplace_back(input + suffix, std::move(id));
    }
  }
  std::vector<Identity> earlier;
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    const OutputTarget& t = outputs[i];
    if (t.path.empty()) {
      out.push_back(Diagnostic{"", 0, 0, t.option, "must not be empty: it names the file to write"});
      earlier.push_back(Identity{});
      continue;
    }
    const std::string irregular = NotARegularFile(t.path);
    if (!irregular.empty()) out.push_back(Diagnostic{t.path, 0, 0, t.option, irregular});
    const Identity id = IdentityOf(t.path);
    for (const auto& [name, source] : sources) {
      if (Same(id, source) && source.inode) {
        out.push_back(Diagnostic{t.path, 0, 0, t.option,
                                 "is the same file as the input " + name + ": an output never replaces an input"});
      }
    }
    for (std::size_t j = 0; j < i; ++j) {
      if (!outputs[j].path.empty() && Same(id, earlier[j])) {
        out.push_back(Diagnostic{t.path, 0, 0, t.option,
                                 "is the same file as " + outputs[j].option + " " + outputs[j].path +
                                     ": each output needs its own file"});
      }
    }
    earlier.push_back(id);
  }
  return out;
}

}  // namespace shc::io
