#pragma once
/// @file
/// One writer per results database: an exclusive `flock(2)` on the sidecar lock file
/// `<database>.lock`, taken before anything is written and held for the whole run
/// (docs/RELIABILITY.md).
///
/// Why a sidecar file with `flock`, and not SQLite's locking or a lock on the database file:
/// - the lock must exist before the database does: two fresh runs race to create it, and the
///   loser must never touch the winner's file;
/// - the kernel releases a `flock` when its holder dies, by any signal: a stale lock is a lock
///   file whose `flock` is free, taken over at once without guessing from pids;
/// - a separate file never meets SQLite's POSIX (fcntl) byte-range locks on the database file,
///   which closing any other descriptor of that file in the process would drop;
/// - the file holds the holder's pid, host and start time, so a refused writer names it.
/// The lock is per process: the connections of one run (results, designs, traces) share it.
///
/// A lock file is created already locked (built unnamed with O_TMPFILE, locked, then linked to
/// its name, which never replaces), so its creator is always its first holder; the creator
/// removes it, while still holding it, when it releases the lock. A lock file left by a killed
/// process is taken over and emptied when released, never removed (no process removes a file
/// it did not create).
///
/// Creation record: BeginCreate writes `creating=<temporary>` into the lock file before the
/// temporary database exists; EndCreate clears it once the temporary is renamed to the
/// database. A process that takes over a stale lock whose record still names a `creating` file
/// removes that file: it is provably the unfinished creation of the killed holder (its name
/// carries the holder's pid, and only a holder of the lock writes the record).
///
/// Local file systems only (as SQLite's WAL mode itself).

#include <memory>
#include <string>
#include <vector>

#include "engine/common/result.h"

namespace shc::io {

/// `<database>.lock`.
std::string WriterLockPath(const std::string& database);

class WriterLock {
 public:
  /// Takes the writer lock of `database` without waiting (or shares it if this process holds it
  /// already). Fails at once, naming the holder's pid, host and start time, if another process
  /// holds it; and if the lock file cannot be created or opened.
  static Result<std::shared_ptr<WriterLock>> Acquire(const std::string& database);
  /// True if another process holds the writer lock of `database` now (a read-only probe: no
  /// file is created); `holder` gets its description.
  static bool HeldByAnotherProcess(const std::string& database, std::string* holder);

  ~WriterLock();
  WriterLock(const WriterLock&) = delete;
  WriterLock& operator=(const WriterLock&) = delete;

  const std::string& database() const { return database_; }
  /// What the acquisition did that the user should know: a stale lock taken over, an unfinished
  /// creation removed. Empty for an ordinary acquisition.
  const std::vector<std::string>& notes() const { return notes_; }

  /// Records that this process is about to create the database through a temporary file and
  /// returns that file's path (`<database>.creating-<pid>-<n>`, absent now).
  std::string BeginCreate();
  /// Clears the creation record (the temporary was renamed to the database, or removed).
  void EndCreate();

 private:
  WriterLock(std::string database, int fd, bool created_file);
  void WriteRecord(const std::string& creating);

  std::string database_;
  int fd_;
  bool created_file_;
  std::string started_;
  std::vector<std::string> notes_;
};

}  // namespace shc::io
