// `sinew demo pole`: arm26 balancing a pole on the hand under random horizontal pushes, as a
// stub-host block diagram around the sinew_sfun S-function (after Mansouri & Reinbolt 2012,
// Fig. 4 and 5). See docs/closed_loop.md.
//
// The controller: pole angle from vertical (shoulder + elbow + pole - pi/2) against a setpoint
// (0, plus an outer PID on the hand's distance from its start and a PD on the part of that
// distance beyond a dead zone, the reach term), a PID giving a hand force command (N), a signed
// muscle-gain matrix turning it into excitation changes with the least squared activation,
// added to the static-optimisation baseline, clamped to [0.01, 1].
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "diagram.h"
#include "solvers.h"
#include "stub_commands.h"

namespace sinew::stub {

// Controller gains. The pole PID maps the pole angle error (rad) to a hand force command (N);
// the hand PID maps the hand's distance from its start (m) to a pole angle setpoint (rad).
// The reach PD acts only on the part of that distance beyond reach_d (a dead zone of +-reach_d
// around the start) and adds to the same setpoint: near the start the cascade is the hand PID
// alone; farther out the hand is pulled back harder. reach_kp = reach_kd = 0: no reach term.
struct PoleGains {
    double kp = 0, ki = 0, kd = 0, n = 100;
    double hand_kp = 0, hand_ki = 0, hand_kd = 0, hand_n = 100;
    double reach_d = 0.05, reach_kp = 0, reach_kd = 0, reach_n = 10;
};
// The tuned defaults (docs/closed_loop.md, bench/linearize_pole.py).
PoleGains default_pole_gains();

// State feedback on the linearised loop with the muscle states (docs/closed_loop.md, "LQR"):
// the hand force command (N) is f = -k . z - k_integral * int(hand offset) + wall, with
// z = (hand offset, pole angle from vertical, their speeds, the six activations, the six fiber
// lengths), each minus its start value. The wall is a PD on the hand offset beyond +-wall_d
// that adds wall_kp (rad/m) and wall_kd (rad s/m) of pole-angle setpoint, through k's angle
// gain (wall_kp = wall_kd = 0: no wall).
struct PoleLqrGains {
    std::vector<double> k;  // 16 gains, z's order
    double k_integral = 0;  // N/(m s)
    double wall_d = 0.1, wall_kp = 0, wall_kd = 0, wall_n = 10;
};
constexpr size_t kPoleLqrStates = 16;
// The demo's gains: sinew tune pole --controller lqr, started from the linear design.
PoleLqrGains default_pole_lqr_gains();
// The linear design (bench/design_pole_lqr.py), the tuning's centre.
PoleLqrGains pole_lqr_linear_design();

enum class PoleController { Pid, Lqr, Off };
// "pid", "lqr", "off"; parse_pole_controller throws HostError naming the allowed ones.
const char *pole_controller_name(PoleController c);
PoleController parse_pole_controller(const std::string &name);

// A file removed when the last owner lets go of it.
struct TemporaryFile {
    std::string path;
    explicit TemporaryFile(std::string p) : path(std::move(p)) {}
    TemporaryFile(const TemporaryFile &) = delete;
    TemporaryFile &operator=(const TemporaryFile &) = delete;
    ~TemporaryFile();
};

// What the diagram is built from, computed once per model: the static-optimisation baseline at
// the initial pose and the muscle gains.
struct PoleSetup {
    std::string model;                 // the .osim file
    std::string model_options;         // the S-function's model_options
    std::vector<std::string> muscles;  // excitation inputs, model order
    std::vector<double> baseline;      // static-optimisation activations
    std::vector<double> x0;            // full initial state (fibers at equilibrium)
    std::vector<std::string> state_names;
    std::vector<double> residual;  // static optimisation, per coordinate (N m)
    double max_residual = 0;
    // Hand force along the line per unit activation of each muscle (N), at the initial pose:
    // max isometric force x (generalized force of a unit tension . the joint motion that
    // slides the wrist +x along its line). Its sign says which way the muscle moves the hand.
    std::vector<double> drive;
    std::vector<double> max_isometric_force;
    // The muscle-gain matrix, 6 x 2 row-major: column 1 for pushing the hand +x, column 2 for
    // pulling it -x; each the least-squared-activation way of making 1 N of hand force.
    std::vector<double> gain_matrix;
    double hand_x0 = 0;                // wrist x at the start (m)
    double line_point[3] = {0, 0, 0};  // the constraint's line, in ground
    double line_direction[3] = {1, 0, 0};
    // z = reduced_map (y - y0) for the LQR, y the arm's outputs (states, wrist x, y, z):
    // kPoleLqrStates rows, row-major; y0 the outputs at the start.
    std::vector<double> reduced_map;
    std::vector<double> y0;
    std::string initial_states_file;  // the x0 written as .sto for the S-function
    // Set when initial_states_file is a temporary file: removed with the last copy of the setup.
    std::shared_ptr<const TemporaryFile> temporary_initial_states;
};

// Loads the model, runs static optimisation at its default pose, computes the muscle gains and
// writes the initial states to dir/pole_initial_states.sto (dir empty: a temporary file that
// the setup removes). Throws sinew::Error or HostError.
// The baseline's lower bound on activations: a little co-contraction (found with the gains,
// docs/closed_loop.md) lets either muscle group answer quickly.
constexpr double kDefaultBaselineFloor = 0.024;

// baseline_floor: the static optimisation's lower bound on activations. Above the minimum
// activation it gives a co-contracted baseline that still holds the pose.
void prepare_pole_setup(PoleSetup &setup, const std::string &model, const std::string &dir,
                        double baseline_floor = kDefaultBaselineFloor);

struct PoleDemoOptions {
    double duration = 1.0;
    std::uint64_t seed = 1;
    double amplitude = 30.0;  // the push is uniform in [-amplitude, amplitude] N
    double period = 0.01;     // a new push every period (s)
    // Pid: the paper's cascade (docs/closed_loop.md, "Which controller is the default");
    // Lqr: the state feedback; Off: the baseline excitations alone.
    PoleController controller = PoleController::Pid;
    bool hand_loop = true;  // PID: the outer loop on hand position
    PoleGains gains = default_pole_gains();
    PoleLqrGains lqr = default_pole_lqr_gains();
    SolverOptions solver;   // ode45, reltol 1e-3 by default
    std::string sfunction;  // "" : default_sfunction_module()
    std::string out_dir;    // "" : no files; else out_dir/NAME_states.sto, ...
    std::string name = "pole";
    // > 0: end the run once |pole angle| passes this (deg), or at any failure, and report it in
    // PoleDemoResult::stopped instead of throwing (for searches over gains).
    double stop_angle_deg = 0;
    double baseline_floor = kDefaultBaselineFloor;  // co-contraction: baseline lower bound
};

struct PoleDemoResult {
    std::vector<double> t;
    std::vector<double> pole_angle;   // from vertical (rad), + = leaning toward -x
    std::vector<double> hand_offset;  // wrist x minus its start (m)
    std::vector<double> line_drift;   // wrist distance from the constraint line (m)
    std::vector<double> force;        // the push (N)
    double max_pole_angle_deg = 0;
    double max_hand_excursion = 0;  // m
    double max_line_drift = 0;      // m
    double fall_time = -1;          // first time |pole angle| > 30 deg; -1 if never
    double wall_seconds = 0;        // diagram build + run
    bool stopped = false;           // with stop_angle_deg: the run ended early
    std::string message;            // why
    RunResult run;
};

// The diagram description text of one run (paths as given; out_dir's files if set).
std::string pole_description(const PoleDemoOptions &options, const PoleSetup &setup);

// Builds and runs the diagram. Throws HostError when the run fails.
PoleDemoResult run_pole_demo(const PoleDemoOptions &options, const PoleSetup &setup);

}  // namespace sinew::stub
