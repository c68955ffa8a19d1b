// `sinew demo pole`; see pole_demo.h and docs/closed_loop.md.
#include "pole_demo.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>

#include "blocks.h"
#include "bundled_files.h"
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
#include "tools/viewer.h"

#ifndef SINEW_STUB_SOURCE_DIR
#define SINEW_STUB_SOURCE_DIR "."
#endif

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

bool file_exists(const std::string &p) {
    std::ifstream f(p);
    return static_cast<bool>(f);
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

PoleSetup::~PoleSetup() {
    if (owns_initial_states_file && !initial_states_file.empty())
        std::remove(initial_states_file.c_str());
}

void prepare_pole_setup(PoleSetup &setup, const std::string &model, const std::string &dir,
                        double baseline_floor) {
    ModelSpec spec = read_model_file(model);
    const int pole = spec.find_body("pole");
    if (pole < 0) throw Error(model + ": the pole demo needs a body named 'pole'");
    const int wrist = find_marker(spec, "wrist");
    const ConstraintSpec *line = nullptr;
    for (const auto &c : spec.constraints)
        if (c.enabled && c.type == ConstraintType::PointOnLine) line = &c;
    if (line == nullptr || line->body1 != 0)
        throw Error(model +
                    ": the pole demo needs a PointOnLineConstraint with its line in ground");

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
    for (int k = 0; k < 3; ++k) {
        setup.line_point[k] = line->point1[static_cast<size_t>(k)];
        setup.line_direction[k] = line->line_direction[static_cast<size_t>(k)];
    }
    double norm = std::sqrt(setup.line_direction[0] * setup.line_direction[0] +
                            setup.line_direction[1] * setup.line_direction[1] +
                            setup.line_direction[2] * setup.line_direction[2]);
    for (double &d : setup.line_direction) d /= norm;

    // The joint motion that slides the wrist along +x with y fixed: v = J^-1 (1, 0), J the
    // wrist's x, y Jacobian over shoulder and elbow (central differences). The pole pin moves
    // no muscle, so its share of the motion does not matter.
    Instance inst(plant);
    std::vector<double> u(static_cast<size_t>(plant->num_inputs()), 0.0);
    for (int m = 0; m < nm; ++m) u[static_cast<size_t>(m)] = setup.baseline[static_cast<size_t>(m)];
    inst.load(0.0, setup.x0.data(), u.data(), SimTK::Stage::Position);
    SimTK::State s = inst.state();
    plant->system().realize(s, SimTK::Stage::Position);
    setup.hand_x0 = marker_in_ground(*plant, s, wrist)[0];
    const int q_sh = plant->coordinate_q_index(0), q_el = plant->coordinate_q_index(1);
    double J[2][2];
    const double h = 1e-6;
    for (int j = 0; j < 2; ++j) {
        const int qi = j == 0 ? q_sh : q_el;
        SimTK::State sp = s, sm = s;
        sp.updQ()[qi] += h;
        sm.updQ()[qi] -= h;
        plant->system().realize(sp, SimTK::Stage::Position);
        plant->system().realize(sm, SimTK::Stage::Position);
        SimTK::Vec3 d =
            (marker_in_ground(*plant, sp, wrist) - marker_in_ground(*plant, sm, wrist)) / (2 * h);
        J[0][j] = d[0];
        J[1][j] = d[1];
    }
    const double det = J[0][0] * J[1][1] - J[0][1] * J[1][0];
    if (!(std::fabs(det) > 1e-9)) throw Error(model + ": the wrist cannot slide along x here");
    const double v[2] = {J[1][1] / det, -J[1][0] / det};

    std::vector<double> arms(static_cast<size_t>(nc));
    setup.drive.assign(static_cast<size_t>(nm), 0.0);
    setup.max_isometric_force.assign(static_cast<size_t>(nm), 0.0);
    double push2 = 0, pull2 = 0;
    for (int m = 0; m < nm; ++m) {
        const ForceSpec &f = spec.forces[static_cast<size_t>(plant->muscles()[m].force_index)];
        auto it = f.properties.find("max_isometric_force");
        if (it == f.properties.end())
            throw Error(model + ": muscle '" + f.name + "' has no max_isometric_force");
        const double fmax = std::stod(it->second);
        plant->moment_arms(s, m, arms.data());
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

    // The initial states for the S-function.
    Storage st;
    st.name = spec.name + "_static_optimization_states";
    st.labels.push_back("time");
    for (const auto &n : setup.state_names) st.labels.push_back(n);
    std::vector<double> row{0.0};
    row.insert(row.end(), setup.x0.begin(), setup.x0.end());
    st.rows.push_back(row);
    if (!dir.empty()) {
        setup.initial_states_file = dir + "/pole_initial_states.sto";
        setup.owns_initial_states_file = false;
    } else {
        const char *tmp = std::getenv("TMPDIR");
        std::string pattern = std::string(tmp && *tmp ? tmp : "/tmp") + "/sinew_pole_XXXXXX.sto";
        std::vector<char> buf(pattern.begin(), pattern.end());
        buf.push_back('\0');
        int fd = mkstemps(buf.data(), 4);
        if (fd < 0) throw HostError("pole demo: cannot create a temporary file " + pattern);
        close(fd);
        setup.initial_states_file = buf.data();
        setup.owns_initial_states_file = true;
    }
    write_storage(setup.initial_states_file, st, kRoundTripPrecision);
}

std::string pole_description(const PoleDemoOptions &o, const PoleSetup &setup) {
    const PoleGains g = o.gains;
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
         " reltol=" + num(o.solver.reltol) + "\n";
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
    if (o.controller) {
        const bool hand = o.hand_loop;
        d += "# outer loop: hand offset (m) -> pole angle setpoint (rad)\n";
        d += "block hand_pid pid kp=" + num(hand ? g.hand_kp : 0) +
             " ki=" + num(hand ? g.hand_ki : 0) + " kd=" + num(hand ? g.hand_kd : 0) +
             " n=" + num(g.hand_n) + "\n";
        d += "connect hand_offset -> hand_pid\n";
        const bool reach = hand && (g.reach_kp != 0 || g.reach_kd != 0);
        if (reach) {
            d += "# reach term: a PD on the hand offset beyond +-reach_d (a dead zone), also to\n";
            d += "# the pole angle setpoint\n";
            d += "block hand_inside saturation lo=" + num(-g.reach_d) + " hi=" + num(g.reach_d) +
                 "\n";
            d += "connect hand_offset -> hand_inside\n";
            d += "block hand_beyond sum signs=+-\n";
            d += "connect hand_offset -> hand_beyond:1\n";
            d += "connect hand_inside -> hand_beyond:2\n";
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
        d += "# signed muscle gains: push (+x) and pull (-x) columns, least squared activation\n";
        d += "block push saturation lo=0 hi=inf\n";
        d += "block pull saturation lo=-inf hi=0\n";
        d += "connect pole_pid -> push\n";
        d += "connect pole_pid -> pull\n";
        d += "block muscle_gains matrix rows=" + std::to_string(setup.muscles.size()) +
             " k=" + nums(setup.gain_matrix) + "\n";
        d += "connect push pull -> muscle_gains\n";
        d += "block command sum signs=++\n";
        d += "connect baseline -> command:1\n";
        d += "connect muscle_gains -> command:2\n";
        d += "block excitation saturation lo=" + num(kMinActivation) + " hi=1\n";
        d += "connect command -> excitation\n";
        d += "connect excitation disturbance force_yz -> arm\n";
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
    d += std::string("connect pole_tilt hand_offset disturbance ") +
         (o.controller ? "pole_pid" : "hand_force_command") + " -> signals\n";
    d += "block excitations log" + file("excitations.sto") + " labels=" + muscle_labels + "\n";
    d += std::string("connect ") + (o.controller ? "excitation" : "baseline") + " -> excitations\n";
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

namespace {

const char kDemoUsage[] =
    "usage: sinew demo pole [options]\n"
    "  arm26_pole balances a 10 kg, 0.30 m pole on the hand under random horizontal pushes at\n"
    "  the pole's centre of mass (stub host, S-function sinew_sfun; docs/closed_loop.md).\n"
    "options:\n"
    "  --duration T        simulated time in s (default 1, as the paper's figure)\n"
    "  --seed N            seed of the pushes (default 1)\n"
    "  --amplitude F       pushes uniform in [-F, F] N (default 30)\n"
    "  --period P          a new push every P s (default 0.01)\n"
    "  --solver NAME       ode45 (default), ode15s (CVODE BDF), ode113, ode4\n"
    "  --reltol R          relative tolerance (default 1e-3)\n"
    "  --controller on|off off: the static-optimisation excitations alone (the pole falls)\n"
    "  --hand-loop on|off  the outer loop that keeps the hand near its start (default on)\n"
    "  --gains kp,ki,kd,n,hand_kp,hand_ki,hand_kd,hand_n   override the tuned gains\n"
    "  --reach d,kp,kd,n   the reach PD on the hand offset beyond +-d m (kp = kd = 0: off)\n"
    "  --cocontraction A   baseline activations at least A (static optimisation floor)\n"
    "  --model FILE        default models/arm26_pole.osim\n"
    "  --out DIR           results folder (default results/); writes NAME_states.sto,\n"
    "                      NAME_signals.sto, NAME_excitations.sto and PNG plots\n"
    "  --name NAME         file prefix (default pole)\n"
    "  --stop-angle DEG    end the run once |pole angle| passes DEG (default: never)\n"
    "  --no-plots          skip the PNG plots\n"
    "  --print-diagram     print the diagram description and exit\n"
    "  --sfunction FILE    the S-function module (default: the build's sinew_sfun)\n";

bool on_off(const std::string &opt, const std::string &v) {
    if (v == "on") return true;
    if (v == "off") return false;
    throw sinew::stub::HostError(opt + " takes on or off, got '" + v + "'");
}

double number(const std::string &opt, const std::string &v) {
    char *end = nullptr;
    double d = std::strtod(v.c_str(), &end);
    if (v.empty() || *end != '\0' || !std::isfinite(d))
        throw sinew::stub::HostError(opt + " needs a number, got '" + v + "'");
    return d;
}

// Exactly `count` comma-separated numbers.
std::vector<double> numbers(const std::string &opt, const std::string &v, size_t count) {
    std::stringstream ss(v);
    std::string item;
    std::vector<double> out;
    while (std::getline(ss, item, ',')) out.push_back(number(opt, item));
    if (out.size() != count)
        throw sinew::stub::HostError(opt + " needs " + std::to_string(count) +
                                     " comma-separated numbers");
    return out;
}

int plot(const std::string &png, const std::string &sto, const std::string &columns, bool degrees,
         const std::string &title) {
    std::string cmd = "/usr/bin/python3 \"" + sinew::stub::bundled_file("scripts/plot_states.py") +
                      "\" \"" + png + "\" \"" + sto + "\" --columns " + columns +
                      (degrees ? " --degrees" : "") + " --title \"" + title + "\"";
    return std::system(cmd.c_str());
}

// The browser viewer of the run (docs/viewing.md), the pushes drawn as arrows at the point
// the model options apply them. A missing three.js is reported, not fatal.
void write_pole_viewer(const std::string &prefix, const std::string &model,
                       const sinew::stub::PoleSetup &setup) {
    sinew::ViewerOptions v;
    v.results_file = prefix + "_states.sto";
    v.model_file = model;
    v.load = sinew::parse_load_options(setup.model_options);
    v.output = prefix + "_view.html";
    v.extra_files = {prefix + "_signals.sto", prefix + "_excitations.sto"};
    v.title = "pole balance";
    // external_force=pole@x,y,z@ground: the push acts at x,y,z in the pole's frame, along
    // ground x (the disturbance_force_x signal).
    const std::string &mo = setup.model_options;
    const auto begin = mo.find('=') + 1, end = mo.rfind('@');
    sinew::ViewerArrow push =
        sinew::parse_viewer_arrow(mo.substr(begin, end - begin) + "=disturbance_force_x");
    push.name = "push";
    v.arrows.push_back(push);
    try {
        sinew::ViewerResult r = sinew::write_viewer(v);
        std::printf("  wrote %s (open it in a browser)\n", r.path.c_str());
    } catch (const std::exception &e) {
        std::fprintf(stderr, "sinew demo: no viewer: %s\n", e.what());
    }
}

}  // namespace

extern "C" int sinew_stub_demo_main(int argc, char **argv) {
    using namespace sinew::stub;
    PoleDemoOptions o;
    std::string model = bundled_file("models/arm26_pole.osim"), out = "results", name = "pole";
    bool plots = true, print = false;
    try {
        if (argc < 2 || std::string(argv[1]) != "pole") {
            if (argc >= 2 && (std::string(argv[1]) == "-h" || std::string(argv[1]) == "--help")) {
                std::cout << kDemoUsage;
                return 0;
            }
            throw HostError("the only demo is 'pole'");
        }
        for (int i = 2; i < argc; ++i) {
            std::string arg = argv[i];
            auto value = [&]() -> std::string {
                if (i + 1 >= argc) throw HostError(arg + " needs a value");
                return argv[++i];
            };
            if (arg == "-h" || arg == "--help") {
                std::cout << kDemoUsage;
                return 0;
            } else if (arg == "--duration") {
                o.duration = number(arg, value());
                if (!(o.duration > 0)) throw HostError("--duration must be > 0");
            } else if (arg == "--seed") {
                o.seed = static_cast<std::uint64_t>(number(arg, value()));
            } else if (arg == "--amplitude") {
                o.amplitude = number(arg, value());
            } else if (arg == "--period") {
                o.period = number(arg, value());
                if (!(o.period > 0)) throw HostError("--period must be > 0");
            } else if (arg == "--solver") {
                o.solver.kind = parse_solver_kind(value());
            } else if (arg == "--reltol") {
                o.solver.reltol = number(arg, value());
            } else if (arg == "--controller") {
                o.controller = on_off(arg, value());
            } else if (arg == "--hand-loop") {
                o.hand_loop = on_off(arg, value());
            } else if (arg == "--cocontraction") {
                o.baseline_floor = number(arg, value());
            } else if (arg == "--gains") {
                const std::vector<double> g = numbers(arg, value(), 8);
                PoleGains &p = o.gains;
                p.kp = g[0], p.ki = g[1], p.kd = g[2], p.n = g[3];
                p.hand_kp = g[4], p.hand_ki = g[5], p.hand_kd = g[6], p.hand_n = g[7];
            } else if (arg == "--reach") {
                const std::vector<double> g = numbers(arg, value(), 4);
                if (!(g[0] >= 0)) throw HostError("--reach: the dead zone must be >= 0");
                PoleGains &p = o.gains;
                p.reach_d = g[0], p.reach_kp = g[1], p.reach_kd = g[2], p.reach_n = g[3];
            } else if (arg == "--model") {
                model = value();
            } else if (arg == "--out") {
                out = value();
            } else if (arg == "--name") {
                name = value();
            } else if (arg == "--stop-angle") {
                o.stop_angle_deg = number(arg, value());
            } else if (arg == "--no-plots") {
                plots = false;
            } else if (arg == "--print-diagram") {
                print = true;
            } else if (arg == "--sfunction") {
                o.sfunction = value();
            } else {
                throw HostError("unknown option " + arg);
            }
        }
    } catch (const std::exception &e) {
        std::cerr << "sinew demo: " << e.what() << "\n" << kDemoUsage;
        return 2;
    }
    try {
        if (!file_exists(model) && file_exists(std::string(SINEW_STUB_SOURCE_DIR) + "/" + model))
            model = std::string(SINEW_STUB_SOURCE_DIR) + "/" + model;
        if (!print && std::system(("mkdir -p \"" + out + "\"").c_str()) != 0)
            throw HostError("cannot create " + out);
        PoleSetup setup;
        prepare_pole_setup(setup, model, print ? std::string() : out, o.baseline_floor);
        o.out_dir = print ? std::string() : out;
        o.name = name;
        if (print) {
            std::cout << pole_description(o, setup);
            return 0;
        }
        PoleDemoResult r = run_pole_demo(o, setup);
        const double rtf = o.duration / r.wall_seconds;
        std::printf(
            "pole demo: %g s, seed %llu, pushes +-%g N every %g s, %s reltol %g, "
            "controller %s\n",
            o.duration, static_cast<unsigned long long>(o.seed), o.amplitude, o.period,
            solver_kind_name(o.solver.kind), o.solver.reltol, o.controller ? "on" : "off");
        std::printf("  static optimisation: activations");
        for (double a : setup.baseline) std::printf(" %.4f", a);
        std::printf(", largest residual %.2e N m\n", setup.max_residual);
        std::printf("  hand force along +x per unit activation (N):");
        for (size_t m = 0; m < setup.drive.size(); ++m)
            std::printf(" %s %.1f", setup.muscles[m].c_str(), setup.drive[m]);
        std::printf("\n");
        std::printf("  largest |pole angle from vertical|  %.4f deg (paper: 1.19 deg over 1 s)\n",
                    r.max_pole_angle_deg);
        if (r.stopped) std::printf("  %s\n", r.message.c_str());
        if (r.fall_time >= 0)
            std::printf("  the pole fell: past %g deg at t = %.3f s\n", kFallAngle, r.fall_time);
        std::printf("  largest hand excursion from start   %.4f m\n", r.max_hand_excursion);
        std::printf("  largest wrist distance from line    %.3e m\n", r.max_line_drift);
        std::printf("  %ld steps, %ld rejected, %ld derivative evaluations\n", r.run.stats.steps,
                    r.run.stats.rejected, r.run.stats.derivative_evals);
        std::printf("  wall time %.3f s (diagram build + run): %.1fx real time\n", r.wall_seconds,
                    rtf);
        const std::string p = out + "/" + name;
        std::printf("  wrote %s_states.sto, %s_signals.sto, %s_excitations.sto\n", p.c_str(),
                    p.c_str(), p.c_str());
        if (plots) {
            std::fflush(stdout);
            int bad = 0;
            bad |= plot(p + "_disturbance.png", p + "_signals.sto", "disturbance_force_x", false,
                        "push at the pole's centre of mass (N)");
            bad |= plot(p + "_pole_angle.png", p + "_signals.sto", "pole_angle_from_vertical", true,
                        "pole angle from vertical (deg)");
            bad |= plot(p + "_hand.png", p + "_signals.sto", "hand_x_from_start", false,
                        "hand (wrist) position along the line, from its start (m)");
            bad |= plot(p + "_joint_angles.png", p + "_states.sto",
                        "r_shoulder_elev,r_elbow_flex,pole_angle", true, "joint angles (deg)");
            if (bad != 0) {
                std::fprintf(stderr, "sinew demo: plotting failed (python3 with matplotlib?)\n");
                return 1;
            }
            std::printf(
                "  wrote %s_disturbance.png, %s_pole_angle.png, %s_hand.png, "
                "%s_joint_angles.png\n",
                p.c_str(), p.c_str(), p.c_str(), p.c_str());
            write_pole_viewer(p, model, setup);
        }
        return 0;
    } catch (const std::exception &e) {
        std::cerr << "sinew demo: " << e.what() << "\n";
        return 1;
    }
}
