// Muscle analysis over a motion, like OpenSim's MuscleAnalysis: for every row of a motion
// (coordinate values, optionally speeds), each muscle's path length, tendon and fiber length,
// pennation, active and passive fiber force, tendon force and moment arm about every coordinate.
// Muscle states come from the motion when it has them (a forward run's states file), as
// OpenSim's MuscleAnalysis takes them: activations from the activation columns, fiber lengths
// from the fiber-length columns. A muscle without an activation column gets `activation`; one
// without a fiber-length column has its fiber put at equilibrium.
#pragma once
#include <map>
#include <string>
#include <vector>

#include "io/storage.h"
#include "model/model_spec.h"
#include "plant/load_options.h"

namespace sinew {

struct MuscleAnalysisOptions {
    std::string model_file;
    LoadOptions load;
    std::string motion_file;
    double activation = 1.0;  // for muscles whose activation the motion lacks, in [0, 1]
    std::string results_directory = ".";
    std::string name;  // prefix; default: the motion file's name without its extension
};

struct MuscleAnalysisReport {
    std::vector<std::string> files;     // written, in order
    std::vector<std::string> warnings;  // e.g. columns naming nothing in the model
};

// Quantity name ("Length", "TendonLength", "FiberLength", "PennationAngle",
// "ActiveFiberForce", "PassiveFiberForce", "TendonForce", "MomentArm_<coordinate>") -> table
// with one column per muscle.
using MuscleAnalysisResult = std::map<std::string, Storage>;

// Runs the analysis and writes <dir>/<name>_MuscleAnalysis_<quantity>.sto for each quantity
// (each written beside and renamed, so a failure leaves earlier files as they were).
MuscleAnalysisResult run_muscle_analysis(const MuscleAnalysisOptions &options,
                                         MuscleAnalysisReport *report = nullptr);

}  // namespace sinew
