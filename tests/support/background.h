#pragma once
// A command run in the background for kill and interrupt tests, and waiting for an observable
// event (a row count in a database, a line on stderr) instead of sleeping a fixed time: a test
// signals the process when the event has happened, and fails when it never does.

#include <signal.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <string>
#include <thread>

#include "tests/support/run_command.h"

namespace shc::test {

class Background {
 public:
  /// Starts `/bin/sh -c "exec COMMAND"` (so pid() is the command's own process) with stdout and
  /// stderr in files under `dir`.
  Background(const std::string& command, const std::string& dir, const std::string& tag)
      : out_(dir + "/" + tag + ".out"), err_(dir + "/" + tag + ".err") {
    const std::string shell = "exec " + command + " >" + out_ + " 2>" + err_ + " </dev/null";
    pid_ = ::fork();
    if (pid_ == 0) {
      ::execl("/bin/sh", "sh", "-c", shell.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
  }
  ~Background() {
    if (pid_ > 0 && !reaped_) {
      ::kill(pid_, SIGKILL);
      Wait();
    }
  }
  Background(const Background&) = delete;
  Background& operator=(const Background&) = delete;

  pid_t pid() const { return pid_; }
  void Signal(int signal) const { ::kill(pid_, signal); }

  /// Sends `signal` and waits for the end: the exit code and the seconds from signal to exit.
  struct Stopped {
    int code;
    double seconds;
  };
  Stopped SignalAndWait(int signal) {
    const auto sent = std::chrono::steady_clock::now();
    Signal(signal);
    const int code = Wait();
    return {code, std::chrono::duration<double>(std::chrono::steady_clock::now() - sent).count()};
  }

  /// Exit code, or 128 + signal when a signal ended it (the shell's convention).
  int Wait() {
    if (reaped_) return code_;
    int status = 0;
    while (::waitpid(pid_, &status, 0) < 0) {
    }
    reaped_ = true;
    code_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    return code_;
  }
  /// Whether the process has ended (reaps it).
  bool Finished() {
    if (reaped_) return true;
    int status = 0;
    if (::waitpid(pid_, &status, WNOHANG) != pid_) return false;
    reaped_ = true;
    code_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    return true;
  }
  std::string Stdout() const { return ReadAll(out_); }
  std::string Stderr() const { return ReadAll(err_); }

 private:
  std::string out_, err_;
  pid_t pid_ = -1;
  bool reaped_ = false;
  int code_ = -1;
};

/// Polls `event` every 2 ms until it holds (true) or `timeout_s` passes (false).
inline bool WaitFor(const std::function<bool()>& event, double timeout_s = 120.0) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (!event()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return true;
}

/// Committed rows of table `flight` in a database another process is writing; −1 while it does not
/// exist yet or cannot be read (being created, locked, no table yet).
inline std::int64_t CommittedFlightRows(const std::string& db) {
  std::error_code ec;
  if (!std::filesystem::exists(db, ec)) return -1;
  sqlite3* handle = nullptr;
  std::int64_t n = -1;
  if (sqlite3_open_v2(db.c_str(), &handle, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK) {
    sqlite3_busy_timeout(handle, 50);
    sqlite3_stmt* stmt = nullptr;
    if (sqlite3_prepare_v2(handle, "SELECT COUNT(*) FROM flight", -1, &stmt, nullptr) == SQLITE_OK &&
        sqlite3_step(stmt) == SQLITE_ROW) {
      n = sqlite3_column_int64(stmt, 0);
    }
    sqlite3_finalize(stmt);
  }
  sqlite3_close(handle);
  return n;
}

}  // namespace shc::test
