#include "engine/io/writer_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>
#include <utility>

#include "engine/io/utc_time.h"

namespace shc::io {
namespace {

// The locks this process holds, by the lock file's (device, inode): shared by its connections.
std::mutex g_registry_mutex;
std::map<std::pair<dev_t, ino_t>, std::weak_ptr<WriterLock>>& Registry() {
  static auto* registry = new std::map<std::pair<dev_t, ino_t>, std::weak_ptr<WriterLock>>();
  return *registry;
}

std::string HostName() {
  char name[256] = {};
  if (::gethostname(name, sizeof(name) - 1) != 0) return "unknown";
  return name;
}

std::string ReadAll(int fd) {
  std::string out;
  char buffer[4096];
  off_t offset = 0;
  for (;;) {
    const ssize_t n = ::pread(fd, buffer, sizeof(buffer), offset);
    if (n <= 0) break;
    out.append(buffer, static_cast<std::size_t>(n));
    offset += n;
    if (out.size() > 65536) break;  // a lock record is one short line or two
  }
  return out;
}

// The record's fields: key=value, one per line.
std::map<std::string, std::string> ParseRecord(const std::string& text) {
  std::map<std::string, std::string> fields;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    const auto eq = line.find('=');
    if (eq != std::string::npos) fields[line.substr(0, eq)] = line.substr(eq + 1);
  }
  return fields;
}

std::string Describe(const std::map<std::string, std::string>& f) {
  auto get = [&](const char* key) {
    const auto it = f.find(key);
    return it == f.end() ? std::string("?") : it->second;
  };
  return "pid " + get("pid") + " on host " + get("host") + ", started " + get("started");
}

// The holder's record, waiting up to 0.5 s for a holder that has the lock but has not written
// its record yet (it writes it right after taking the lock).
std::string HolderOf(int fd) {
  for (int i = 0; i < 50; ++i) {
    const std::string text = ReadAll(fd);
    if (text.find("pid=") != std::string::npos) return Describe(ParseRecord(text));
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return "a process that has not written its pid";
}

void RemoveIfPresent(const std::string& path, std::vector<std::string>* removed) {
  if (::unlink(path.c_str()) == 0) removed->push_back(path);
}

// A new lock file at `path`, already locked when it appears there, so that its creator is always
// its first holder (and the one that removes it): made unnamed (O_TMPFILE) or, where the file
// system lacks that, under a temporary name, locked, then linked to `path` (link never replaces).
// The descriptor, or -1 with errno set (EEXIST: `path` appeared meanwhile).
int CreateLocked(const std::string& path) {
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  const std::string dir = parent.empty() ? "." : parent.string();
  int fd = ::open(dir.c_str(), O_TMPFILE | O_RDWR | O_CLOEXEC, 0644);
  std::string temp;
  if (fd < 0) {
    static std::atomic<int> counter{0};
    temp = path + ".new-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
    fd = ::open(temp.c_str(), O_RDWR | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd < 0) return -1;
  }
  const std::string source = temp.empty() ? "/proc/self/fd/" + std::to_string(fd) : temp;
  int rc = ::flock(fd, LOCK_EX | LOCK_NB);
  if (rc == 0) rc = ::linkat(AT_FDCWD, source.c_str(), AT_FDCWD, path.c_str(), temp.empty() ? AT_SYMLINK_FOLLOW : 0);
  const int error = errno;
  if (!temp.empty()) ::unlink(temp.c_str());  // ours (O_EXCL); the inode lives on under `path`
  if (rc != 0) {
    ::close(fd);
    errno = error;
    return -1;
  }
  return fd;
}

}  // namespace

std::string WriterLockPath(const std::string& database) { return database + ".lock"; }

WriterLock::WriterLock(std::string database, int fd, bool created_file)
    : database_(std::move(database)), fd_(fd), created_file_(created_file), started_(UtcNow()) {}

WriterLock::~WriterLock() {
  {
    std::lock_guard<std::mutex> guard(g_registry_mutex);
    struct stat st {};
    if (::fstat(fd_, &st) == 0) {
      const auto it = Registry().find({st.st_dev, st.st_ino});
      if (it != Registry().end() && it->second.expired()) Registry().erase(it);
    }
  }
  // Still held here: nobody else can be using the file while it is removed or emptied.
  if (created_file_) {
    ::unlink(WriterLockPath(database_).c_str());
  } else if (::ftruncate(fd_, 0) != 0) {
    // An unemptied record names a process that is gone: the next writer reports it as stale.
  }
  ::close(fd_);
}

Result<std::shared_ptr<WriterLock>> WriterLock::Acquire(const std::string& database) {
  const std::string path = WriterLockPath(database);
  auto fail = [&](const std::string& what) -> Result<std::shared_ptr<WriterLock>> {
    return std::vector<Diagnostic>{Diagnostic{database, 0, 0, "lock", what}};
  };
  for (int attempt = 0; attempt < 100; ++attempt) {
    bool created = false;
    int fd = ::open(path.c_str(), O_RDWR | O_CLOEXEC);
    if (fd < 0 && errno == ENOENT) {
      created = true;
      fd = CreateLocked(path);
      if (fd < 0 && errno == EEXIST) continue;  // another process placed one first
    }
    if (fd < 0) return fail("cannot open the lock file " + path + ": " + std::strerror(errno));
    struct stat st {};
    if (::fstat(fd, &st) != 0) {
      const std::string why = std::strerror(errno);
      ::close(fd);
      return fail("cannot stat the lock file " + path + ": " + why);
    }
    std::lock_guard<std::mutex> guard(g_registry_mutex);
    if (std::shared_ptr<WriterLock> held = Registry()[{st.st_dev, st.st_ino}].lock()) {
      ::close(fd);  // flock is per open file description: closing this one leaves ours held
      return held;
    }
    // A reader's probe (HeldByAnotherProcess) holds a shared lock for microseconds: retry for
    // 10 ms before calling the lock held. A real holder holds it for its whole run.
    int locked = created ? 0 : ::flock(fd, LOCK_EX | LOCK_NB);
    for (int retry = 0; locked != 0 && errno == EWOULDBLOCK && retry < 5; ++retry) {
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
      locked = ::flock(fd, LOCK_EX | LOCK_NB);
    }
    if (locked != 0) {
      const int error = errno;
      const std::string holder = error == EWOULDBLOCK ? HolderOf(fd) : "";
      ::close(fd);
      if (error != EWOULDBLOCK) return fail("cannot lock " + path + ": " + std::strerror(error));
      return fail("is locked by another shc writing it (" + holder + "; lock file " + path +
                  "): one writer per database; wait for that run to end or stop it, then use --resume");
    }
    // The path must still name the file we locked (its creator may have removed it between our
    // open and our flock): otherwise two processes could each hold a lock on a different file.
    struct stat now {};
    if (::stat(path.c_str(), &now) != 0 || now.st_dev != st.st_dev || now.st_ino != st.st_ino) {
      ::close(fd);
      continue;
    }
    std::shared_ptr<WriterLock> lock(new WriterLock(database, fd, created));
    const std::map<std::string, std::string> stale = ParseRecord(ReadAll(fd));
    if (stale.count("pid") != 0) {
      lock->notes_.push_back("took over the stale writer lock of " + Describe(stale) +
                             ": that process ended without releasing it (killed?)");
    }
    const auto creating = stale.find("creating");
    if (creating != stale.end() && creating->second.rfind(database + ".creating-", 0) == 0) {
      std::vector<std::string> removed;
      for (const char* suffix : {"", "-wal", "-shm", "-journal"}) RemoveIfPresent(creating->second + suffix, &removed);
      for (const std::string& f : removed) {
        lock->notes_.push_back("removed " + f + ": the unfinished creation of " + database + " by " +
                               Describe(stale));
      }
    }
    lock->WriteRecord("");
    Registry()[{st.st_dev, st.st_ino}] = lock;
    return lock;
  }
  return fail("cannot take the lock file " + path + ": it is removed and recreated continuously");
}

bool WriterLock::HeldByAnotherProcess(const std::string& database, std::string* holder) {
  const int fd = ::open(WriterLockPath(database).c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  bool held = false;
  if (::flock(fd, LOCK_SH | LOCK_NB) != 0) {
    held = errno == EWOULDBLOCK;
    if (held && holder != nullptr) *holder = HolderOf(fd);
  } else {
    ::flock(fd, LOCK_UN);
  }
  ::close(fd);
  return held;
}

std::string WriterLock::BeginCreate() {
  static std::atomic<int> counter{0};
  const std::string temp = database_ + ".creating-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
  WriteRecord(temp);
  return temp;
}

void WriterLock::EndCreate() { WriteRecord(""); }

void WriterLock::WriteRecord(const std::string& creating) {
  std::string text = "pid=" + std::to_string(::getpid()) + "\nhost=" + HostName() + "\nstarted=" + started_ + "\n";
  if (!creating.empty()) text += "creating=" + creating + "\n";
  // Best effort: the record only names the holder and its temporary; the flock is the lock.
  if (::ftruncate(fd_, 0) == 0 && ::pwrite(fd_, text.data(), text.size(), 0) == static_cast<ssize_t>(text.size())) {
    ::fdatasync(fd_);
  }
}

}  // namespace shc::io
