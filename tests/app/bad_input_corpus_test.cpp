// The corpus of bad inputs (tests/bad_inputs/): each case file breaks the valid
// base.toml in one way (malformed or truncated TOML, unknown keys and tables,
// wrong units and dimensions, out-of-range values, bad meshes, bad solids, an
// unwritable output folder, a file-size limit). Its first lines say what the
// run must report:
//   # expect: <text the one-line error must contain>
//   # args: <more arguments>        # out: <output folder>
//   # ulimit_kb: <file-size limit>  # exit: <code, default 2>
//   # checkpoint: <file copied into the output folder as checkpoint.bin first>
// Every run must exit with that code and one line on stderr that names the file
// (the case, the mesh, the particle file, the --set, the folder or the checkpoint), and must leave
// the earlier outputs of its output folder as they were.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include "../read_file.hpp"

namespace fs = std::filesystem;
using sinterdem::testing::read_file;

namespace {

const fs::path corpus = fs::path(SINTERDEM_SOURCE_DIR) / "tests/bad_inputs";

std::map<std::string, std::string> header_of(const fs::path& file) {
    std::map<std::string, std::string> h;
    std::ifstream in(file);
    for (std::string line; std::getline(in, line) && line.starts_with("# ");) {
        const auto colon = line.find(": ");
        if (colon != std::string::npos) h[line.substr(2, colon - 2)] = line.substr(colon + 2);
    }
    return h;
}

struct Outcome {
    int exit_code;
    std::string stderr_text;
};

Outcome run(const fs::path& file, const fs::path& out, const std::string& args,
            const std::string& ulimit_kb) {
    const fs::path err = fs::temp_directory_path() / (file.stem().string() + ".sinterdem_err");
    std::string cmd = std::string(SINTERDEM_BINARY) + " run " + file.string() + " --quiet --out " +
                      out.string() + " " + args + " > /dev/null 2> " + err.string();
    if (!ulimit_kb.empty()) cmd = "ulimit -f " + ulimit_kb + "; " + cmd;
    const int status = std::system(("bash -c '" + cmd + "'").c_str());
    Outcome o{WIFEXITED(status) ? WEXITSTATUS(status) : -1, read_file(err)};
    fs::remove(err);
    return o;
}

}  // namespace

TEST(bad_input_corpus, base_case_is_valid) {
    const fs::path out = fs::temp_directory_path() / "sinterdem_corpus_base";
    fs::remove_all(out);
    const auto r = run(corpus / "base.toml", out, "", "");
    EXPECT_EQ(r.exit_code, 0) << r.stderr_text;
    fs::remove_all(out);
}

TEST(bad_input_corpus, every_bad_input_gives_one_line_naming_the_file_and_loses_nothing) {
    const fs::path root = fs::temp_directory_path() / "sinterdem_corpus";
    fs::remove_all(root);
    int tried = 0;
    for (const auto& entry : fs::directory_iterator(corpus / "cases")) {
        const fs::path file = entry.path();
        if (file.extension() != ".toml") continue;
        ++tried;
        const std::string name = file.stem().string();
        auto h = header_of(file);
        ASSERT_TRUE(h.count("expect")) << file << ": no '# expect:' line";
        const bool limited = h.count("ulimit_kb") > 0;
        fs::path out = root / name;
        fs::create_directories(out);
        // Earlier outputs that must survive (a size-limited run needs an empty folder).
        const std::string earlier = "time_s,particles\n0,1\n";
        if (!limited) {
            std::ofstream(out / "stats.csv") << earlier;
            std::ofstream(out / "probe_h.csv") << earlier;
        }
        if (h.count("out")) out = h["out"];
        if (h.count("checkpoint"))
            fs::copy_file(file.parent_path() / h["checkpoint"], out / "checkpoint.bin");
        const auto r = run(file, out, h["args"], h["ulimit_kb"]);
        const int expected = h.count("exit") ? std::stoi(h["exit"]) : 2;
        const std::string& msg = r.stderr_text;
        EXPECT_EQ(r.exit_code, expected) << name << ": " << msg;
        EXPECT_TRUE(msg.starts_with("sinterdem: ")) << name << ": " << msg;
        EXPECT_EQ(std::count(msg.begin(), msg.end(), '\n'), 1) << name << ": " << msg;
        EXPECT_NE(msg.find(h["expect"]), std::string::npos) << name << ": " << msg;
        const bool names_file =
            msg.find(file.filename().string()) != std::string::npos ||
            msg.find(".stl") != std::string::npos || msg.find(".csv:") != std::string::npos ||
            msg.find((corpus / "meshes").string()) != std::string::npos ||
            msg.find("--set") != std::string::npos || msg.find(out.string()) != std::string::npos;
        EXPECT_TRUE(names_file) << name << ": " << msg;
        if (!limited && !h.count("out")) {
            EXPECT_EQ(read_file(out / "stats.csv"), earlier) << name;
            EXPECT_EQ(read_file(out / "probe_h.csv"), earlier) << name;
        }
        if (limited) {
            // Files are replaced atomically: what is there is whole.
            const std::string stats = read_file(out / "stats.csv");
            EXPECT_TRUE(stats.empty() || stats.back() == '\n') << name;
        }
    }
    EXPECT_GE(tried, 40);
    std::printf("%d bad inputs tried\n", tried);
    fs::remove_all(root);
}
