// Inputs a run must refuse before it reads or writes anything, each with exit
// code 2 and a line naming the file: a device or a folder as the case, a pipe
// as the [initial] file, a --set whose value holds a line break, a file as the
// output folder, and an input that the run would overwrite or clear (the
// particles.csv of the output folder as the next case's [initial] file, which
// --force deleted before).
#include <gtest/gtest.h>

#include "../read_file.hpp"

#include <sys/stat.h>
#include <sys/wait.h>
#include <cstdlib>
#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;
using sinterdem::testing::read_file;

namespace {

// A folder of each test's own: ctest runs the tests of this file at once.
fs::path test_dir() {
    return fs::temp_directory_path() /
           ("sinterdem_input_guard_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
}

struct Outcome {
    int code;
    std::string log;
};

Outcome run(const std::string& args) {
    const std::string log = (test_dir() / "log.txt").string();
    const int rc = std::system(
        (std::string(SINTERDEM_BINARY) + " run " + args + " > " + log + " 2>&1").c_str());
    return {WEXITSTATUS(rc), read_file(log)};
}

std::string base_case() {
    return std::string(SINTERDEM_SOURCE_DIR) + "/tests/bad_inputs/base.toml";
}

}  // namespace

TEST(input_guard, devices_folders_and_pipes_are_not_read) {
    const fs::path dir = test_dir();
    fs::remove_all(dir);
    fs::create_directories(dir);
    Outcome o = run("/dev/zero --out " + (dir / "a").string());
    EXPECT_EQ(o.code, 2) << o.log;
    EXPECT_NE(o.log.find("/dev/zero: the case file is not a regular file"), std::string::npos)
        << o.log;
    o = run(dir.string() + " --out " + (dir / "a").string());
    EXPECT_EQ(o.code, 2) << o.log;
    EXPECT_NE(o.log.find("the case file is a folder"), std::string::npos) << o.log;
    // A pipe as the [initial] file: refused, not waited on.
    const fs::path fifo = dir / "particles.fifo";
    ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
    std::ofstream(dir / "initial.toml") << read_file(base_case()) << "\n[initial]\nfile = \""
                                        << fifo.string() << "\"\nunits = \"mm\"\n";
    o = run((dir / "initial.toml").string() + " --out " + (dir / "b").string());
    EXPECT_EQ(o.code, 2) << o.log;
    EXPECT_NE(o.log.find("particles.fifo: the particle file is not a regular file"),
              std::string::npos)
        << o.log;
    fs::remove_all(dir);
}

TEST(input_guard, a_set_value_with_a_line_break_and_a_file_as_the_output_folder) {
    const fs::path dir = test_dir();
    fs::remove_all(dir);
    fs::create_directories(dir);
    Outcome o = run(base_case() + " --out " + (dir / "a").string() +
                    " --set \"$(printf 'run.duration=\"0.02 s\"\\nrun.seed=3')\"");
    EXPECT_EQ(o.code, 2) << o.log;
    EXPECT_NE(o.log.find("holds a line break"), std::string::npos) << o.log;
    std::ofstream(dir / "a_file") << "not a folder\n";
    o = run(base_case() + " --out " + (dir / "a_file").string());
    EXPECT_EQ(o.code, 2) << o.log;
    EXPECT_NE(o.log.find("the output folder is a file"), std::string::npos) << o.log;
    EXPECT_EQ(read_file(dir / "a_file"), "not a folder\n");
    fs::remove_all(dir);
}

TEST(input_guard, an_input_in_the_output_folder_is_never_overwritten) {
    const fs::path dir = test_dir();
    fs::remove_all(dir);
    fs::create_directories(dir);
    const fs::path first = dir / "first";
    Outcome o = run(base_case() + " --out " + first.string());
    ASSERT_EQ(o.code, 0) << o.log;
    const std::string particles = read_file(first / "particles.csv");
    ASSERT_GT(particles.size(), 100u);
    // The next case starts from the first run's final state, and is run into
    // the same folder: with --force that deleted its own start.
    std::string next = read_file(base_case());
    next = next.substr(0, next.find("[[insertions]]")) + "\n[initial]\nfile = \"" +
           (first / "particles.csv").string() + "\"\nunits = \"m\"\n";
    std::ofstream(dir / "next.toml") << next;
    for (const char* mode : {"--force", "--resume", ""}) {
        o = run((dir / "next.toml").string() + " --out " + first.string() + " " + mode);
        EXPECT_EQ(o.code, 2) << mode << ": " << o.log;
        EXPECT_NE(o.log.find("particles.csv: the [initial] particle file is in the output folder"),
                  std::string::npos)
            << mode << ": " << o.log;
        EXPECT_EQ(read_file(first / "particles.csv"), particles) << mode;
    }
    // Elsewhere it runs.
    o = run((dir / "next.toml").string() + " --out " + (dir / "second").string());
    EXPECT_EQ(o.code, 0) << o.log;
    fs::remove_all(dir);
}

// A mesh in metres where millimetres were meant lies far outside the domain:
// the run says so, with both boxes (and runs: it may be meant).
TEST(input_guard, a_mesh_far_outside_the_domain_is_named) {
    const fs::path dir = test_dir();
    fs::remove_all(dir);
    fs::create_directories(dir);
    std::ofstream(dir / "units.toml")
        << read_file(base_case()) << "\n[[walls]]\nname = \"cube\"\ntype = \"mesh\"\nfile = \""
        << SINTERDEM_SOURCE_DIR << "/tests/bad_inputs/meshes/cube.stl\"\nunits = \"m\"\n"
        << "translate = [0, 0, \"5 m\"]\n";
    const Outcome o = run((dir / "units.toml").string() + " --out " + (dir / "a").string());
    EXPECT_EQ(o.code, 0) << o.log;
    EXPECT_NE(
        o.log.find("cube: warning: the mesh spans (0, 0, 5) to (20, 20, 25) m, wholly outside "
                   "the [domain]"),
        std::string::npos)
        << o.log;
    fs::remove_all(dir);
}

// The exit codes are the documented four: the command line's own errors are
// bad input (2, not the CLI library's 106 or 109), and a message shows control
// bytes from the input as \xNN instead of sending them to the terminal.
TEST(input_guard, command_line_errors_exit_2_and_control_bytes_are_escaped) {
    const fs::path dir = test_dir();
    fs::remove_all(dir);
    fs::create_directories(dir);
    Outcome o = run(base_case() + " --no-such-option");
    EXPECT_EQ(o.code, 2) << o.log;
    o = run(base_case() + " --threads");  // an option this command does not have
    EXPECT_EQ(o.code, 2) << o.log;
    std::string text = read_file(base_case());
    text.replace(text.find("type = \"plane\""), 14, "type = \"pl\\u0007ane\\u001b[31m\"");
    std::ofstream(dir / "bell.toml") << text;
    o = run((dir / "bell.toml").string() + " --out " + (dir / "a").string());
    EXPECT_EQ(o.code, 2) << o.log;
    EXPECT_NE(o.log.find("pl\\x07ane\\x1B[31m"), std::string::npos) << o.log;
    EXPECT_EQ(o.log.find('\a'), std::string::npos);
    EXPECT_EQ(o.log.find('\x1b'), std::string::npos);
    fs::remove_all(dir);
}
