#include "tools/muscle_analysis.h"

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "io/model_reader.h"
#include "model/error.h"
#include "plant/instance.h"

namespace sinew {

namespace {

// The motion's column for each coordinate value and speed (-1: default / differentiate), and
// for each muscle state (-1: activation from the options, fiber at equilibrium).
struct MotionColumns {
    std::vector<int> value, speed, muscle;
    std::vector<std::string> unknown;  // labels that name no state
    int matched = 0;                   // coordinate columns
};

MotionColumns match_motion_columns(const Plant &plant, const Storage &motion) {
    const int nc = plant.num_coordinates();
    MotionColumns cols;
    cols.value.assign(nc, -1);
    cols.speed.assign(nc, -1);
    cols.muscle.assign(plant.num_states(), -1);
    for (int k = 1; k < motion.num_columns(); ++k) {
        int i = plant.state_index(motion.labels[k]);
        if (i < 0) {
            cols.unknown.push_back(motion.labels[k]);
            continue;
        }
        if (i >= 2 * nc) {
            cols.muscle[i] = k;
            continue;
        }
        (i < nc ? cols.value[i] : cols.speed[i - nc]) = k;
        ++cols.matched;
    }
    return cols;
}

std::string unknown_columns_warning(const std::string &motion_file,
                                    const std::vector<std::string> &unknown) {
    std::string list;
    for (size_t k = 0; k < unknown.size() && k < 6; ++k) list += (k ? ", " : "") + unknown[k];
    if (unknown.size() > 6) list += ", ... (" + std::to_string(unknown.size()) + " in all)";
    return motion_file + ": columns that name no state of the model, ignored: " + list;
}

// One storage per quantity, with a column per muscle.
MuscleAnalysisResult empty_result(const Plant &plant, const std::string &name,
                                  const std::vector<std::string> &quantities) {
    MuscleAnalysisResult result;
    for (const auto &q : quantities) {
        Storage &s = result[q];
        s.name = name + "_MuscleAnalysis_" + q;
        s.labels.push_back("time");
        for (const auto &m : plant.muscles()) s.labels.push_back(m.model->name());
    }
    return result;
}

// The coordinates and speeds of motion row r into x (speeds by central differences of the
// values where the motion has none, one-sided at the ends), and the muscles' activations into x
// and u.
void set_row_states(const Plant &plant, const Storage &motion, const MotionColumns &cols, int r,
                    double activation, std::vector<double> &x, std::vector<double> &u) {
    const int nc = plant.num_coordinates();
    for (int c = 0; c < nc; ++c) {
        if (cols.value[c] >= 0) x[c] = motion.rows[r][cols.value[c]];
        if (cols.speed[c] >= 0) {
            x[nc + c] = motion.rows[r][cols.speed[c]];
        } else if (cols.value[c] >= 0 && motion.num_rows() > 1) {
            int a = r > 0 ? r - 1 : r, b = r + 1 < motion.num_rows() ? r + 1 : r;
            double dt = motion.time(b) - motion.time(a);
            x[nc + c] =
                dt > 0 ? (motion.rows[b][cols.value[c]] - motion.rows[a][cols.value[c]]) / dt : 0;
        }
    }
    for (const auto &m : plant.muscles()) {
        const int a = cols.muscle[m.first_state];
        x[m.first_state] = a >= 0 ? motion.rows[r][a] : activation;
        u[m.input] = x[m.first_state];
    }
}

// Every quantity's row at the loaded state s.
void append_rows(const Plant &plant, const SimTK::State &s, double t,
                 const std::vector<std::string> &quantities, MuscleAnalysisResult &result) {
    const int nc = plant.num_coordinates();
    std::vector<double> arms(nc);
    std::map<std::string, std::vector<double>> rows;
    for (const auto &q : quantities) rows[q] = {t};
    for (int m = 0; m < plant.num_muscles(); ++m) {
        const auto &mo = plant.muscle_outputs(s, m);
        rows["Length"].push_back(plant.muscle_path_length(s, m));
        rows["TendonLength"].push_back(mo.tendon_length);
        rows["FiberLength"].push_back(mo.fiber_length);
        rows["PennationAngle"].push_back(mo.pennation_angle);
        rows["ActiveFiberForce"].push_back(mo.active_fiber_force);
        rows["PassiveFiberForce"].push_back(mo.passive_fiber_force);
        rows["TendonForce"].push_back(mo.tendon_force);
        plant.moment_arms(s, m, arms.data());
        for (int c = 0; c < nc; ++c)
            rows["MomentArm_" + plant.spec().coordinates[c].name].push_back(arms[c]);
    }
    for (auto &[q, row] : rows) result[q].rows.push_back(std::move(row));
}

}  // namespace

MuscleAnalysisResult run_muscle_analysis(const MuscleAnalysisOptions &options,
                                         MuscleAnalysisReport *report) {
    if (!(options.activation >= 0 && options.activation <= 1))
        throw Error("analyze: --activation " + std::to_string(options.activation) +
                    ": must be from 0 to 1");
    auto plant =
        Plant::build(read_model_file(options.model_file, options.load.strict), options.load);
    if (report)  // the reader's warnings and the plant's own
        report->warnings.insert(report->warnings.end(), plant->warnings().begin(),
                                plant->warnings().end());
    // A model without muscles gives files with the time column only (OpenSim writes none).
    Storage motion = read_storage(options.motion_file);
    if (motion.in_degrees) {
        // Only rotational coordinates are in degrees.
        convert_to_radians(motion, [&](const std::string &label) {
            int i = plant->state_index(label);
            if (i < 0 || i >= 2 * plant->num_coordinates()) return false;
            int c = i % plant->num_coordinates();
            return plant->spec().coordinates[c].motion != MotionType::Translational;
        });
    }
    const int nc = plant->num_coordinates();
    const MotionColumns cols = match_motion_columns(*plant, motion);
    if (report && !cols.unknown.empty())
        report->warnings.push_back(unknown_columns_warning(options.motion_file, cols.unknown));
    if (cols.matched == 0)
        throw Error(options.motion_file + ": no column names a coordinate of " +
                    options.model_file);

    std::string name = options.name.empty()
                           ? std::filesystem::path(options.motion_file).stem().string()
                           : options.name;
    std::vector<std::string> quantities{"Length",         "TendonLength",     "FiberLength",
                                        "PennationAngle", "ActiveFiberForce", "PassiveFiberForce",
                                        "TendonForce"};
    for (int c = 0; c < nc; ++c)
        quantities.push_back("MomentArm_" + plant->spec().coordinates[c].name);
    MuscleAnalysisResult result = empty_result(*plant, name, quantities);

    Instance inst(plant);
    // Muscles are excited at their activation (from the motion, else the option's); other
    // actuators and loads are off.
    std::vector<double> x(plant->num_states()), u(plant->num_inputs(), 0.0);
    for (const auto &m : plant->muscles()) u[m.input] = options.activation;
    inst.initial_states(motion.time(0), x.data());
    for (int r = 0; r < motion.num_rows(); ++r) {
        const double t = motion.time(r);
        set_row_states(*plant, motion, cols, r, options.activation, x, u);
        if (inst.equilibrate(t, x.data(), u.data()) != Status::Ok)
            throw Error(options.motion_file + ": row " + std::to_string(r) +
                        " (t = " + std::to_string(t) + "): " + inst.message());
        // The motion's own muscle states replace the equilibrium's.
        for (int i = 2 * nc; i < plant->num_states(); ++i)
            if (cols.muscle[i] >= 0) x[i] = motion.rows[r][cols.muscle[i]];
        if (inst.load(t, x.data(), u.data(), SimTK::Stage::Dynamics) == Status::Error)
            throw Error(inst.message());
        append_rows(*plant, inst.state(), t, quantities, result);
    }
    create_results_folder(options.results_directory,
                          "results folder (--results-dir, <results_directory>)");
    for (const auto &[q, s] : result) {
        const std::string path = options.results_directory + "/" + s.name + ".sto";
        write_storage(path, s);
        if (report) report->files.push_back(path);
    }
    return result;
}

}  // namespace sinew
