// What the forward tool's integrator loops (forward_integrators.cpp) share with run_forward
// (forward_tool.cpp): the run's rows, progress line and failure message, and the integrators
// over the plant. Internal to src/tools.
#pragma once
#include <Simbody.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "io/storage.h"
#include "plant/instance.h"
#include "tools/forward_tool.h"

namespace sinew::forward {

using Clock = std::chrono::steady_clock;

// "a, b, c, ... (7 in all)": the first `most` names.
inline std::string first_names(const std::vector<std::string> &names, size_t most) {
    std::string out;
    for (size_t i = 0; i < names.size() && i < most; ++i) out += (i ? ", " : "") + names[i];
    if (names.size() > most) out += ", ... (" + std::to_string(names.size()) + " in all)";
    return out;
}

// After 2 s of wall time, shows simulated time, rate and time left on a terminal, at most four
// times a second.
class Progress {
  public:
    Progress(bool enabled, double t0, double tf)
        : enabled_(enabled && isatty(fileno(stderr))),
          t0_(t0),
          tf_(tf),
          start_(Clock::now()),
          last_(start_) {}
    void update(double t) {
        if (!enabled_) return;
        auto now = Clock::now();
        const double wall = std::chrono::duration<double>(now - start_).count();
        if (wall < 2.0 || std::chrono::duration<double>(now - last_).count() < 0.25) return;
        last_ = now;
        shown_ = true;
        const double rate = (t - t0_) / wall;  // simulated seconds per wall second
        const double left = rate > 0 ? (tf_ - t) / rate : 0.0;
        std::fprintf(stderr, "\r  t = %.4f of %.4g s (%3.0f%%)  %.3g s/s  %.0f s left   ", t, tf_,
                     100 * (t - t0_) / (tf_ - t0_), rate, left);
        std::fflush(stderr);
    }
    void finish() {
        if (shown_) std::fprintf(stderr, "\n");
    }

  private:
    bool enabled_;
    bool shown_ = false;
    double t0_, tf_;
    Clock::time_point start_, last_;
};

// What the integrator loops share: the plant, the rows written, the reporting schedule.
struct Run {
    const ForwardOptions &options;
    const Plant &plant;
    ForwardResult &result;
    StorageWriter &writer;
    Progress &progress;
    std::vector<double> row;
    int report_index = 0;

    bool fixed_interval() const { return options.report_interval > 0; }
    // Rows go out at every internal step, or with report_interval > 0 at t0 + k * interval
    // (the integrators interpolate there) and at the final time.
    double next_report_time() const {
        const double tf = options.final_time;
        double t = options.initial_time + (report_index + 1) * options.report_interval;
        return t > tf - 1e-12 * (1 + std::fabs(tf)) ? tf : t;
    }
    void record(double t, const double *xs) {
        const int n = plant.num_states();
        row[0] = t;
        for (int i = 0; i < n; ++i) row[i + 1] = xs[i];
        writer.write_row(row.data());
        result.states.rows.push_back(row);
        progress.update(t);
    }
    double last_time() const { return result.states.rows.back()[0]; }
    // A short failure message: where, why, where the rows are, the states to look at, and
    // what to try.
    void fail(double t, const std::string &why, bool step_limit);
    // The failure of a run stopped by options.max_steps.
    void fail_at_step_limit(double t) {
        fail(t,
             "reached maximum_number_of_integrator_steps (" + std::to_string(options.max_steps) +
                 ")",
             true);
    }
};

// The projection tolerance: the option, or a tenth of the accuracy (as Simbody defaults it).
inline double constraint_tolerance_of(const ForwardOptions &options) {
    return options.constraint_tolerance > 0 ? options.constraint_tolerance : options.tolerance / 10;
}

// Integrates with the integrator the options name from x (also loaded in `state`, with the
// controls attached, for Simbody's integrators): CVODE and the own RK-Merson on the evaluation
// pipeline with `controls` (may be null: zero excitations), Simbody's on its realize. Rows go
// out through run.record; a failure sets run.result (ok = false, message).
void integrate(Run &run, Instance &instance, const ExcitationProvider *controls,
               const std::vector<double> &x, SimTK::State &state);

}  // namespace sinew::forward
