#pragma once
// The progress line of long runs: simulated time, particles, steps per second and
// the time left. Written to stderr only when it is a terminal and not --quiet.
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>

#include <unistd.h>

namespace sinterdem {

class Progress {
  public:
    Progress(double duration, bool quiet)
        : duration_(duration),
          enabled_(!quiet && isatty(fileno(stderr))),
          start_(std::chrono::steady_clock::now()),
          last_(start_) {}

    void update(double time, std::size_t particles, std::uint64_t steps) {
        if (!enabled_) return;
        const auto now = std::chrono::steady_clock::now();
        if (now - last_ < std::chrono::milliseconds(500)) return;
        last_ = now;
        const double elapsed = std::chrono::duration<double>(now - start_).count();
        const double left = time > 0 ? elapsed * (duration_ - time) / time : 0;
        std::fprintf(stderr,
                     "\r  t = %.4f / %.4f s   %zu particles   %.0f steps/s   %.0f s left   ", time,
                     duration_, particles, static_cast<double>(steps) / elapsed, left);
        std::fflush(stderr);
    }
    // A line that must be seen (a warning): on stderr whatever the terminal,
    // over the progress line.
    void note(const std::string& line) {
        if (enabled_) std::fprintf(stderr, "\r%100s\r", "");
        std::fprintf(stderr, "%s\n", line.c_str());
        std::fflush(stderr);
    }
    void done() {
        if (enabled_) std::fprintf(stderr, "\r%100s\r", "");
    }

  private:
    double duration_;
    bool enabled_;
    std::chrono::steady_clock::time_point start_, last_;
};

}  // namespace sinterdem
