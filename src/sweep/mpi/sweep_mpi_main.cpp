// sinew-sweep-mpi: `sinew sweep` under mpirun (sweep_mpi_launch.h execs this program). Rank 0
// hands out runs one at a time as workers ask (runs differ in length), writes each row as it
// arrives and sorts the table at the end; ranks 1..N-1 make runs. Every rank reads the spec and
// checks every run first, so a bad spec fails before any run on every rank.
#include <mpi.h>
#include <signal.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

#include "sweep/sweep_command.h"
#include "sweep/sweep_mpi_launch.h"
#include "sweep/sweep_runner.h"
#include "sweep/sweep_table.h"

namespace {

using namespace sinew::sweep;

constexpr int kRowTag = 1;   // worker -> rank 0: a row (or "" when first ready)
constexpr int kWorkTag = 2;  // rank 0 -> worker: a run index, or -1: no more

// What rank 0 prints when mpirun ends it (a worker died, or the job was cancelled): written by
// the signal handler, so prepared beforehand. Process-wide by nature, as signals are.
char g_stopped_message[1024];

extern "C" void on_terminate(int) {
    const ssize_t ignored = write(STDERR_FILENO, g_stopped_message, std::strlen(g_stopped_message));
    (void)ignored;
    _exit(1);
}

void prepare_stop_message(const std::string &table) {
    std::snprintf(g_stopped_message, sizeof g_stopped_message,
                  "\nsinew sweep: stopped by mpirun (a rank died or the job was ended); %s keeps "
                  "every finished row: run the same command with --resume to make the rest\n",
                  table.c_str());
    struct sigaction action {};
    action.sa_handler = on_terminate;
    sigaction(SIGTERM, &action, nullptr);
    sigaction(SIGINT, &action, nullptr);
}

void coordinate(const Plan &plan, const SweepOptions &options, int size) {
    TableWriter table(plan.spec.output, table_header(plan.spec), options.resume);
    prepare_stop_message(plan.spec.output);
    if (!options.quiet)
        std::fprintf(stderr, "sweep: %ld runs (%ld to make) on %d MPI worker rank%s -> %s\n",
                     plan.total, static_cast<long>(plan.pending.size()), size - 1,
                     size == 2 ? "" : "s", plan.spec.output.c_str());
    Progress progress(plan.total, plan.done_before, options.quiet);
    std::size_t next = 0;
    int active = size - 1;
    std::vector<char> buffer;
    while (active > 0) {
        MPI_Status status;
        MPI_Probe(MPI_ANY_SOURCE, kRowTag, MPI_COMM_WORLD, &status);
        int length = 0;
        MPI_Get_count(&status, MPI_CHAR, &length);
        buffer.resize(static_cast<std::size_t>(length) + 1);
        MPI_Recv(buffer.data(), length, MPI_CHAR, status.MPI_SOURCE, kRowTag, MPI_COMM_WORLD,
                 MPI_STATUS_IGNORE);
        if (length > 0) {
            const std::string line(buffer.data(), static_cast<std::size_t>(length));
            table.write(line);
            const std::vector<std::string> cells = csv_cells(line.substr(0, line.size() - 1));
            progress.ran(cells.size() >= 2 ? cells[cells.size() - 2] : "");
        }
        long run = -1;
        if (next < plan.pending.size())
            run = plan.pending[next++];
        else
            --active;
        MPI_Send(&run, 1, MPI_LONG, status.MPI_SOURCE, kWorkTag, MPI_COMM_WORLD);
    }
    table.close();
    progress.finish();
    sort_table(plan.spec.output);
    std::error_code ec;
    std::filesystem::remove(plan.spec.output + ".work", ec);  // only when empty
    if (!options.quiet)
        std::fprintf(stderr,
                     "sweep: wrote %s (%ld rows, %ld failed now); rank 0 peak memory %.0f MiB\n",
                     plan.spec.output.c_str(), plan.total, progress.failed(), peak_memory_mib());
}

void work(const Runner &runner) {
    std::string line;  // "" first: ready
    for (;;) {
        MPI_Send(line.data(), static_cast<int>(line.size()), MPI_CHAR, 0, kRowTag, MPI_COMM_WORLD);
        long run = -1;
        MPI_Recv(&run, 1, MPI_LONG, 0, kWorkTag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        if (run < 0) return;
        line = csv_line(runner.run(run));
    }
}

}  // namespace

int main(int argc, char **argv) {
    MPI_Init(&argc, &argv);
    int rank = 0, size = 1;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    int code = 0;
    try {
        SweepOptions options = parse_mpi_arguments(argc, argv);
        if (rank != 0) {
            options.quiet = true;
            options.resume = false;  // the table is rank 0's alone (it may be on another machine)
        }
        if (size == 1) {
            options.workers = 1;
            code = run_local(options);
        } else {
            // Every rank checks the spec; all go on only if all could.
            std::string error;
            Plan plan;
            std::unique_ptr<Runner> runner;
            try {
                plan = make_plan(options);
                runner = std::make_unique<Runner>(plan.spec);  // rank 0: the check alone
            } catch (const std::exception &e) {
                error = e.what();
            }
            int ok = error.empty() ? 1 : 0, all_ok = 0, rank0_ok = ok;
            MPI_Allreduce(&ok, &all_ok, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
            MPI_Bcast(&rank0_ok, 1, MPI_INT, 0, MPI_COMM_WORLD);
            // The same spec fails alike everywhere: rank 0 tells it; a rank that alone failed
            // (a file missing on its machine) tells its own.
            if (!error.empty() && rank == 0)
                std::fprintf(stderr, "sinew sweep: %s\n", error.c_str());
            if (!error.empty() && rank != 0 && rank0_ok)
                std::fprintf(stderr, "sinew sweep (rank %d): %s\n", rank, error.c_str());
            if (!all_ok) {
                code = 1;
            } else if (rank == 0) {
                coordinate(plan, options, size);
            } else {
                work(*runner);
            }
        }
    } catch (const std::exception &e) {
        // Alone, an error ends this process; in a job, every rank (rank 0 may wait on this one).
        if (size == 1) {
            std::fprintf(stderr, "sinew sweep: %s\n", e.what());
        } else {
            std::fprintf(stderr, "sinew sweep (rank %d): %s\n", rank, e.what());
            MPI_Abort(MPI_COMM_WORLD, 1);
        }
        code = 1;
    }
    MPI_Finalize();
    return code;
}
