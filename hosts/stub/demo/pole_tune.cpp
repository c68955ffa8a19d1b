// `sinew tune pole`: the nonlinear stage of the pole controller's design (docs/closed_loop.md,
// "Tuning"). From a centre (the linear design's gains), seeded random samples log-spread
// around it are each run on the tuning seeds (1 s and long runs); the best by the targets'
// order is reported on the validation seeds, which no choice used.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <random>
#include <thread>

#include "bundled_files.h"
#include "host_error.h"
#include "pole_cli.h"
#include "pole_stats.h"

namespace {

using namespace sinew::stub;
using sinew::cli::Kind;
using sinew::cli::Option;

constexpr double kHandLimit = 0.15;  // m: the arm's reach target for the long runs

struct Candidate {
    PoleDemoOptions options;
    PoleSeedStatistics one_s, long_runs;
    bool meets_long = false;  // every long run balanced, the hand inside kHandLimit
    double cost = 0;          // median + 0.5 x 95th percentile of the 1 s angles (deg)
};

const sinew::cli::Command &tune_command() {
    static const sinew::cli::Command c = [] {
        sinew::cli::Command cmd;
        cmd.name = "tune";
        cmd.synopsis = "pole";
        cmd.summary =
            "the pole controller's nonlinear tuning: seeded samples around the linear design, "
            "scored on the tuning seeds, the best reported on the validation seeds "
            "(docs/closed_loop.md)";
        cmd.min_positional = cmd.max_positional = 1;
        auto opt = [](const char *name, Kind kind, const char *ph, const char *help,
                      const char *def, double min = -HUGE_VAL, double max = HUGE_VAL) {
            Option o;
            o.name = name, o.kind = kind, o.placeholder = ph, o.help = help;
            o.default_text = def, o.min = min, o.max = max;
            return o;
        };
        cmd.options = {
            opt("samples", Kind::Integer, "N", "samples besides the centre", "4", 0, 10000),
            opt("spread", Kind::Number, "S",
                "log10 spread of a sample's parameters around the centre", "0.05", 0, 2),
            opt("sampling-seed", Kind::Integer, "N", "seed of the samples", "2012", 0),
            opt("tuning-seeds", Kind::Text, "A-B", "push seeds that score the samples", "1-50"),
            opt("validation-seeds", Kind::Text, "A-B", "push seeds the best is reported on",
                "51-250"),
            opt("long-duration", Kind::Number, "T", "the long runs' length in s", "10", 1),
        };
        for (const Option &o : pole_run_options()) cmd.options.push_back(o);
        return cmd;
    }();
    return c;
}

// The parameters a sample varies. PID: the 12 gains of the cascade and the reach PD. LQR: the
// wall (its 16 state gains are the linear design's, bench/design_pole_lqr.py).
std::vector<double *> tuned_parameters(PoleDemoOptions &o) {
    if (o.controller == PoleController::Lqr)
        return {&o.lqr.wall_d, &o.lqr.wall_kp, &o.lqr.wall_kd, &o.lqr.wall_n};
    PoleGains &g = o.gains;
    return {&g.kp,      &g.ki,     &g.kd,      &g.n,        &g.hand_kp,  &g.hand_ki,
            &g.hand_kd, &g.hand_n, &g.reach_d, &g.reach_kp, &g.reach_kd, &g.reach_n};
}

Candidate evaluate(const PoleDemoOptions &o, const PoleSetup &setup, const SeedRange &seeds,
                   double long_duration, int jobs) {
    Candidate c;
    c.options = o;
    PoleDemoOptions run = o;
    run.duration = 1.0;
    c.one_s = pole_seed_statistics(run_pole_seeds(run, setup, seeds, jobs));
    run.duration = long_duration;
    c.long_runs = pole_seed_statistics(run_pole_seeds(run, setup, seeds, jobs));
    c.meets_long = c.long_runs.fell == 0 && c.long_runs.max_hand_excursion < kHandLimit;
    c.cost = c.one_s.median_angle_deg + 0.5 * c.one_s.p95_angle_deg;
    return c;
}

// Meeting the long runs' target comes first, then the 1 s cost; without it, the hand.
bool better(const Candidate &a, const Candidate &b) {
    if (a.meets_long != b.meets_long) return a.meets_long;
    if (!a.meets_long && a.long_runs.fell != b.long_runs.fell)
        return a.long_runs.fell < b.long_runs.fell;
    if (!a.meets_long) return a.long_runs.max_hand_excursion < b.long_runs.max_hand_excursion;
    return a.cost < b.cost;
}

void print_candidate(const char *label, const Candidate &c, const std::string &seeds,
                     double long_duration) {
    std::printf(
        "%s: seeds %s, 1 s: median %.4f deg, 95th percentile %.4f deg, worst %.4f deg, fell "
        "%d; %g s: hand %.4f m, worst angle %.3f deg, fell %d of %zu\n  %s\n",
        label, seeds.c_str(), c.one_s.median_angle_deg, c.one_s.p95_angle_deg,
        c.one_s.worst_angle_deg, c.one_s.fell, long_duration, c.long_runs.max_hand_excursion,
        c.long_runs.worst_angle_deg, c.long_runs.fell, c.long_runs.runs,
        gains_text(c.options).c_str());
    std::fflush(stdout);
}

int tune(const sinew::cli::Args &a) {
    if (a.positional[0] != "pole")
        throw sinew::cli::UsageError("the only tuning is 'pole', got '" + a.positional[0] + "'");
    PoleDemoOptions o;
    o.lqr = pole_lqr_linear_design();  // the centre, unless --lqr-gains or --wall say otherwise
    std::string model = bundled_file("models/arm26_pole.osim");
    apply_pole_run_options(a, o, model);
    if (o.controller == PoleController::Off)
        throw sinew::cli::UsageError("--controller: tune takes pid or lqr");
    SeedRange tuning, validation;
    try {
        tuning = parse_seed_range(a.text("tuning-seeds") ? *a.text("tuning-seeds") : "1-50");
        validation =
            parse_seed_range(a.text("validation-seeds") ? *a.text("validation-seeds") : "51-250");
    } catch (const HostError &e) {
        throw sinew::cli::UsageError(e.what());
    }
    if (tuning.first <= validation.last && validation.first <= tuning.last)
        throw sinew::cli::UsageError("the tuning and validation seeds overlap");
    const int samples = a.integer("samples", 4);
    const double spread = a.number("spread", 0.05), long_duration = a.number("long-duration", 10);
    const unsigned hw = std::thread::hardware_concurrency();
    const int jobs = a.integer("jobs", hw == 0 ? 1 : static_cast<int>(std::min(hw, 8u)));
    PoleSetup setup;
    prepare_pole_setup(setup, resolve_pole_model(model), "", o.baseline_floor);

    std::mt19937_64 rng(static_cast<std::uint64_t>(a.integer("sampling-seed", 2012)));
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    const std::string tuning_text = seed_range_text(tuning);
    Candidate best = evaluate(o, setup, tuning, long_duration, jobs);
    print_candidate("centre", best, tuning_text, long_duration);
    for (int s = 1; s <= samples; ++s) {
        PoleDemoOptions sample = o;
        for (double *p : tuned_parameters(sample)) *p *= std::pow(10.0, spread * unit(rng));
        const Candidate c = evaluate(sample, setup, tuning, long_duration, jobs);
        print_candidate(("sample " + std::to_string(s)).c_str(), c, tuning_text, long_duration);
        if (better(c, best)) best = c;
    }
    print_candidate("best", best, tuning_text, long_duration);
    const Candidate check = evaluate(best.options, setup, validation, long_duration, jobs);
    print_candidate("validation", check, seed_range_text(validation), long_duration);
    std::printf(
        "chosen on seeds %s only; targets (validation): 1 s median < 1.19 deg %s, 95th "
        "percentile < 2 deg %s, none fallen %s; %g s all balanced, hand < %.2f m %s\n",
        tuning_text.c_str(), check.one_s.median_angle_deg < 1.19 ? "met" : "NOT met",
        check.one_s.p95_angle_deg < 2 ? "met" : "NOT met",
        check.one_s.fell == 0 ? "met" : "NOT met", long_duration, kHandLimit,
        check.meets_long ? "met" : "NOT met");
    return 0;
}

}  // namespace

// `sinew tune pole [options]`: argv[0] is "tune". Returns the exit code (0 ok, 1 failed, 2
// usage error).
extern "C" int sinew_stub_tune_main(int argc, char **argv) {
    const sinew::cli::Command &command = tune_command();
    try {
        const sinew::cli::Args args = sinew::cli::parse(command, argc, argv, 1);
        if (args.help) {
            std::cout << sinew::cli::usage(command);
            return 0;
        }
        return tune(args);
    } catch (const sinew::cli::UsageError &e) {
        std::cerr << "sinew tune: " << e.what() << "\n" << sinew::cli::usage(command);
        return 2;
    } catch (const std::exception &e) {
        std::cerr << "sinew tune: " << e.what() << "\n";
        return 1;
    }
}
