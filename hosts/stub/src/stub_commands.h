// The stub host's commands as the `sinew` command line calls them: each takes the arguments
// after the command's own name (argv[0] is the name: "simulate", "demo"), writes messages to
// stderr and the summary to stdout, and returns the process exit code (0 ok, 1 the run failed,
// 2 a usage error).
#pragma once

#ifdef __cplusplus
extern "C" {
#endif

// `sinew simulate`: run a stub-host diagram or preset (hosts/stub/src/simulate.cpp).
int sinew_stub_simulate_main(int argc, char **argv);
// `sinew demo pole`: the closed-loop pole balance (hosts/stub/demo/pole_demo.cpp).
int sinew_stub_demo_main(int argc, char **argv);
// `sinew tune pole`: the pole controllers' seeded tuning (hosts/stub/demo/pole_tune.cpp).
int sinew_stub_tune_main(int argc, char **argv);

#ifdef __cplusplus
}
#endif
