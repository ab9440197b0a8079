#pragma once
// The shares of the contact stage's work among its threads, adapted to the
// times the threads measure.
//
// The stage splits the particles into one contiguous range per thread by a
// model of their work (listed pairs and wall candidates). Two things make equal
// model work take unequal time: the model is an estimate (a wall contact costs
// more than a pair), and the cores need not run at one speed (on this
// project's 2-core virtual machine one core ran the settled bed 16% slower
// than the other, by `taskset`). The team waits for its slowest thread, so
// every few steps the shares move toward each thread's measured speed, work
// units per second. Any split gives the same bits (see World::contacts()), so
// this changes only the time.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

namespace sinterdem {

class ThreadBalance {
  public:
    // Steps between two looks at the measured times.
    static constexpr int interval = 20;
    // A share moves this fraction of the way to the measured one at each look
    // (damped: a thread's speed also changes with the range it is given).
    static constexpr double gain = 0.5;
    // Ranges are redrawn only when some share moved by more than this.
    static constexpr double tolerance = 0.005;

    // Equal shares for nt threads (again when the team size changes).
    void reset(int nt) {
        share_.assign(static_cast<std::size_t>(nt), 1.0 / nt);
        clear_measures();
    }
    int threads() const { return static_cast<int>(share_.size()); }
    // The sum of the shares of the threads before t: thread t's range starts there.
    double share_before(int t) const {
        double s = 0;
        for (int u = 0; u < t; ++u) s += share_[static_cast<std::size_t>(u)];
        return s;
    }
    // Fixed shares (normalised); `adapt` false keeps them. Each must be a
    // positive number: a zero or negative share would give a thread no range
    // or an inverted one.
    void set(const std::vector<double>& shares, bool adapt) {
        double total = 0;
        for (double s : shares) {
            if (!(s > 0) || !std::isfinite(s))
                throw std::invalid_argument("contact_shares: each share must be positive, got " +
                                            std::to_string(s));
            total += s;
        }
        reset(static_cast<int>(shares.size()));
        for (std::size_t t = 0; t < shares.size(); ++t) share_[t] = shares[t] / total;
        adapt_ = adapt;
    }
    // Thread t took `seconds` for `work` model units in this step.
    void record(int t, double work, double seconds) {
        work_[static_cast<std::size_t>(t)] += work;
        seconds_[static_cast<std::size_t>(t)] += seconds;
    }
    // Once per step, after the stage: true when the shares moved enough that
    // the ranges should be redrawn.
    bool update() {
        if (!adapt_ || ++steps_ < interval) return false;
        std::vector<double> speed(share_.size(), 0.0);
        double total = 0;
        for (std::size_t t = 0; t < share_.size(); ++t) {
            if (work_[t] <= 0 || seconds_[t] <= 0) {  // nothing measured: keep the shares
                clear_measures();
                return false;
            }
            speed[t] = work_[t] / seconds_[t];
            total += speed[t];
        }
        double moved = 0;
        for (std::size_t t = 0; t < share_.size(); ++t) {
            const double next = share_[t] + gain * (speed[t] / total - share_[t]);
            moved = std::max(moved, std::abs(next - share_[t]));
            share_[t] = next;
        }
        clear_measures();
        return moved > tolerance;
    }

  private:
    void clear_measures() {
        work_.assign(share_.size(), 0.0);
        seconds_.assign(share_.size(), 0.0);
        steps_ = 0;
    }
    std::vector<double> share_, work_, seconds_;
    int steps_ = 0;
    bool adapt_ = true;
};

}  // namespace sinterdem
