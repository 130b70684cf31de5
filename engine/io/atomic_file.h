#pragma once
/// @file
/// Writes a file all-or-nothing: the content goes to a new temporary file in the same directory
/// (created with O_EXCL, so no other file is ever truncated), which is renamed over the target
/// only when complete and flushed. A crash or error leaves no half-written target; only the
/// temporary this call created is ever removed. A target that exists but is not a regular file
/// (a device, a directory, a fifo) is refused, never replaced; a symlink to a regular file is
/// written through (the file it points to is replaced, the link stays). Which targets a command
/// may write at all is io::CheckOutputTargets (output_path.h).

#include <string>

namespace shc::io {

/// Writes `content` to `path` atomically. Returns "" on success, else a message naming the path.
std::string WriteFileAtomically(const std::string& path, const std::string& content);

/// Reads a whole file; returns false with a message if it cannot be read.
bool ReadFile(const std::string& path, std::string* content, std::string* error);

}  // namespace shc::io
