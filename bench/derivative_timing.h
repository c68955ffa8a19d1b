// One derivative evaluation through the C ABI against a bare Simbody realize(Acceleration) of
// the same skeleton (the model built with muscles=off), timed in alternating batches so that a
// slow spell of a shared machine slows both; shared by the bench programs.
#pragma once
#include <algorithm>
#include <chrono>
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

// `options`: load options for sinew_model_load_ex (nullable). Excitations 0.2, muscles at
// equilibrium; the first state moves a little from call to call, so no cache serves a repeat.
inline DerivativeTiming time_derivative(const std::string &file, const char *options,
                                        int batches = 21, int calls = 2000) {
    DerivativeTiming t;
    char err[1024];
    sinew_model *m = nullptr;
    if (sinew_model_load_ex(file.c_str(), options, &m, err, sizeof err) != SINEW_OK) {
        t.error = err;
        return t;
    }
    sinew_instance *s = nullptr;
    sinew_instance_new(m, &s);
    t.num_states = sinew_num_states(m);
    t.num_inputs = sinew_num_inputs(m);
    std::vector<double> x(t.num_states), xdot(t.num_states), u(t.num_inputs, 0.2);
    sinew_initial_states(s, 0.0, x.data());
    sinew_equilibrate(s, 0.0, x.data(), u.data());
    const double x0 = x[0];
    auto sinew_call = [&](int i) {
        x[0] = x0 + 1e-9 * (i & 7);
        sinew_derivatives(s, 1e-6 * i, x.data(), u.data(), xdot.data());
    };
    auto skeleton =
        sinew::Plant::build(sinew::read_model_file(file), sinew::parse_load_options("muscles=off"));
    SimTK::State st = skeleton->default_state();
    skeleton->system().realize(st, SimTK::Stage::Instance);
    const double q0 = st.getQ()[0];
    auto bare_call = [&](int i) {
        st.updQ()[0] = q0 + 1e-9 * (i & 7);
        st.setTime(1e-6 * i);
        skeleton->system().realize(st, SimTK::Stage::Acceleration);
    };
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
    sinew_instance_free(s);
    sinew_model_free(m);
    return t;
}

// The same two kinds of call at the states of a run (`run`'s rows, columns matched to the
// model's state names; excitations 0.2) rather than at one pose: each batch goes through
// every row once, so the figures are medians of per-batch means over the whole motion.
inline DerivativeTiming time_derivative_along(const std::string &file, const sinew::Storage &run,
                                              int batches = 21) {
    DerivativeTiming t;
    char err[1024];
    sinew_model *m = nullptr;
    if (sinew_model_load_ex(file.c_str(), nullptr, &m, err, sizeof err) != SINEW_OK) {
        t.error = err;
        return t;
    }
    sinew_instance *s = nullptr;
    sinew_instance_new(m, &s);
    t.num_states = sinew_num_states(m);
    t.num_inputs = sinew_num_inputs(m);
    std::vector<double> x(t.num_states), xdot(t.num_states), u(t.num_inputs, 0.2);
    sinew_initial_states(s, 0.0, x.data());
    std::vector<int> column(t.num_states);
    for (int i = 0; i < t.num_states; ++i) {
        column[i] = run.column(sinew_state_name(m, i));
        if (column[i] < 0) {
            t.error = std::string("the run has no column ") + sinew_state_name(m, i);
            return t;
        }
    }
    auto skeleton =
        sinew::Plant::build(sinew::read_model_file(file), sinew::parse_load_options("muscles=off"));
    SimTK::State st = skeleton->default_state();
    skeleton->system().realize(st, SimTK::Stage::Instance);
    const int rows = static_cast<int>(run.rows.size());
    std::vector<double> xs(skeleton->num_states());
    auto sinew_call = [&](int r) {
        for (int i = 0; i < t.num_states; ++i) x[i] = run.rows[r][column[i]];
        sinew_derivatives(s, run.rows[r][0], x.data(), u.data(), xdot.data());
    };
    // The skeleton's states are the model's first ones (coordinates, then speeds).
    auto bare_call = [&](int r) {
        for (size_t i = 0; i < xs.size(); ++i) xs[i] = run.rows[r][column[i]];
        skeleton->x_to_state(xs.data(), st);
        st.setTime(run.rows[r][0]);
        skeleton->system().realize(st, SimTK::Stage::Acceleration);
    };
    std::vector<double> ours, bare, ratio;
    for (int b = 0; b < batches; ++b) {
        ours.push_back(batch_us(sinew_call, rows));
        bare.push_back(batch_us(bare_call, rows));
        ratio.push_back(ours.back() / bare.back());
    }
    t.sinew_us = median(ours);
    t.bare_us = median(bare);
    t.ratio = median(ratio);
    t.ok = true;
    sinew_instance_free(s);
    sinew_model_free(m);
    return t;
}

}  // namespace bench
