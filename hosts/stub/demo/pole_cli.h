// The options `sinew demo pole` and `sinew tune pole` share (on the one option parser,
// src/options/options.h), and what they set.
#pragma once
#include <string>
#include <vector>

#include "options/options.h"
#include "pole_demo.h"

namespace sinew::stub {

// Model, pushes, solver, controller and its gains, co-contraction, S-function, threads.
std::vector<cli::Option> pole_run_options();

// Sets o and model (the bundled arm26_pole by default) from the parsed options; throws
// cli::UsageError for a malformed list of gains.
void apply_pole_run_options(const cli::Args &a, PoleDemoOptions &o, std::string &model);

// The model file as given, else the same path under the source tree (a build tree's run).
std::string resolve_pole_model(const std::string &model);

// Exactly `count` comma-separated numbers; throws cli::UsageError naming the option.
std::vector<double> gain_list(const std::string &option, const std::string &text, size_t count);

// "--gains ... --reach ..." or "--lqr-gains ... --wall ...": the options that set o's
// controller gains, as they are given on the command line.
std::string gains_text(const PoleDemoOptions &o);

}  // namespace sinew::stub
