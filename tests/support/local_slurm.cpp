#include "local_slurm.h"

#include <cstdlib>

#include "test_support.h"

namespace sunlapse::test {

namespace fs = std::filesystem;

namespace {
// start_slurm.sh's exit status for "no Slurm here" (missing binaries, not root).
constexpr int kCannotStart = 3;
}  // namespace

LocalSlurm::LocalSlurm() {
    char pattern[] = "/tmp/sunlapse-slurm-XXXXXX";
    if (!::mkdtemp(pattern)) {
        failure_ = "cannot create a folder for Slurm under /tmp";
        return;
    }
    dir_ = pattern;
    const RunResult start =
        run_command("bash '" + (source_root() / "tests/slurm/start_slurm.sh").string() + "' '" +
                    dir_.string() + "'");
    if (start.exit_code == 0) {
        ::setenv("SLURM_CONF", (dir_ / "slurm.conf").c_str(), 1);
        running_ = true;
    } else if (start.exit_code == kCannotStart) {
        cannot_start_ = start.output;
    } else {
        failure_ = start.output;
    }
}

LocalSlurm::~LocalSlurm() {
    if (dir_.empty()) return;
    run_command("bash '" + (source_root() / "tests/slurm/stop_slurm.sh").string() + "' '" +
                dir_.string() + "'");
    ::unsetenv("SLURM_CONF");
    std::error_code ec;
    fs::remove_all(dir_, ec);
}

}  // namespace sunlapse::test
