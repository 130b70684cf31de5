#include "engine/io/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "engine/io/output_path.h"

namespace shc::io {
namespace {

bool WriteAll(int fd, const std::string& content) {
  std::size_t done = 0;
  while (done < content.size()) {
    const ssize_t n = ::write(fd, content.data() + done, content.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<std::size_t>(n);
  }
  return true;
}

}  // namespace

std::string WriteFileAtomically(const std::string& path, const std::string& content) {
  if (path.empty()) return "the output path is empty";
  std::string irregular = NotARegularFile(path);
  if (!irregular.empty()) return path + ": " + irregular;
  std::error_code ec;
  std::string target = path;
  if (std::filesystem::is_symlink(path, ec) && std::filesystem::exists(path, ec)) {
    target = std::filesystem::canonical(path, ec).string();
    if (ec) return path + ": cannot resolve the symlink: " + ec.message();
  }
  std::vector<char> tmp(target.begin(), target.end());
  const std::string suffix = ".tmp.XXXXXX";
  tmp.insert(tmp.end(), suffix.begin(), suffix.end());
  tmp.push_back('\0');
  const int fd = ::mkostemp(tmp.data(), O_CLOEXEC);
  if (fd < 0) return path + ": cannot create a temporary file beside it: " + std::strerror(errno);
  const std::string tmp_path(tmp.data());
  // The mode of the file replaced, or rw-r--r-- for a new one (mkostemp creates rw-------).
  struct stat old {};
  const mode_t mode = ::stat(target.c_str(), &old) == 0 ? (old.st_mode & 07777) : 0644;
  const bool written = WriteAll(fd, content) && ::fchmod(fd, mode) == 0 && ::fsync(fd) == 0;
  const int write_errno = errno;
  ::close(fd);
  if (!written) {
    ::unlink(tmp_path.c_str());
    return path + ": write failed: " + std::strerror(write_errno);
  }
  irregular = NotARegularFile(target);  // again, just before the rename
  if (!irregular.empty()) {
    ::unlink(tmp_path.c_str());
    return path + ": " + irregular;
  }
  if (::rename(tmp_path.c_str(), target.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    ::unlink(tmp_path.c_str());
    return path + ": cannot rename the temporary file over it: " + why;
  }
  return "";
}

bool ReadFile(const std::string& path, std::string* content, std::string* error) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *error = path + ": cannot open file";
    return false;
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  *content = ss.str();
  return true;
}

}  // namespace shc::io
