// `sinew demo pole`; see pole_demo.h and docs/closed_loop.md.
#include "pole_demo.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "blocks.h"
#include "description.h"
#include "host_error.h"
#include "io/model_reader.h"
#include "io/storage.h"
#include "model/constants.h"
#include "model/error.h"
#include "plant/instance.h"
#include "plant/load_options.h"
#include "plant/plant.h"
#include "tools/static_optimization.h"

namespace sinew::stub {

namespace {

constexpr double kMinActivation = 0.01;  // the static optimisation's lower bound, the clamp's
constexpr double kFallAngle = 30.0;      // deg: "the pole fell"

std::string num(double v) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return buf;
}

std::string nums(const std::vector<double> &v) {
    std::string s;
    for (size_t i = 0; i < v.size(); ++i) s += (i ? "," : "") + num(v[i]);
    return s;
}

std::string quoted(const std::string &s) {
    return "\"" + s + "\"";
}

// Wrist position in ground at the state s (realized to Position by the caller).
SimTK::Vec3 marker_in_ground(const Plant &plant, const SimTK::State &s, int marker) {
    const MarkerSpec &mk = plant.spec().markers[static_cast<size_t>(marker)];
    const auto &mobod = plant.matter().getMobilizedBody(plant.body_mobod(mk.body));
    return mobod.findStationLocationInGround(
        s, SimTK::Vec3(mk.location[0], mk.location[1], mk.location[2]));
}

int find_marker(const ModelSpec &spec, const std::string &name) {
    for (size_t i = 0; i < spec.markers.size(); ++i)
        if (spec.markers[i].name == name) return static_cast<int>(i);
    throw Error(spec.source_file + ": the pole demo needs a marker named '" + name + "'");
}

// Ends a run once the pole is past a limit (the tuning search does not need a fallen pole's
// motion): Simulink's Stop Simulation block, triggered by |input| > limit at a major step.
class StopBeyondBlock : public Block {
  public:
    StopBeyondBlock(std::string name, double limit) : Block(std::move(name)), limit_(limit) {}
    const char *type() const override { return "stop_beyond"; }
    int num_input_ports() const override { return 1; }
    int num_output_ports() const override { return 0; }
    std::vector<int> declare() override { return {}; }
    std::vector<int> set_input_widths(const std::vector<int> &) override { return {}; }
    void outputs(double t, const double *, bool major) override {
        if (major && std::fabs(*in[0][0]) > limit_)
            throw HostError("pole demo: stopped at t = " + num(t) + ", the pole is past " +
                            num(limit_ * 180 / kPi) + " deg");
    }

  private:
    double limit_;
};

size_t state_index(const PoleSetup &setup, const std::string &name) {
    for (size_t i = 0; i < setup.state_names.size(); ++i)
        if (setup.state_names[i] == name) return i;
    throw Error(setup.model + ": the pole demo needs a state named '" + name + "'");
}

// The LQR's coordinates from the arm's outputs y (states, then wrist x, y, z): z = R (y - y0).
// The hand offset is the wrist's x itself; its speed the wrist's x Jacobian row over shoulder
// and elbow (hand_row) times their speeds; the pole angle from vertical the sum of the three
// joint angles, as the pole_tilt block computes it.
void set_reduced_map(PoleSetup &setup, const ModelSpec &spec, const double hand_row[2]) {
    const size_t ns = setup.state_names.size(), ny = ns + 3;
    setup.reduced_map.assign(kPoleLqrStates * ny, 0.0);
    auto at = [&](size_t row, size_t col) -> double & { return setup.reduced_map[row * ny + col]; };
    at(0, ns) = 1;
    for (size_t c = 0; c < 3; ++c) {
        const std::string &name = spec.coordinates[c].name;
        at(1, state_index(setup, name)) = 1;
        at(3, state_index(setup, name + "_u")) = 1;
        if (c < 2) at(2, state_index(setup, name + "_u")) = hand_row[c];
    }
    for (size_t m = 0; m < setup.muscles.size(); ++m) {
        at(4 + m, state_index(setup, setup.muscles[m] + ".activation")) = 1;
        at(4 + setup.muscles.size() + m, state_index(setup, setup.muscles[m] + ".fiber_length")) =
            1;
    }
    setup.y0 = setup.x0;
    setup.y0.push_back(setup.hand_x0);
    setup.y0.push_back(0.0);  // wrist y, z: no row uses them
    setup.y0.push_back(0.0);
}

}  // namespace

PoleGains default_pole_gains() {
    // docs/closed_loop.md, "Gains": bench/linearize_pole.py --reach-optimise (Nelder-Mead on the
    // linearised loop with the reach PD, the seeds' pushes replayed in it: the hand excursions
    // of seeds 1-20 with the 1 s run of seed 1 and the largest 5 s angle bounded), then two
    // rounds of bench/tune_pole_search.py --space reach on the nonlinear runs of seeds 1-20.
    PoleGains g;
    g.kp = 326.225;          // N/rad
    g.ki = 865.152;          // N/(rad s)
    g.kd = 202.913;          // N/(rad/s)
    g.n = 996.96;            // derivative filter (1/s)
    g.hand_kp = 0.25041;     // rad/m
    g.hand_ki = 0.0696765;   // rad/(m s)
    g.hand_kd = 0.328925;    // rad/(m/s)
    g.hand_n = 3.76975;      // the hand's speed filtered at 3.8 1/s: the hand loop stays slow
    g.reach_d = 0.0365463;   // m: the dead zone; the 1 s run of seed 1 stays inside (0.021 m)
    g.reach_kp = 0.270782;   // rad/m beyond the dead zone
    g.reach_kd = 0.0856564;  // rad/(m/s)
    g.reach_n = 11.8986;     // 1/s
    return g;
}

PoleLqrGains pole_lqr_linear_design() {
    // docs/closed_loop.md, "LQR": bench/design_pole_lqr.py --optimise 150.
    PoleLqrGains g;
    // N per unit of: hand offset (m), pole angle (rad), their speeds (m/s, rad/s), the six
    // activations, the six fiber lengths (m), in the model's muscle order.
    g.k = {-3895.23, 4775.77,  -1016.8, 379.842,  -43.2112, 46.2614, 46.2828, -39.5452,
           -45.0003, -80.7512, 2273.74, -10008.1, -9828.12, 2659.84, 2570.05, 6806.51};
    g.k_integral = -642.568;  // N/(m s)
    g.wall_d = 0.0379992;     // m
    g.wall_kp = 0.836493;     // rad/m
    g.wall_kd = 0.0122471;    // rad s/m
    g.wall_n = 3.7838;        // 1/s
    return g;
}

PoleLqrGains default_pole_lqr_gains() {
    // docs/closed_loop.md, "Tuning": sinew tune pole --controller lqr from the linear design.
    // Its best sample (3 of 4) changed the wall alone.
    PoleLqrGains g = pole_lqr_linear_design();
    g.wall_d = 0.0418332;
    g.wall_kp = 0.820161;
    g.wall_kd = 0.0125899;
    g.wall_n = 3.68045;
    return g;
}

const char *pole_controller_name(PoleController c) {
    switch (c) {
        case PoleController::Pid:
            return "pid";
        case PoleController::Lqr:
            return "lqr";
        case PoleController::Off:
            return "off";
    }
    return "?";
}

PoleController parse_pole_controller(const std::string &name) {
    for (PoleController c : {PoleController::Pid, PoleController::Lqr, PoleController::Off})
        if (name == pole_controller_name(c)) return c;
    throw HostError("controller '" + name + "': must be one of pid, lqr, off");
}

TemporaryFile::~TemporaryFile() {
    std::remove(path.c_str());
}

namespace {

// The enabled PointOnLineConstraint whose line is in ground (the last such), normalized.
void set_pole_line(PoleSetup &setup, const ModelSpec &spec, const std::string &model) {
    const ConstraintSpec *line = nullptr;
    for (const auto &c : spec.constraints)
        if (c.enabled && c.type == ConstraintType::PointOnLine) line = &c;
    if (line == nullptr || line->body1 != 0)
        throw Error(model +
                    ": the pole demo needs a PointOnLineConstraint with its line in ground");
    for (int k = 0; k < 3; ++k) {
        setup.line_point[k] = line->point1[static_cast<size_t>(k)];
        setup.line_direction[k] = line->line_direction[static_cast<size_t>(k)];
    }
    double norm = std::sqrt(setup.line_direction[0] * setup.line_direction[0] +
                            setup.line_direction[1] * setup.line_direction[1] +
                            setup.line_direction[2] * setup.line_direction[2]);
    for (double &d : setup.line_direction) d /= norm;
}

// The wrist's x, y Jacobian over shoulder and elbow (central differences) at s.
void wrist_jacobian(const Plant &plant, const SimTK::State &s, int wrist, double J[2][2]) {
    const int q_sh = plant.coordinate_q_index(0), q_el = plant.coordinate_q_index(1);
    const double h = 1e-6;
    for (int j = 0; j < 2; ++j) {
        const int qi = j == 0 ? q_sh : q_el;
        SimTK::State sp = s, sm = s;
        sp.updQ()[qi] += h;
        sm.updQ()[qi] -= h;
        plant.system().realize(sp, SimTK::Stage::Position);
        plant.system().realize(sm, SimTK::Stage::Position);
        SimTK::Vec3 d =
            (marker_in_ground(plant, sp, wrist) - marker_in_ground(plant, sm, wrist)) / (2 * h);
        J[0][j] = d[0];
        J[1][j] = d[1];
    }
}

// Each muscle's drive along the joint motion v (its force at full activation moves the hand by
// this much), and the gains that split a hand force over the muscles.
void set_muscle_drive(PoleSetup &setup, const Plant &plant, const SimTK::State &s,
                      const double v[2], const std::string &model) {
    const int nc = plant.num_coordinates(), nm = plant.num_muscles();
    std::vector<double> arms(static_cast<size_t>(nc));
    setup.drive.assign(static_cast<size_t>(nm), 0.0);
    setup.max_isometric_force.assign(static_cast<size_t>(nm), 0.0);
    double push2 = 0, pull2 = 0;
    for (int m = 0; m < nm; ++m) {
        const double fmax = plant.muscles()[m].model->max_isometric_force();
        plant.moment_arms(s, m, arms.data());
        const double d = fmax * (arms[0] * v[0] + arms[1] * v[1]);
        setup.max_isometric_force[static_cast<size_t>(m)] = fmax;
        setup.drive[static_cast<size_t>(m)] = d;
        (d > 0 ? push2 : pull2) += d * d;
    }
    if (!(push2 > 0) || !(pull2 > 0))
        throw Error(model + ": the muscles cannot both push and pull the hand along the line");
    // Least squared activation change for a hand force f >= 0: da = drive+ f / |drive+|^2
    // (only the muscles that push); for f < 0 the pulling muscles, likewise.
    setup.gain_matrix.assign(static_cast<size_t>(2 * nm), 0.0);
    for (int m = 0; m < nm; ++m) {
        const double d = setup.drive[static_cast<size_t>(m)];
        if (d > 0)
            setup.gain_matrix[static_cast<size_t>(2 * m)] = d / push2;
        else
            setup.gain_matrix[static_cast<size_t>(2 * m + 1)] = d / pull2;
    }
}

// The initial states for the S-function: in dir, or a temporary file the setup removes.
void write_pole_initial_states(PoleSetup &setup, const ModelSpec &spec, const std::string &dir) {
    Storage st;
    st.name = spec.name + "_static_optimization_states";
    st.labels.push_back("time");
    for (const auto &n : setup.state_names) st.labels.push_back(n);
    std::vector<double> row{0.0};
    row.insert(row.end(), setup.x0.begin(), setup.x0.end());
    st.rows.push_back(row);
    if (!dir.empty()) {
        setup.initial_states_file = dir + "/pole_initial_states.sto";
        setup.temporary_initial_states.reset();
    } else {
        const char *tmp = std::getenv("TMPDIR");
        std::string pattern = std::string(tmp && *tmp ? tmp : "/tmp") + "/sinew_pole_XXXXXX.sto";
        std::vector<char> buf(pattern.begin(), pattern.end());
        buf.push_back('\0');
        int fd = mkstemps(buf.data(), 4);
        if (fd < 0) throw HostError("pole demo: cannot create a temporary file " + pattern);
        close(fd);
        setup.initial_states_file = buf.data();
        setup.temporary_initial_states = std::make_shared<TemporaryFile>(buf.data());
    }
    write_storage(setup.initial_states_file, st, kRoundTripPrecision);
}

}  // namespace

void prepare_pole_setup(PoleSetup &setup, const std::string &model, const std::string &dir,
                        double baseline_floor) {
    ModelSpec spec = read_model_file(model);
    const int pole = spec.find_body("pole");
    if (pole < 0) throw Error(model + ": the pole demo needs a body named 'pole'");
    const int wrist = find_marker(spec, "wrist");
    set_pole_line(setup, spec, model);

    // The push acts at the pole's centre of mass, in ground axes.
    const Vec3d &mc = spec.bodies[static_cast<size_t>(pole)].mass_center;
    setup.model = model;
    setup.model_options =
        "external_force=pole@" + num(mc[0]) + "," + num(mc[1]) + "," + num(mc[2]) + "@ground";
    auto plant = Plant::build(spec, parse_load_options(setup.model_options));
    const int nc = plant->num_coordinates(), nm = plant->num_muscles();

    std::vector<double> q(static_cast<size_t>(nc));
    for (int c = 0; c < nc; ++c) q[static_cast<size_t>(c)] = spec.coordinates[c].default_value;
    StaticOptimizationResult so = static_optimization(plant, q.data(), nullptr, baseline_floor);
    setup.baseline = so.activations;
    setup.x0 = so.x;
    setup.residual = so.residual;
    setup.max_residual = so.max_residual;
    setup.state_names = plant->state_names();
    setup.muscles.assign(plant->input_names().begin(), plant->input_names().begin() + nm);

    // The joint motion that slides the wrist along +x with y fixed: v = J^-1 (1, 0), J the
    // wrist's x, y Jacobian over shoulder and elbow. The pole pin moves no muscle, so its share
    // of the motion does not matter.
    Instance inst(plant);
    std::vector<double> u(static_cast<size_t>(plant->num_inputs()), 0.0);
    for (int m = 0; m < nm; ++m) u[static_cast<size_t>(m)] = setup.baseline[static_cast<size_t>(m)];
    inst.load(0.0, setup.x0.data(), u.data(), SimTK::Stage::Position);
    SimTK::State s = inst.state();
    plant->system().realize(s, SimTK::Stage::Position);
    setup.hand_x0 = marker_in_ground(*plant, s, wrist)[0];
    double J[2][2];
    wrist_jacobian(*plant, s, wrist, J);
    const double det = J[0][0] * J[1][1] - J[0][1] * J[1][0];
    if (!(std::fabs(det) > 1e-9)) throw Error(model + ": the wrist cannot slide along x here");
    const double v[2] = {J[1][1] / det, -J[1][0] / det};

    set_muscle_drive(setup, *plant, s, v, model);
    set_reduced_map(setup, spec, J[0]);
    write_pole_initial_states(setup, spec, dir);
}

namespace {

// The hand offset beyond a dead zone of +-d (0 inside): hand_offset - clamp(hand_offset, -d, d).
std::string dead_zone(double d) {
    std::string s;
    s += "block hand_inside saturation lo=" + num(-d) + " hi=" + num(d) + "\n";
    s += "connect hand_offset -> hand_inside\n";
    s += "block hand_beyond sum signs=+-\n";
    s += "connect hand_offset -> hand_beyond:1\n";
    s += "connect hand_inside -> hand_beyond:2\n";
    return s;
}

// The cascade of PIDs (and the reach PD); its command is the block pole_pid.
std::string pid_controller(const PoleDemoOptions &o) {
    const PoleGains &g = o.gains;
    const bool hand = o.hand_loop;
    std::string d;
    d += "# outer loop: hand offset (m) -> pole angle setpoint (rad)\n";
    d += "block hand_pid pid kp=" + num(hand ? g.hand_kp : 0) + " ki=" + num(hand ? g.hand_ki : 0) +
         " kd=" + num(hand ? g.hand_kd : 0) + " n=" + num(g.hand_n) + "\n";
    d += "connect hand_offset -> hand_pid\n";
    const bool reach = hand && (g.reach_kp != 0 || g.reach_kd != 0);
    if (reach) {
        d += "# reach term: a PD on the hand offset beyond +-reach_d (a dead zone), also to\n";
        d += "# the pole angle setpoint\n";
        d += dead_zone(g.reach_d);
        d += "block reach_pd pid kp=" + num(g.reach_kp) + " ki=0 kd=" + num(g.reach_kd) +
             " n=" + num(g.reach_n) + "\n";
        d += "connect hand_beyond -> reach_pd\n";
    }
    d += "block tilt_setpoint constant value=0\n";
    d += std::string("block tilt_error sum signs=") + (reach ? "+++-" : "++-") + "\n";
    d += "connect tilt_setpoint -> tilt_error:1\n";
    d += "connect hand_pid -> tilt_error:2\n";
    if (reach) d += "connect reach_pd -> tilt_error:3\n";
    d += std::string("connect pole_tilt -> tilt_error:") + (reach ? "4" : "3") + "\n";
    d += "# inner loop: pole angle error (rad) -> hand force command (N)\n";
    d += "block pole_pid pid kp=" + num(g.kp) + " ki=" + num(g.ki) + " kd=" + num(g.kd) +
         " n=" + num(g.n) + "\n";
    d += "connect tilt_error -> pole_pid\n";
    return d;
}

// The LQR state feedback (PoleLqrGains); its command is the block lqr.
std::string lqr_controller(const PoleDemoOptions &o, const PoleSetup &setup) {
    const PoleLqrGains &g = o.lqr;
    if (g.k.size() != kPoleLqrStates)
        throw HostError("pole demo: the LQR needs " + std::to_string(kPoleLqrStates) +
                        " gains, got " + std::to_string(g.k.size()));
    const size_t ny = setup.y0.size();
    std::vector<double> row(ny, 0.0);  // -k . R over the arm's outputs
    double offset = 0;                 // k . R y0
    for (size_t j = 0; j < ny; ++j) {
        for (size_t i = 0; i < kPoleLqrStates; ++i)
            row[j] -= g.k[i] * setup.reduced_map[i * ny + j];
        offset -= row[j] * setup.y0[j];
    }
    const bool wall = g.wall_kp != 0 || g.wall_kd != 0;
    std::string d;
    d += "# LQR on the linearised loop with the muscle states: f = -k . (z - z0) - ki int(hand)\n";
    d += "block lqr_state matrix rows=1 k=" + nums(row) + "\n";
    d += "connect arm -> lqr_state\n";
    d += "block lqr_start constant value=" + num(offset) + "\n";
    d += "block hand_integral pid kp=0 ki=" + num(-g.k_integral) + " kd=0\n";
    d += "connect hand_offset -> hand_integral\n";
    if (wall) {
        d += "# wall: a PD on the hand offset beyond +-wall_d, as pole-angle setpoint through\n";
        d += "# the LQR's angle gain\n";
        d += dead_zone(g.wall_d);
        d += "block wall_pd pid kp=" + num(g.k[1] * g.wall_kp) +
             " ki=0 kd=" + num(g.k[1] * g.wall_kd) + " n=" + num(g.wall_n) + "\n";
        d += "connect hand_beyond -> wall_pd\n";
    }
    d += std::string("block lqr sum signs=") + (wall ? "++++" : "+++") + "\n";
    d += "connect lqr_state -> lqr:1\n";
    d += "connect lqr_start -> lqr:2\n";
    d += "connect hand_integral -> lqr:3\n";
    if (wall) d += "connect wall_pd -> lqr:4\n";
    return d;
}

// The hand force command through the signed muscle gains onto the baseline, clamped.
std::string muscle_drive(const PoleSetup &setup, const std::string &command) {
    std::string d;
    d += "# signed muscle gains: push (+x) and pull (-x) columns, least squared activation\n";
    d += "block push saturation lo=0 hi=inf\n";
    d += "block pull saturation lo=-inf hi=0\n";
    d += "connect " + command + " -> push\n";
    d += "connect " + command + " -> pull\n";
    d += "block muscle_gains matrix rows=" + std::to_string(setup.muscles.size()) +
         " k=" + nums(setup.gain_matrix) + "\n";
    d += "connect push pull -> muscle_gains\n";
    d += "block command sum signs=++\n";
    d += "connect baseline -> command:1\n";
    d += "connect muscle_gains -> command:2\n";
    d += "block excitation saturation lo=" + num(kMinActivation) + " hi=1\n";
    d += "connect command -> excitation\n";
    d += "connect excitation disturbance force_yz -> arm\n";
    return d;
}

}  // namespace

std::string pole_description(const PoleDemoOptions &o, const PoleSetup &setup) {
    auto file = [&](const std::string &what) {
        return o.out_dir.empty() ? std::string()
                                 : " file=" + quoted(o.out_dir + "/" + o.name + "_" + what);
    };
    std::string muscle_labels;
    for (size_t m = 0; m < setup.muscles.size(); ++m)
        muscle_labels += (m ? "," : "") + setup.muscles[m] + ".excitation";
    std::string d;
    d += "# arm26_pole balancing under random pushes (sinew demo pole; docs/closed_loop.md)\n";
    d += "name pole_balance\n";
    d += "time 0 " + num(o.duration) + "\n";
    d += std::string("solver ") + solver_kind_name(o.solver.kind) +
         " reltol=" + num(o.solver.reltol) +
         (o.solver.fixed_step > 0 ? " fixed_step=" + num(o.solver.fixed_step) : "") + "\n";
    d += "# the push: horizontal, at the pole's centre of mass, a new value every period\n";
    d += "block disturbance random lo=" + num(-o.amplitude) + " hi=" + num(o.amplitude) +
         " period=" + num(o.period) + " seed=" + std::to_string(o.seed) + "\n";
    d += "block force_yz constant value=0,0\n";
    d += "block arm sfunction model_file=" + quoted(setup.model) +
         " initial_states_file=" + quoted(setup.initial_states_file) +
         " outputs=states,wrist.x,wrist.y,wrist.z model_options=" + quoted(setup.model_options) +
         "\n";
    d += "# static-optimisation excitations that hold the initial pose\n";
    d += "block baseline constant value=" + nums(setup.baseline) + "\n";
    d += "# pole angle from vertical: shoulder + elbow + pole - pi/2\n";
    d += "block upright constant value=" + num(-kPi / 2) + "\n";
    d += "block pole_tilt sum signs=++++\n";
    d += "connect arm:1[1] -> pole_tilt:1\n";
    d += "connect arm:1[2] -> pole_tilt:2\n";
    d += "connect arm:1[3] -> pole_tilt:3\n";
    d += "connect upright -> pole_tilt:4\n";
    const int wrist_x = static_cast<int>(setup.state_names.size()) + 1;  // 1-based
    d += "# the hand's distance from its start along the line\n";
    d += "block hand_start constant value=" + num(setup.hand_x0) + "\n";
    d += "block hand_offset sum signs=+-\n";
    d += "connect arm:1[" + std::to_string(wrist_x) + "] -> hand_offset:1\n";
    d += "connect hand_start -> hand_offset:2\n";
    std::string command = "hand_force_command";
    if (o.controller != PoleController::Off) {
        command = o.controller == PoleController::Pid ? "pole_pid" : "lqr";
        d += o.controller == PoleController::Pid ? pid_controller(o) : lqr_controller(o, setup);
        d += muscle_drive(setup, command);
    } else {
        d += "# controller off: the baseline excitations alone\n";
        d += "block hand_force_command constant value=0\n";
        d += "connect baseline disturbance force_yz -> arm\n";
    }
    d += "block states log" + file("states.sto") + "\n";
    d += "connect arm -> states\n";
    d += "block signals log" + file("signals.sto") +
         " labels=pole_angle_from_vertical,hand_x_from_start,disturbance_force_x,"
         "hand_force_command\n";
    d += "connect pole_tilt hand_offset disturbance " + command + " -> signals\n";
    d += "block excitations log" + file("excitations.sto") + " labels=" + muscle_labels + "\n";
    const bool on = o.controller != PoleController::Off;
    d += std::string("connect ") + (on ? "excitation" : "baseline") + " -> excitations\n";
    return d;
}

PoleDemoResult run_pole_demo(const PoleDemoOptions &o, const PoleSetup &setup) {
    PoleDemoResult r;
    auto start = std::chrono::steady_clock::now();
    Description d = parse_description(pole_description(o, setup), "pole demo", "");
    d.solver = o.solver;
    Diagram diagram(d.name);
    BuildOptions b;
    b.default_sfunction = o.sfunction.empty() ? default_sfunction_module() : o.sfunction;
    build_diagram(d, diagram, b);
    if (o.stop_angle_deg > 0) {
        diagram.emplace<StopBeyondBlock>("stop", o.stop_angle_deg * kPi / 180);
        diagram.connect("stop", 0, {SignalRef{"pole_tilt", 0, 0, -1}});
    }
    try {
        r.run = diagram.run(d.t0, d.tf, d.solver);
    } catch (const HostError &e) {
        if (o.stop_angle_deg <= 0) throw;
        r.stopped = true;
        r.message = e.what();
    }
    r.wall_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

    auto *signals = dynamic_cast<LoggerBlock *>(diagram.find("signals"));
    auto *states = dynamic_cast<LoggerBlock *>(diagram.find("states"));
    if (signals == nullptr || states == nullptr) throw HostError("pole demo: loggers missing");
    const size_t wx = setup.state_names.size();  // wrist.x, .y, .z follow the states
    r.t = signals->times();
    for (size_t i = 0; i < r.t.size(); ++i) {
        const auto &row = signals->rows()[i];
        const auto &xs = states->rows()[i];
        r.pole_angle.push_back(row[0]);
        r.hand_offset.push_back(row[1]);
        r.force.push_back(row[2]);
        double p[3], along = 0, dist2 = 0;
        for (int k = 0; k < 3; ++k) {
            p[k] = xs[wx + static_cast<size_t>(k)] - setup.line_point[k];
            along += p[k] * setup.line_direction[k];
        }
        for (int k = 0; k < 3; ++k) {
            double e = p[k] - along * setup.line_direction[k];
            dist2 += e * e;
        }
        r.line_drift.push_back(std::sqrt(dist2));
        const double deg = std::fabs(row[0]) * 180.0 / kPi;
        r.max_pole_angle_deg = std::max(r.max_pole_angle_deg, deg);
        r.max_hand_excursion = std::max(r.max_hand_excursion, std::fabs(row[1]));
        r.max_line_drift = std::max(r.max_line_drift, r.line_drift.back());
        if (r.fall_time < 0 && deg > kFallAngle) r.fall_time = r.t[i];
    }
    if (r.stopped && r.fall_time < 0) r.fall_time = r.t.empty() ? 0.0 : r.t.back();
    return r;
}

}  // namespace sinew::stub
