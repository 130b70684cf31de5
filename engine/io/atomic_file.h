#pragma once
/// @file
/// Writes a file all-or-nothing: the content goes to a temporary file in the same directory,
/// which is renamed over the target only when complete. A crash or error leaves no half-written
/// target.

#include <string>

namespace shc::io {

/// Writes `content` to `path` atomically. Returns "" on success, else a message naming the path.
std::string WriteFileAtomically(const std::string& path, const std::string& content);

/// Reads a whole file; returns false with a message if it cannot be read.
bool ReadFile(const std::string& path, std::string* content, std::string* error);

}  // namespace shc::io
