#pragma once
// The subcommands of `sinterdem`, each in its own file.
#include <string>
#include <vector>

namespace sinterdem {

struct RunOptions {
    std::string case_file;
    std::string out;  // overrides output.folder when not empty
    std::vector<std::string> overrides;
    bool force = false;
    bool quiet = false;
    bool resume = false;
};

struct StudyOptions {
    std::string study_file;
    bool force = false;  // run every variant again
};

int run_command(const RunOptions& options);
int study_command(const StudyOptions& options);
int effects_command();

}  // namespace sinterdem
