// A private single-node Slurm for the farm tests: tests/slurm/start_slurm.sh
// in a fresh /tmp folder (short, for munge's socket path), SLURM_CONF set for
// this process and everything it starts, stop_slurm.sh on destruction.
#pragma once

#include <filesystem>
#include <string>

namespace sunlapse::test {

class LocalSlurm {
  public:
    LocalSlurm();
    ~LocalSlurm();
    LocalSlurm(const LocalSlurm&) = delete;
    LocalSlurm& operator=(const LocalSlurm&) = delete;

    bool running() const { return running_; }
    // Set when Slurm cannot start on this machine at all (not installed, not
    // root): the reason to skip. Empty otherwise.
    const std::string& cannot_start() const { return cannot_start_; }
    // Set when starting failed for another reason: the script's output, with
    // the daemons' log tails. Tests fail on it.
    const std::string& failure() const { return failure_; }
    const std::filesystem::path& dir() const { return dir_; }

  private:
    std::filesystem::path dir_;
    bool running_ = false;
    std::string cannot_start_, failure_;
};

}  // namespace sunlapse::test
