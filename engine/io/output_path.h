#pragma once
/// @file
/// Outputs never destroy inputs: the one check of every file a command writes (`-o`, `--trace`,
/// `--plot`, `--db`, ...). A target is refused when
/// 1. its path is empty (`--db ""` would otherwise be SQLite's temporary database: every result
///    lost);
/// 2. it exists and is not a regular file (a directory, a device such as /dev/null, a fifo, a
///    socket): shc replaces only regular files;
/// 3. it is the same file as an input of the command or as another target of it, compared by
///    device and inode (a hard link, a symlink or another spelling of an input is caught; two
///    targets that do not exist yet are compared by their normalised absolute paths). The -wal,
///    -shm, -journal and .lock files beside an input count as that input.

#include <string>
#include <vector>

#include "engine/common/result.h"

namespace shc::io {

/// A file a command will write, and the option that names it (for the message).
struct OutputTarget {
  std::string option;  ///< e.g. "--trace"
  std::string path;
};

/// One diagnostic (naming the target's path and option) per target that breaks a rule above.
std::vector<Diagnostic> CheckOutputTargets(const std::vector<OutputTarget>& outputs,
                                           const std::vector<std::string>& inputs);

/// Rule 2 alone: "" if `path` is absent or a regular file (through symlinks), else why not.
std::string NotARegularFile(const std::string& path);

}  // namespace shc::io
