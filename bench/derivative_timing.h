// One derivative evaluation through the C ABI against a bare Simbody realize(Acceleration) of
// the same skeleton (the model built with muscles=off), timed in alternating batches so that a
// slow spell of a shared machine slows both; shared by the bench programs.
#pragma once
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "io/model_reader.h"
#include "io/storage.h"
#include "plant/load_options.h"
#include "plant/plant.h"
#include "sinew/sinew.h"

namespace bench {

struct DerivativeTiming {
    bool ok = false;
    std::string error;
    int num_states = 0, num_inputs = 0;
    double sinew_us = 0, bare_us = 0;  // medians per call
    double ratio = 0;                  // median of the batch pairs' ratios
};

// The process's peak resident memory so far (getrusage's ru_maxrss, kB on Linux), in MiB.
inline double peak_memory_mib() {
    struct rusage usage {};
    getrusage(RUSAGE_SELF, &usage);
    return static_cast<double>(usage.ru_maxrss) / 1024.0;
}

inline double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

// Time per call of f over one batch of `calls` calls, in microseconds.
template <typename F>
double batch_us(F &&f, int calls) {
    const auto start = std::chrono::steady_clock::now();
    for (int i = 0; i < calls; ++i) f(i);
    return std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start)
               .count() /
           calls;
}

// A model through the C ABI and its skeleton (the model built with muscles=off) as a bare
// Simbody system, side by side.
struct Pair {
    sinew_model *m = nullptr;
    sinew_instance *s = nullptr;
    std::vector<double> x, xdot, u;  // u: excitations 0.2
    std::shared_ptr<const sinew::Plant> skeleton;
    SimTK::State st;

    ~Pair() {
        sinew_instance_free(s);
        sinew_model_free(m);
    }
    // `options`: load options for sinew_model_load_ex (nullable). Fills t's sizes, or its error.
    bool open(const std::string &file, const char *options, DerivativeTiming &t) {
        char err[1024];
        if (sinew_model_load_ex(file.c_str(), options, &m, err, sizeof err) != SINEW_OK) {
            t.error = err;
            return false;
        }
        sinew_instance_new(m, &s);
        t.num_states = sinew_num_states(m);
        t.num_inputs = sinew_num_inputs(m);
        x.assign(t.num_states, 0.0);
        xdot.assign(t.num_states, 0.0);
        u.assign(t.num_inputs, 0.2);
        sinew_initial_states(s, 0.0, x.data());
        skeleton = sinew::Plant::build(sinew::read_model_file(file),
                                       sinew::parse_load_options("muscles=off"));
        st = skeleton->default_state();
        skeleton->system().realize(st, SimTK::Stage::Instance);
        return true;
    }
};

// Alternating batches of the two kinds of call; medians into t.
template <typename Ours, typename Bare>
void time_batches(Ours &&sinew_call, Bare &&bare_call, int batches, int calls,
                  DerivativeTiming &t) {
    sinew_call(0);
    bare_call(0);
    std::vector<double> ours, bare, ratio;
    for (int b = 0; b < batches; ++b) {
        ours.push_back(batch_us(sinew_call, calls));
        bare.push_back(batch_us(bare_call, calls));
        ratio.push_back(ours.back() / bare.back());
    }
    t.sinew_us = median(ours);
    t.bare_us = median(bare);
    t.ratio = median(ratio);
    t.ok = true;
}

// At the default pose: muscles at equilibrium; the first state moves a little from call to
// call, so no cache serves a repeat.
inline DerivativeTiming time_derivative(const std::string &file, const char *options,
                                        int batches = 21, int calls = 2000) {
    DerivativeTiming t;
    Pair p;
    if (!p.open(file, options, t)) return t;
    sinew_equilibrate(p.s, 0.0, p.x.data(), p.u.data());
    const double x0 = p.x[0];
    const double q0 = p.st.getQ()[0];
    time_batches(
        [&](int i) {
            p.x[0] = x0 + 1e-9 * (i & 7);
            sinew_derivatives(p.s, 1e-6 * i, p.x.data(), p.u.data(), p.xdot.data());
        },
        [&](int i) {
            p.st.updQ()[0] = q0 + 1e-9 * (i & 7);
            p.st.setTime(1e-6 * i);
            p.skeleton->system().realize(p.st, SimTK::Stage::Acceleration);
        },
        batches, calls, t);
    return t;
}

// At the states of a run (`run`'s rows, columns matched to the model's state names) rather
// than at one pose: each batch goes through every row once, so the figures are medians of
// per-batch means over the whole motion.
inline DerivativeTiming time_derivative_along(const std::string &file, const sinew::Storage &run,
                                              int batches = 21) {
    DerivativeTiming t;
    Pair p;
    if (!p.open(file, nullptr, t)) return t;
    std::vector<int> column(t.num_states);
    for (int i = 0; i < t.num_states; ++i) {
        column[i] = run.column(sinew_state_name(p.m, i));
        if (column[i] < 0) {
            t.error = std::string("the run has no column ") + sinew_state_name(p.m, i);
            return t;
        }
    }
    // The skeleton's states are the model's first ones (coordinates, then speeds).
    std::vector<double> xs(p.skeleton->num_states());
    time_batches(
        [&](int r) {
            for (int i = 0; i < t.num_states; ++i) p.x[i] = run.rows[r][column[i]];
            sinew_derivatives(p.s, run.rows[r][0], p.x.data(), p.u.data(), p.xdot.data());
        },
        [&](int r) {
            for (size_t i = 0; i < xs.size(); ++i) xs[i] = run.rows[r][column[i]];
            p.skeleton->x_to_state(xs.data(), p.st);
            p.st.setTime(run.rows[r][0]);
            p.skeleton->system().realize(p.st, SimTK::Stage::Acceleration);
        },
        batches, static_cast<int>(run.rows.size()), t);
    return t;
}

}  // namespace bench
