#include "core/team.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <exception>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include <sched.h>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

namespace sinterdem {
namespace {

inline void relax() {
#if defined(__x86_64__) || defined(__i386__)
    _mm_pause();
#endif
}

// Waits until done() or `budget` has passed; returns done(). For the first
// `pause_for` it spins on the cpu's pause; then it yields the cpu between
// looks, which costs a system call when nothing else waits for the cpu, and
// hands it over when something does: with more threads than cpus (several
// teams at once, or a team larger than the machine), a thread spinning on
// pause kept the cpu from the thread it waited for (3.5 ms a pass for 3
// threads on 2 cpus). The clock is read every 64 looks.
template <class Done>
bool wait_until(Done done, std::chrono::microseconds pause_for, std::chrono::microseconds budget) {
    const auto start = std::chrono::steady_clock::now();
    const auto yield_from = start + pause_for, until = start + budget;
    bool yielding = false;
    for (;;) {
        for (int k = 0; k < 64; ++k) {
            if (done()) return true;
            if (yielding)
                std::this_thread::yield();
            else
                relax();
        }
        const auto now = std::chrono::steady_clock::now();
        if (now > until) return done();
        yielding = now > yield_from;
    }
}

// How long a waiting thread looks before it sleeps: longer than the serial
// work between two passes of a step (a rebuild of the charging case takes
// about 2 ms), short enough that an idle team gives its cpus back. It spins
// on pause for the first 50 us (a step's serial parts between two passes
// mostly take less), and not at all when the team has more threads than the
// process has cpus.
constexpr std::chrono::microseconds pause_budget{50}, wait_budget{2000};

// The cpus this process may run on.
int usable_cpus() {
    cpu_set_t set;
    if (sched_getaffinity(0, sizeof set, &set) == 0) return std::max(CPU_COUNT(&set), 1);
    return static_cast<int>(std::max(std::thread::hardware_concurrency(), 1u));
}

// The generation word: a count in its high bits, the team's size in its low
// byte, so that a worker reads both at once (a worker outside the last team
// could otherwise read the size of the next).
constexpr std::uint32_t size_bits = 8, size_mask = (1u << size_bits) - 1;

class Team {
  public:
    using Job = TeamJob;

    ~Team() {
        generation_.store(stop, std::memory_order_seq_cst);
        generation_.notify_all();
        for (auto& t : workers_) t.join();
    }

    static Team& get() {
        static Team team;
        return team;
    }

    int set_limit(int limit) {
        return limit_.exchange(std::clamp(limit, 1, static_cast<int>(size_mask)));
    }

    void run(int wanted, const Job& job) {
        const int members = std::min(wanted, limit_.load(std::memory_order_relaxed));
        std::unique_lock<std::mutex> lock(busy_, std::try_to_lock);
        if (members <= 1 || inside_ || !lock.owns_lock()) {
            alone(job);
            return;
        }
        hire(members - 1);
        job_ = &job;
        errors_.assign(static_cast<std::size_t>(members), nullptr);
        pending_.store(members - 1, std::memory_order_relaxed);
        // Everything above is seen by a worker that sees the new generation.
        std::uint32_t count = (generation_.load(std::memory_order_relaxed) >> size_bits) + 1;
        if (count >= (stop >> size_bits)) count = 1;
        generation_.store(count << size_bits | static_cast<std::uint32_t>(members),
                          std::memory_order_seq_cst);
        if (sleepers_.load(std::memory_order_seq_cst) > 0) generation_.notify_all();
        work(0, members);
        auto all_done = [&] { return pending_.load(std::memory_order_acquire) == 0; };
        if (!wait_until(all_done, pause_for(), wait_budget)) {
            caller_sleeps_.store(true, std::memory_order_seq_cst);
            for (int p = pending_.load(std::memory_order_seq_cst); p != 0;
                 p = pending_.load(std::memory_order_seq_cst))
                pending_.wait(p, std::memory_order_seq_cst);
            caller_sleeps_.store(false, std::memory_order_relaxed);
        }
        job_ = nullptr;
        for (auto& e : errors_)
            if (e) std::rethrow_exception(e);
    }

  private:
    static constexpr std::uint32_t stop = UINT32_MAX;

    std::chrono::microseconds pause_for() const {
        return std::chrono::microseconds{pause_us_.load(std::memory_order_relaxed)};
    }

    // The caller alone, as a team of one.
    static void alone(const Job& job) {
        const bool was_inside = inside_;
        inside_ = true;
        try {
            job(0, 1);
        } catch (...) {
            inside_ = was_inside;
            throw;
        }
        inside_ = was_inside;
    }

    void work(int member, int members) {
        inside_ = true;
        try {
            (*job_)(member, members);
        } catch (...) {
            errors_[static_cast<std::size_t>(member)] = std::current_exception();
        }
        inside_ = false;
    }

    void hire(int needed) {
        if (static_cast<int>(workers_.size()) >= needed) return;
        // No spinning on pause once the threads outnumber the cpus.
        const bool crowded = needed + 1 > usable_cpus();
        pause_us_.store(crowded ? 0 : pause_budget.count(), std::memory_order_relaxed);
        while (static_cast<int>(workers_.size()) < needed) {
            const int member = static_cast<int>(workers_.size()) + 1;
            workers_.emplace_back(
                [this, member, seen = generation_.load()] { serve(member, seen); });
        }
    }

    void serve(int member, std::uint32_t seen) {
        for (;;) {
            auto changed = [&] { return generation_.load(std::memory_order_acquire) != seen; };
            if (!wait_until(changed, pause_for(), wait_budget)) {
                sleepers_.fetch_add(1, std::memory_order_seq_cst);
                generation_.wait(seen, std::memory_order_seq_cst);
                sleepers_.fetch_sub(1, std::memory_order_seq_cst);
            }
            seen = generation_.load(std::memory_order_acquire);
            if (seen == stop) return;
            const int members = static_cast<int>(seen & size_mask);
            if (member >= members) continue;  // a smaller team than the workers
            work(member, members);
            if (pending_.fetch_sub(1, std::memory_order_seq_cst) == 1 &&
                caller_sleeps_.load(std::memory_order_seq_cst))
                pending_.notify_one();
        }
    }

    static thread_local bool inside_;  // this thread is running a job
    std::mutex busy_;                  // held by the caller of a running team
    std::vector<std::thread> workers_;
    const Job* job_ = nullptr;
    std::vector<std::exception_ptr> errors_;
    std::atomic<int> limit_{static_cast<int>(size_mask)};
    // How long a waiting thread spins on pause (see pause_budget), set as
    // workers are hired; read by the workers.
    std::atomic<std::chrono::microseconds::rep> pause_us_{pause_budget.count()};
    // Each on a line of its own: the workers poll the first, the caller the second.
    alignas(64) std::atomic<std::uint32_t> generation_{0};
    alignas(64) std::atomic<int> pending_{0};
    alignas(64) std::atomic<int> sleepers_{0};
    std::atomic<bool> caller_sleeps_{false};
};

thread_local bool Team::inside_ = false;

}  // namespace

void run_team(int wanted, const TeamJob& job) {
    Team::get().run(wanted, job);
}

int set_team_limit(int limit) {
    return Team::get().set_limit(limit);
}

}  // namespace sinterdem
