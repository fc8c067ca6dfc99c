// Writing files so that a reader never sees a half-written one: the content
// goes to a temporary file beside the target, is flushed, then renamed over it.
// A failure leaves any previous file untouched.
#pragma once

#include <string>
#include <string_view>

namespace shoal {

// Writes `content` to `path` atomically; creates missing parent folders.
// Throws std::runtime_error naming the path on failure.
void WriteFileAtomic(const std::string& path, std::string_view content);

// Reads a whole file; throws std::runtime_error naming the path on failure.
std::string ReadFile(const std::string& path);

}  // namespace shoal
