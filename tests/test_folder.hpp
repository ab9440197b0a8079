#pragma once
// A fresh folder of the running test's own under the system's temporary
// folder. ctest runs the tests as processes side by side (-j 2), so two tests
// that shared one folder raced: one removed or rewrote the other's files.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

namespace sinterdem::testing {

inline std::filesystem::path test_folder(const std::string& prefix) {
    const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
    const std::filesystem::path dir =
        std::filesystem::temp_directory_path() /
        (prefix + "_" + (info ? std::string(info->test_suite_name()) + "." + info->name() : ""));
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    return dir;
}

}  // namespace sinterdem::testing
