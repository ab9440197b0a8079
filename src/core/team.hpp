#pragma once
// A team of threads kept for the whole process, for the parallel passes of a
// step (core/thread_ranges.hpp). An OpenMP parallel region of two threads cost 2.7
// to 3.2 us on this project's 2-core virtual machine, even with its worker
// spinning; a step of a flowing case runs two or three of them. Here a pass
// is one store that the waiting threads see and one count that the caller
// waits on: 1.5 to 2.2 us (build/src/team_cost; tools/results/settled_bed.md).
#include <memory>
#include <type_traits>

namespace sinterdem {

// A job for a team: a call (member, members), borrowed for the team's run.
class TeamJob {
  public:
    template <class Fn>
    explicit TeamJob(Fn& fn)
        : fn_(const_cast<void*>(static_cast<const void*>(std::addressof(fn)))),
          call_([](void* f, int member, int members) { (*static_cast<Fn*>(f))(member, members); }) {
    }
    void operator()(int member, int members) const { call_(fn_, member, members); }

  private:
    void* fn_;
    void (*call_)(void*, int, int);
};

// Runs job(member, members) on `members` threads at once, member 0 on the
// calling thread, and returns when every one has returned. members is at most
// `wanted`, the team limit and 255; it is 1 (job(0, 1) on the caller) when
// wanted is 1 or less, when called from inside a job, and while another thread
// runs a team. An exception thrown by a job is rethrown here, after all have
// returned (the first by member).
void run_team(int wanted, const TeamJob& job);

template <class Fn>
requires(!std::is_same_v<std::remove_cvref_t<Fn>, TeamJob>) void run_team(int wanted, Fn&& fn) {
    run_team(wanted, TeamJob(fn));
}

// The largest team that run_team gives from now on (at least 1); returns the
// limit it replaces. Unlimited (255) at the start.
int set_team_limit(int limit);

}  // namespace sinterdem
