// `sinew sweep SPEC`: the plan (spec, table, runs still to make), progress on stderr, and the
// one-machine run on worker threads. The Open MPI run (sweep_mpi_main.cpp) uses the same plan,
// runner and table, so its rows are the very text a serial run writes.
#pragma once
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "sweep/sweep_runner.h"
#include "sweep/sweep_spec.h"

namespace sinew::sweep {

struct SweepOptions {
    std::string spec;     // the spec file
    std::string output;   // "" : the spec's
    std::string sto_dir;  // "" : the spec's
    int workers = 0;      // 0: one per core
    bool resume = false;  // keep the table's rows, make only the missing runs
    bool quiet = false;   // no progress lines
};

struct Plan {
    Spec spec;
    std::vector<long> pending;  // runs to make, in order
    long total = 0;
    long done_before = 0;  // rows already in the table (resume)
};

// Reads the spec (command-line overrides applied) and, with resume, the table. Throws
// sinew::Error naming the spec and what is wrong.
Plan make_plan(const SweepOptions &options);

// Runs done, runs/s and time left on stderr: a line at most every `interval` seconds (and the
// last), rewritten in place on a terminal.
class Progress {
  public:
    Progress(long total, long done_before, bool quiet, double interval = 1.0);
    void ran(const std::string &status);  // one more run finished
    void finish();
    long failed() const { return failed_; }

  private:
    void print(bool last);
    long total_, done_, made_ = 0, failed_ = 0;
    bool quiet_, tty_;
    double interval_;
    std::chrono::steady_clock::time_point start_, last_;
};

// The one-machine sweep; returns the exit code (0: every run has its row, 1: an error, told on
// stderr).
int run_local(const SweepOptions &options);

// The number of worker threads by default: the cores of this machine.
int default_workers();

// Peak resident memory of this process in MiB (getrusage).
double peak_memory_mib();

}  // namespace sinew::sweep
