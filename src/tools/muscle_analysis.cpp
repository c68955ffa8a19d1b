#include "tools/muscle_analysis.h"

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "io/model_reader.h"
#include "model/error.h"
#include "plant/instance.h"

namespace sinew {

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
    const int nc = plant->num_coordinates(), nm = plant->num_muscles();
    // Column of the motion for each coordinate value and speed (-1: default / differentiate),
    // and for each muscle state (-1: activation from the options, fiber at equilibrium).
    std::vector<int> value_col(nc, -1), speed_col(nc, -1);
    std::vector<int> muscle_col(plant->num_states(), -1);
    std::vector<std::string> unknown;
    int matched = 0;
    for (int k = 1; k < motion.num_columns(); ++k) {
        int i = plant->state_index(motion.labels[k]);
        if (i < 0) {
            unknown.push_back(motion.labels[k]);
            continue;
        }
        if (i >= 2 * nc) {
            muscle_col[i] = k;
            continue;
        }
        (i < nc ? value_col[i] : speed_col[i - nc]) = k;
        ++matched;
    }
    if (report && !unknown.empty()) {
        std::string list;
        for (size_t k = 0; k < unknown.size() && k < 6; ++k) list += (k ? ", " : "") + unknown[k];
        if (unknown.size() > 6) list += ", ... (" + std::to_string(unknown.size()) + " in all)";
        report->warnings.push_back(options.motion_file +
                                   ": columns that name no state of the model, ignored: " + list);
    }
    if (matched == 0)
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
    MuscleAnalysisResult result;
    for (const auto &q : quantities) {
        Storage &s = result[q];
        s.name = name + "_MuscleAnalysis_" + q;
        s.labels.push_back("time");
        for (const auto &m : plant->muscles()) s.labels.push_back(m.model->name());
    }

    Instance inst(plant);
    // Muscles are excited at their activation (from the motion, else the option's); other
    // actuators and loads are off.
    std::vector<double> x(plant->num_states()), u(plant->num_inputs(), 0.0);
    for (const auto &m : plant->muscles()) u[m.input] = options.activation;
    std::vector<double> arms(nc);
    inst.initial_states(motion.time(0), x.data());
    for (int r = 0; r < motion.num_rows(); ++r) {
        const double t = motion.time(r);
        for (int c = 0; c < nc; ++c) {
            if (value_col[c] >= 0) x[c] = motion.rows[r][value_col[c]];
            if (speed_col[c] >= 0) {
                x[nc + c] = motion.rows[r][speed_col[c]];
            } else if (value_col[c] >= 0 && motion.num_rows() > 1) {
                // Central differences of the coordinate values (one-sided at the ends).
                int a = r > 0 ? r - 1 : r, b = r + 1 < motion.num_rows() ? r + 1 : r;
                double dt = motion.time(b) - motion.time(a);
                x[nc + c] =
                    dt > 0 ? (motion.rows[b][value_col[c]] - motion.rows[a][value_col[c]]) / dt : 0;
            }
        }
        for (const auto &m : plant->muscles()) {
            const int a = muscle_col[m.first_state];
            x[m.first_state] = a >= 0 ? motion.rows[r][a] : options.activation;
            u[m.input] = x[m.first_state];
        }
        if (inst.equilibrate(t, x.data(), u.data()) != Status::Ok)
            throw Error(options.motion_file + ": row " + std::to_string(r) +
                        " (t = " + std::to_string(t) + "): " + inst.message());
        // The motion's own muscle states replace the equilibrium's.
        for (int i = 2 * nc; i < plant->num_states(); ++i)
            if (muscle_col[i] >= 0) x[i] = motion.rows[r][muscle_col[i]];
        if (inst.load(t, x.data(), u.data(), SimTK::Stage::Dynamics) == Status::Error)
            throw Error(inst.message());
        const SimTK::State &s = inst.state();
        std::map<std::string, std::vector<double>> rows;
        for (const auto &q : quantities) rows[q] = {t};
        for (int m = 0; m < nm; ++m) {
            const auto &mo = plant->muscle_outputs(s, m);
            rows["Length"].push_back(plant->muscle_path_length(s, m));
            rows["TendonLength"].push_back(mo.tendon_length);
            rows["FiberLength"].push_back(mo.fiber_length);
            rows["PennationAngle"].push_back(mo.pennation_angle);
            rows["ActiveFiberForce"].push_back(mo.active_fiber_force);
            rows["PassiveFiberForce"].push_back(mo.passive_fiber_force);
            rows["TendonForce"].push_back(mo.tendon_force);
            plant->moment_arms(s, m, arms.data());
            for (int c = 0; c < nc; ++c)
                rows["MomentArm_" + plant->spec().coordinates[c].name].push_back(arms[c]);
        }
        for (auto &[q, row] : rows) result[q].rows.push_back(std::move(row));
    }
    std::filesystem::create_directories(options.results_directory);
    for (const auto &[q, s] : result) {
        const std::string path = options.results_directory + "/" + s.name + ".sto";
        write_storage(path, s);
        if (report) report->files.push_back(path);
    }
    return result;
}

}  // namespace sinew
