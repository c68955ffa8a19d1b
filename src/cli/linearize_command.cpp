// `sinew linearize`: the block's A, B, C, D at a state read from a .sto, by sinew_linearize's
// core (or, with --method linmod, through the S-function in the stub host as Simulink's linmod
// asks it), written as Octave text or numpy .npz.
#include "cli/linearize_command.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <sstream>
#include <string>
#include <vector>

#include "cli/matrix_files.h"
#include "description.h"  // hosts/stub: default_sfunction_module
#include "io/io_text.h"
#include "io/model_reader.h"
#include "io/storage.h"
#include "linmod.h"  // hosts/stub
#include "model/error.h"
#include "options/options.h"
#include "plant/instance.h"
#include "plant/linearization.h"
#include "plant/load_options.h"
#include "plant/plant.h"

namespace sinew::cli {

namespace {

const Command &linearize_command() {
    static const Command c = [] {
        Command c;
        c.name = "linearize";
        c.synopsis = "MODEL --states F.sto -o lin.txt|lin.npz";
        c.summary = "the block's A, B, C, D at a state (docs/linearization.md)";
        c.min_positional = c.max_positional = 1;
        Option method = option("method", Kind::Choice, "sinew|linmod",
                               "sinew: sinew_linearize (a step per column); linmod: through the "
                               "S-function in the stub host, as Simulink's linmod",
                               "sinew");
        method.choices = {"sinew", "linmod"};
        c.options = {
            option("states", Kind::Text, "F.sto",
                   "the operating point: a row of this states file (required)"),
            option("time", Kind::Number, "T", "the time of that row (interpolated between rows)",
                   "the file's first time"),
            option("inputs", Kind::Text, "v1,v2,...|NAME=v,...",
                   "the inputs, all in model order or some by name",
                   "excitations equal the state's activations, other inputs 0"),
            option("output", Kind::Text, "FILE",
                   "the result, .txt (Octave text) or .npz (numpy) (required)"),
            option("reduced", Kind::Flag, "",
                   "in independent coordinates (sinew_linearize_reduced)"),
            method,
            option("sfunction", Kind::Text, "FILE", "the S-function module for --method linmod",
                   "the build's sinew_sfun.so"),
            option("load-options", Kind::Text, "OPTS",
                   "model load options (docs/load_options.md), e.g. outputs=wrist.x,wrist.y")};
        c.notes =
            "Writes t, x0, u0, A, B, C, D and the state, input and output names (with "
            "--reduced also T\nand the reduced state names: x - x0 = T z).\n";
        for (Option &o : c.options)
            if (o.name == "output") o.short_name = 'o';
        return c;
    }();
    return c;
}

void fail_usage(const std::string &message) {
    throw UsageError(message);
}

double parse_number(const std::string &item, const std::string &what) {
    double v = 0;
    if (!sinew::iotext::parse_double(item, v) || !std::isfinite(v))
        fail_usage("--inputs: " + what + " '" + item + "' is not a finite number");
    return v;
}

std::vector<std::string> split(const std::string &text, char sep) {
    std::vector<std::string> out;
    std::stringstream in(text);
    std::string item;
    while (std::getline(in, item, sep)) out.push_back(item);
    return out;
}

// The state at time t from the file's columns (the model's defaults for states it lacks).
std::vector<double> read_state(const Plant &plant, const std::string &path, const Args &a,
                               double &t, std::vector<double> defaults) {
    Storage s = read_storage(path);
    if (s.num_rows() == 0) throw Error(path + ": no rows");
    if (s.in_degrees) {
        const auto &coords = plant.spec().coordinates;
        convert_to_radians(s, [&](const std::string &label) {
            const int i = plant.state_index(label);
            const int nc = plant.num_coordinates();
            return i >= 0 && i < 2 * nc && coords[i % nc].motion == MotionType::Rotational;
        });
    }
    const double first = s.time(0), last = s.time(s.num_rows() - 1);
    t = a.number("time", first);
    if (t < first || t > last)
        fail_usage("--time " + std::to_string(t) + ": " + path + " spans " + std::to_string(first) +
                   " .. " + std::to_string(last));
    std::vector<bool> found(defaults.size(), false);
    for (int c = 1; c < s.num_columns(); ++c) {
        const int i = plant.state_index(s.labels[c]);
        if (i < 0) continue;
        defaults[i] = interpolate(s, c, t);
        found[i] = true;
    }
    std::string missing;
    for (size_t i = 0; i < found.size(); ++i)
        if (!found[i]) missing += (missing.empty() ? "" : ", ") + plant.state_names()[i];
    if (!missing.empty())
        std::fprintf(stderr,
                     "sinew linearize: WARNING: %s has no column for %s: the model's "
                     "defaults are used\n",
                     path.c_str(), missing.c_str());
    return defaults;
}

std::vector<double> read_inputs(const Plant &plant, const std::vector<double> &x,
                                const std::string *text) {
    std::vector<double> u(plant.num_inputs(), 0.0);
    for (const auto &m : plant.muscles()) {
        const int a = plant.state_index(m.model->name() + ".activation");
        if (m.input >= 0 && a >= 0) u[m.input] = x[a];
    }
    if (!text) return u;
    const std::vector<std::string> items = split(*text, ',');
    const bool by_name = !items.empty() && items[0].find('=') != std::string::npos;
    if (!by_name) {
        if (static_cast<int>(items.size()) != plant.num_inputs())
            fail_usage("--inputs needs " + std::to_string(plant.num_inputs()) +
                       " values (inputs in model order) or NAME=v pairs, got " +
                       std::to_string(items.size()));
        for (size_t i = 0; i < items.size(); ++i)
            u[i] = parse_number(items[i], "value " + std::to_string(i + 1));
        return u;
    }
    for (const auto &item : items) {
        const size_t eq = item.find('=');
        if (eq == std::string::npos) fail_usage("--inputs: '" + item + "' is not NAME=v");
        const std::string name = item.substr(0, eq);
        const int i = plant.input_index(name);
        if (i < 0) {
            const std::string near = closest(name, plant.input_names());
            fail_usage("--inputs: the model has no input '" + name + "'" +
                       (near.empty() ? "" : " (did you mean " + near + "?)"));
        }
        u[i] = parse_number(item.substr(eq + 1), name);
    }
    return u;
}

NamedMatrix matrix(const std::string &name, int rows, int cols, std::vector<double> values) {
    return NamedMatrix{name, rows, cols, std::move(values)};
}

std::vector<std::string> output_names(const Plant &plant) {
    std::vector<std::string> names;
    for (const auto &o : plant.outputs()) names.push_back(o.name);
    return names;
}

int run(const Args &a) {
    const std::string *states = a.text("states");
    const std::string *out = a.text("output");
    if (!states) fail_usage("--states F.sto is needed (the operating point)");
    if (!out) fail_usage("-o FILE is needed (.txt or .npz)");
    const bool linmod = a.text("method") && *a.text("method") == "linmod";
    if (linmod && a.has("reduced")) fail_usage("--reduced is not available with --method linmod");
    const std::string *load_text = a.text("load-options");
    LoadOptions opts = parse_load_options(load_text ? *load_text : "");
    auto plant = Plant::build(read_model_file(a.positional[0], opts.strict), opts);
    for (const std::string &w : plant->warnings())
        std::fprintf(stderr, "sinew linearize: WARNING: %s\n", w.c_str());
    Instance instance(plant);
    std::vector<double> x(plant->num_states());
    double t = 0;
    instance.initial_states(0.0, x.data());
    x = read_state(*plant, *states, a, t, x);
    const std::vector<double> u = read_inputs(*plant, x, a.text("inputs"));
    const int nx = plant->num_states(), nu = plant->num_inputs();
    const int ny = static_cast<int>(plant->outputs().size());

    MatrixFile file;
    file.comment = "sinew linearize " + a.positional[0] + " at t = " + std::to_string(t) + " (" +
                   (linmod             ? "linmod"
                    : a.has("reduced") ? "reduced"
                                       : "sinew") +
                   ")";
    file.matrices = {matrix("t", 1, 1, {t}), matrix("x0", nx, 1, x), matrix("u0", nu, 1, u)};
    int ncols = nx;
    if (linmod) {
        stub::LinmodOptions o;
        const std::string *module = a.text("sfunction");
        o.module = module ? *module : stub::default_sfunction_module();
        o.parameters = {a.positional[0], "", "", "", "", load_text ? *load_text : ""};
        stub::LinmodResult r = stub::linmod(o, t, x, u);
        file.matrices.push_back(matrix("A", nx, nx, r.A));
        file.matrices.push_back(matrix("B", nx, nu, r.B));
        file.matrices.push_back(matrix("C", ny, nx, r.C));
        file.matrices.push_back(matrix("D", ny, nu, r.D));
    } else {
        LinearModel lin;
        if (a.has("reduced")) {
            ReducedBasis basis = reduced_basis(instance, t, x.data(), u.data());
            lin = linearize_reduced(instance, t, x.data(), u.data());
            ncols = basis.nz();
            std::vector<std::string> names;
            for (int i : basis.states) names.push_back(plant->state_names()[i]);
            file.matrices.push_back(matrix("T", nx, ncols, basis.T));
            file.strings.push_back({"reduced_state_names", names});
        } else {
            lin = linearize(instance, t, x.data(), u.data());
        }
        if (lin.status == Status::Warning)
            std::fprintf(stderr, "sinew linearize: WARNING: %s\n", lin.note.c_str());
        file.matrices.push_back(matrix("A", ncols, ncols, lin.A));
        file.matrices.push_back(matrix("B", ncols, nu, lin.B));
        file.matrices.push_back(matrix("C", ny, ncols, lin.C));
        file.matrices.push_back(matrix("D", ny, nu, lin.D));
    }
    file.strings.push_back({"state_names", plant->state_names()});
    file.strings.push_back({"input_names", plant->input_names()});
    file.strings.push_back({"output_names", output_names(*plant)});
    write_matrix_file(*out, file);
    std::printf("wrote %s: A %dx%d, B %dx%d, C %dx%d, D %dx%d at t = %g\n", out->c_str(), ncols,
                ncols, ncols, nu, ny, ncols, ny, nu, t);
    return 0;
}

}  // namespace

int linearize_main(int argc, char **argv) {
    const Command &command = linearize_command();
    try {
        Args parsed = parse(command, argc, argv, 2);
        if (parsed.help) {
            std::fputs(usage(command).c_str(), stdout);
            return 0;
        }
        return run(parsed);
    } catch (const UsageError &e) {
        std::fprintf(stderr, "sinew linearize: %s\n%s", e.what(), usage(command).c_str());
        return 2;
    } catch (const std::exception &e) {
        std::fprintf(stderr, "sinew linearize: %s\n", e.what());
        return 1;
    }
}

}  // namespace sinew::cli
