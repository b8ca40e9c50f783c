// The run's output paths, tried when the run starts: a report, telemetry or state directory that
// cannot be written is found before anything moves, not after the run (which would be lost).
#pragma once

#include <filesystem>
#include <optional>
#include <string>

namespace jointd::app {

// Why `file` cannot be opened for writing — "/x/t.csv: No such file or directory (ENOENT)" — or
// nothing. A file that did not exist is created to try and removed again.
std::optional<std::string> unwritable_file(const std::filesystem::path& file);

// The same of a directory, created when missing: it must take new files.
std::optional<std::string> unwritable_directory(const std::filesystem::path& dir);

}  // namespace jointd::app
