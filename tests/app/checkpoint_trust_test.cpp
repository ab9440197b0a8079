// A damaged checkpoint is refused with exit code 2, naming the file and what
// is wrong, and the output folder keeps what the run had written: a byte
// changed anywhere (the checksum), and, with the checksum made to match again,
// a step past the run's end, a time that is not a number, a time step other
// than the case's, a radius that is not a number.
#include <gtest/gtest.h>

#include "../read_file.hpp"

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;
using sinterdem::testing::read_file;

namespace {

const std::string small = std::string(SINTERDEM_SOURCE_DIR) +
                          "/cases/pour/pour.toml --quiet --set insertions[0].count=100 "
                          "--set run.threads=1 --set run.duration=\"0.02 s\" "
                          "--set output.checkpoint_every=\"0.005 s\"";

// The checkpoint's layout (run_command.cpp, World::State): a string is its
// 8-byte length and its bytes.
constexpr std::size_t after_magic = 8 + std::strlen("sinterdem checkpoint 2");
constexpr std::size_t step_at = after_magic + 8;   // after the case's hash
constexpr std::size_t world_at = step_at + 8 + 8;  // the world state's bytes
constexpr std::size_t time_at = world_at + 8 + std::strlen("sinterdem world state 2");
constexpr std::size_t dt_at = time_at + 16;          // after time and steps
constexpr std::size_t particles_at = dt_at + 8 + 1;  // after dt and the forces flag

std::uint64_t fnv1a(const std::string& bytes) {
    std::uint64_t h = 14695981039346656037ULL;
    for (unsigned char ch : bytes) h = (h ^ ch) * 1099511628211ULL;
    return h;
}

template <class T>
T get(const std::string& bytes, std::size_t at) {
    T v;
    std::memcpy(&v, bytes.data() + at, sizeof v);
    return v;
}

template <class T>
void put(std::string& bytes, std::size_t at, T v) {
    std::memcpy(bytes.data() + at, &v, sizeof v);
}

// The checksum made to match the content again.
void reseal(std::string& bytes) {
    put(bytes, bytes.size() - 8, fnv1a(bytes.substr(0, bytes.size() - 8)));
}

}  // namespace

TEST(checkpoint_trust, damaged_checkpoints_are_refused_by_field) {
    const fs::path dir = fs::temp_directory_path() / "sinterdem_checkpoint_trust";
    fs::remove_all(dir);
    const std::string bin = SINTERDEM_BINARY;
    ASSERT_EQ(
        std::system((bin + " run " + small + " --out " + dir.string() + " > /dev/null").c_str()),
        0);
    const std::string good = read_file(dir / "checkpoint.bin");
    const std::string stats = read_file(dir / "stats.csv");
    ASSERT_GT(good.size(), particles_at + 100);
    // The offsets read what they should: the time is that of the steps.
    ASSERT_NEAR(
        get<double>(good, time_at),
        get<double>(good, dt_at) * static_cast<double>(get<std::uint64_t>(good, time_at + 8)),
        1e-9);

    const auto n = get<std::uint64_t>(good, particles_at);  // the positions' count
    ASSERT_EQ(n, 100u);
    const std::size_t radius_at =
        particles_at + 5 * (8 + 24 * n) + 8;  // after x, v, omega, f, torque
    struct Damage {
        const char* what;
        std::string bytes;
        const char* message;
    };
    std::vector<Damage> damages;
    {
        std::string b = good;
        b[b.size() / 2] ^= 0x10;
        damages.push_back({"a byte changed", b, "checksum does not match"});
    }
    // The checkpoint with one field set to `value` and its checksum sealed again.
    auto sealed = [&](std::size_t at, auto value) {
        std::string b = good;
        put(b, at, value);
        reseal(b);
        return b;
    };
    damages.push_back({"a step past the end", sealed(step_at, std::uint64_t{1000000000}),
                       "past the end of this run"});
    damages.push_back({"a time that is not a number", sealed(time_at, std::nan("")), "its time"});
    damages.push_back(
        {"another time step", sealed(dt_at, 10 * get<double>(good, dt_at)), "its time step is"});
    damages.push_back({"a radius that is not a number", sealed(radius_at, std::nan("")),
                       "radius is not a positive number"});
    for (const Damage& d : damages) {
        std::ofstream(dir / "checkpoint.bin", std::ios::binary) << d.bytes;
        const int rc = std::system((bin + " run " + small + " --resume --out " + dir.string() +
                                    " > " + dir.string() + ".log 2>&1")
                                       .c_str());
        const std::string log = read_file(dir.string() + ".log");
        EXPECT_EQ(WEXITSTATUS(rc), 2) << d.what << ": " << log;
        EXPECT_NE(log.find("checkpoint.bin"), std::string::npos) << d.what << ": " << log;
        EXPECT_NE(log.find(d.message), std::string::npos) << d.what << ": " << log;
        EXPECT_EQ(read_file(dir / "stats.csv"), stats) << d.what;
    }
    // The undamaged checkpoint resumes.
    std::ofstream(dir / "checkpoint.bin", std::ios::binary) << good;
    EXPECT_EQ(std::system((bin + " run " + small + " --resume --out " + dir.string() + " > " +
                           dir.string() + ".log 2>&1")
                              .c_str()),
              0)
        << read_file(dir.string() + ".log");
    fs::remove_all(dir);
}
