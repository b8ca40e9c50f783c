// Where a test keeps its files: a folder of its own under the temp folder, named by a prefix, the
// process and the running test. A parameterised test's name ("Name/3") is joined with a dash, so
// the folder is one level deep and goes whole when the test removes it.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <string>

namespace jointd::test {

inline std::filesystem::path test_folder(const std::string& prefix) {
  std::string name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
  std::replace(name.begin(), name.end(), '/', '-');
  return std::filesystem::temp_directory_path() /
         (prefix + "-" + std::to_string(::getpid()) + "-" + name);
}

}  // namespace jointd::test
