#include "sweep/sweep_command.h"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <mutex>
#include <thread>

#include "model/error.h"
#include "sweep/sweep_table.h"

namespace sinew::sweep {

Plan make_plan(const SweepOptions &options) {
    Plan p;
    p.spec = read_spec(options.spec);
    if (!options.output.empty()) p.spec.output = options.output;
    if (!options.sto_dir.empty()) p.spec.sto_dir = options.sto_dir;
    p.total = run_count(p.spec);
    std::set<long> done;
    if (options.resume) done = completed_runs(p.spec.output, table_header(p.spec));
    for (long r : done)
        if (r >= p.total)
            throw Error(p.spec.output + ": run " + std::to_string(r) + " is beyond this spec's " +
                        std::to_string(p.total) + " runs; give another --output");
    p.done_before = static_cast<long>(done.size());
    for (long r = 0; r < p.total; ++r)
        if (!done.count(r)) p.pending.push_back(r);
    return p;
}

Progress::Progress(long total, long done_before, bool quiet, double interval)
    : total_(total),
      done_(done_before),
      quiet_(quiet),
      tty_(isatty(STDERR_FILENO) != 0),
      interval_(interval),
      start_(std::chrono::steady_clock::now()),
      last_(start_) {}

void Progress::ran(const std::string &status) {
    ++done_;
    ++made_;
    if (status == "failed") ++failed_;
    const auto now = std::chrono::steady_clock::now();
    if (std::chrono::duration<double>(now - last_).count() >= interval_) {
        last_ = now;
        print(false);
    }
}

void Progress::finish() {
    print(true);
}

void Progress::print(bool last) {
    if (quiet_) return;
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const double rate = elapsed > 0 ? static_cast<double>(made_) / elapsed : 0;
    const double left = rate > 0 ? static_cast<double>(total_ - done_) / rate : 0;
    std::fprintf(stderr, "%ssweep: %ld/%ld runs, %.2f runs/s, %.0f s left%s%s", tty_ ? "\r" : "",
                 done_, total_, rate, left,
                 failed_ ? (", " + std::to_string(failed_) + " failed").c_str() : "",
                 tty_ && !last ? "" : "\n");
    std::fflush(stderr);
}

int default_workers() {
    const unsigned n = std::thread::hardware_concurrency();
    return n == 0 ? 1 : static_cast<int>(n);
}

double peak_memory_mib() {
    struct rusage u {};
    getrusage(RUSAGE_SELF, &u);
    return static_cast<double>(u.ru_maxrss) / 1024.0;  // Linux: KiB
}

namespace {

// Worker threads take the next pending run until none is left; rows go to the table under a
// lock, in the order they finish.
void run_threads(const Runner &runner, const Plan &plan, int workers, TableWriter &table,
                 Progress &progress) {
    std::atomic<std::size_t> next{0};
    std::mutex lock;
    std::string error;
    auto work = [&] {
        for (std::size_t i = next++; i < plan.pending.size(); i = next++) {
            const std::vector<std::string> cells = runner.run(plan.pending[i]);
            std::lock_guard<std::mutex> hold(lock);
            try {
                table.write(csv_line(cells));
            } catch (const std::exception &e) {
                if (error.empty()) error = e.what();
                next = plan.pending.size();  // stop handing out runs
            }
            progress.ran(cells[cells.size() - 2]);
        }
    };
    std::vector<std::thread> threads;
    for (int k = 1; k < workers; ++k) threads.emplace_back(work);
    work();
    for (auto &t : threads) t.join();
    if (!error.empty()) throw Error(error);
}

}  // namespace

int run_local(const SweepOptions &options) {
    const Plan plan = make_plan(options);
    const Runner runner(plan.spec);  // checks every run before any starts
    TableWriter table(plan.spec.output, table_header(plan.spec), options.resume);
    const int workers =
        std::max(1, std::min<int>(options.workers > 0 ? options.workers : default_workers(),
                                  static_cast<int>(std::max<std::size_t>(plan.pending.size(), 1))));
    if (!options.quiet)
        std::fprintf(stderr, "sweep: %ld runs (%ld to make) on %d worker thread%s -> %s\n",
                     plan.total, static_cast<long>(plan.pending.size()), workers,
                     workers == 1 ? "" : "s", plan.spec.output.c_str());
    Progress progress(plan.total, plan.done_before, options.quiet);
    run_threads(runner, plan, workers, table, progress);
    table.close();
    progress.finish();
    sort_table(plan.spec.output);
    std::error_code ec;
    std::filesystem::remove(plan.spec.output + ".work", ec);  // only when empty
    if (!options.quiet)
        std::fprintf(stderr, "sweep: wrote %s (%ld rows, %ld failed now); peak memory %.0f MiB\n",
                     plan.spec.output.c_str(), plan.total, progress.failed(), peak_memory_mib());
    return 0;
}

}  // namespace sinew::sweep
