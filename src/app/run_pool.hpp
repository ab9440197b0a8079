#pragma once
// Runs `sinterdem run` as child processes, `jobs` at once, each in its own
// folder with its output in run.log. Used by the study commands.
#include <string>
#include <vector>

namespace sinterdem {

struct PoolJob {
    std::string dir;                // output folder (created)
    std::vector<std::string> args;  // after "sinterdem": run <case> --out <dir> ...
    std::string label;              // for the progress line
};

// Returns, per job, whether it exited 0. Prints one line per finished job
// unless quiet.
std::vector<bool> run_pool(const std::vector<PoolJob>& jobs, int at_once, bool quiet);

}  // namespace sinterdem
