#include "plant/evaluation.h"

#include <cmath>
#include <cstring>
#include <string>

#include "model/error.h"
#include "plant/plant.h"
#include "plant/spec_geometry.h"

namespace sinew {

namespace {

struct StageInfo {
    Stage stage;
    const char *name;
    unsigned reads;
};
// Positions read t because prescribed and locked coordinates are functions of it; the muscles
// read everything: paths q, their speeds u, the muscles z and their excitations, and the
// controllers' excitations t.
constexpr StageInfo kStages[] = {
    {Stage::None, "none", 0},
    {Stage::Positions, "positions", kTime | kCoordinates},
    {Stage::Velocities, "velocities", kTime | kCoordinates | kSpeeds},
    {Stage::MusclesAndPaths, "muscles and paths", kAllVariables},
    {Stage::Forces, "forces", kAllVariables},
    {Stage::Accelerations, "accelerations", kAllVariables},
    {Stage::Outputs, "outputs", kAllVariables},
};

// The stage the selected outputs need: markers the poses, muscle quantities the muscles,
// accelerations the solve.
Stage outputs_need(const OutputSelection &selection) {
    if (selection.has(OutputKind::CoordinateAccel)) return Stage::Accelerations;
    if (selection.has(OutputKind::MuscleQuantity)) return Stage::MusclesAndPaths;
    if (selection.has(OutputKind::MarkerPosition)) return Stage::Positions;
    return Stage::None;
}

}  // namespace

const char *stage_name(Stage stage) {
    return kStages[static_cast<int>(stage)].name;
}
unsigned stage_reads(Stage stage) {
    return kStages[static_cast<int>(stage)].reads;
}

// ---- EvaluationCache ------------------------------------------------------------------------

EvaluationCache::EvaluationCache(int num_coordinates, int num_states, int num_inputs)
    : nc_(num_coordinates), x_(num_states, 0.0), u_(num_inputs, 0.0) {}

bool EvaluationCache::same(const double *a, const double *b, int n) const {
    return n <= 0 || std::memcmp(a, b, n * sizeof(double)) == 0;
}

unsigned EvaluationCache::load(double t, const double *x, const double *u) {
    const int nx = static_cast<int>(x_.size()), nu = static_cast<int>(u_.size());
    unsigned changed = kAllVariables;
    if (known_) {
        changed = 0;
        if (t != t_) changed |= kTime;
        if (!same(x, x_.data(), nc_)) changed |= kCoordinates;
        if (!same(x + nc_, x_.data() + nc_, nc_)) changed |= kSpeeds;
        if (!same(x + 2 * nc_, x_.data() + 2 * nc_, nx - 2 * nc_)) changed |= kMuscleStates;
        if (!same(u, u_.data(), nu)) changed |= kInputs;
    }
    if (!changed) return 0;
    t_ = t;
    std::copy(x, x + nx, x_.begin());
    std::copy(u, u + nu, u_.begin());
    known_ = true;
    for (const StageInfo &info : kStages)
        if (info.reads & changed) valid_ &= ~bit(info.stage);
    return changed;
}

void EvaluationCache::invalidate_from(Stage stage) {
    for (const StageInfo &info : kStages)
        if (info.stage >= stage) valid_ &= ~bit(info.stage);
}

void EvaluationCache::forget() {
    known_ = false;
    valid_ = 0;
}

// ---- EvaluationPipeline ---------------------------------------------------------------------

EvaluationPipeline::EvaluationPipeline(const Plant &plant)
    : plant_(plant),
      stages_(plant.stages()),
      cache_(plant.num_coordinates(), plant.num_states(), plant.num_inputs()),
      bounded_u_(plant.num_inputs(), 0.0),
      outputs_(plant.outputs().size(), 0.0),
      output_prerequisite_(outputs_need(plant.output_selection())) {
    data_.state = plant.default_state();
    stages_.make_data(data_);
}

int EvaluationPipeline::load(double t, const double *x, const double *u) {
    const int nx = plant_.num_states(), nu = plant_.num_inputs();
    if (!std::isfinite(t)) throw Error("time is not finite: " + std::to_string(t));
    for (int i = 0; i < nx; ++i)
        if (!std::isfinite(x[i]))
            throw Error("state " + std::to_string(i) + " '" + plant_.state_names()[i] +
                        "' is not finite: " + std::to_string(x[i]));
    int bounded = 0;
    for (int i = 0; i < nu; ++i) {
        double v = u ? u[i] : 0.0;
        if (!std::isfinite(v))
            throw Error("input " + std::to_string(i) + " '" + plant_.input_names()[i] +
                        "' is not finite: " + std::to_string(v));
        if (plant_.input_is_excitation(i) && (v < 0.0 || v > 1.0)) {
            ++bounded;
            v = v < 0.0 ? 0.0 : 1.0;
        }
        bounded_u_[i] = v;
    }
    const unsigned changed = cache_.load(t, x, bounded_u_.data());
    try {
        stages_.load(cache_, changed, data_);
    } catch (...) {
        cache_.forget();
        throw;
    }
    return bounded;
}

void EvaluationPipeline::run(Stage stage) {
    try {
        if (stage == Stage::Outputs) {
            if (cache_.valid(Stage::Outputs)) return;
            run(output_prerequisite_);
            write_outputs();
            cache_.mark_valid(Stage::Outputs);
            return;
        }
        for (const StageInfo &info : kStages) {
            if (info.stage == Stage::None || info.stage > stage) continue;
            if (!cache_.valid(info.stage)) run_stage(info.stage);
        }
    } catch (...) {
        cache_.forget();
        throw;
    }
}

void EvaluationPipeline::run_stage(Stage stage) {
    switch (stage) {
        case Stage::Positions:
            stages_.positions(cache_, data_);
            break;
        case Stage::Velocities:
            stages_.velocities(cache_, data_);
            break;
        case Stage::MusclesAndPaths:
        case Stage::Forces:
            stages_.muscles_and_forces(cache_, data_);
            cache_.mark_valid(Stage::MusclesAndPaths);
            stage = Stage::Forces;
            break;
        case Stage::Accelerations:
            stages_.accelerations(cache_, data_);
            break;
        case Stage::None:
        case Stage::Outputs:
            return;
    }
    cache_.mark_valid(stage);
}

SimTK::State &EvaluationPipeline::realized_state(SimTK::Stage stage) {
    try {
        stages_.realize_state(cache_, stage, data_);
    } catch (...) {
        cache_.forget();
        throw;
    }
    if (stage >= SimTK::Stage::Dynamics && stages_.kind() != EvaluationStages::Kind::Simbody)
        cache_.invalidate_from(Stage::MusclesAndPaths);
    return data_.state;
}

const SimTK::State &EvaluationPipeline::state() const {
    if (!data_.state_holds_point) stages_.realize_state(cache_, SimTK::Stage::Instance, data_);
    return data_.state;
}

SimTK::State &EvaluationPipeline::upd_state() {
    state();
    cache_.forget();
    return data_.state;
}

void EvaluationPipeline::reset(double t0) {
    cache_.forget();
    data_.state = plant_.default_state();
    data_.state_holds_point = true;
    data_.state.setTime(t0);
    plant_.system().realize(data_.state, SimTK::Stage::Instance);
}

double EvaluationPipeline::marker_coordinate(int marker, int axis) {
    const MarkerSpec &mk = plant_.spec().markers[marker];
    const SimTK::MobilizedBodyIndex body = plant_.body_mobod(mk.body);
    // Own kinematics: the Positions stage left every body's pose in the scratch, and Simbody's
    // realize (most of an output evaluation's cost otherwise) is not needed.
    if (stages_.kind() == EvaluationStages::Kind::OwnTree)
        return (data_.tree.pose[body] * to_vec3(mk.location))[axis];
    const auto &mobod = plant_.matter().getMobilizedBody(body);
    const SimTK::State &s = realized_state(SimTK::Stage::Position);
    return mobod.findStationLocationInGround(s, to_vec3(mk.location))[axis];
}

void EvaluationPipeline::write_outputs() {
    const auto &selected = plant_.outputs();
    const double *x = cache_.x(), *u = cache_.u();
    const SimTK::State &workspace = data_.state;
    for (size_t i = 0; i < selected.size(); ++i) {
        const OutputSpec &o = selected[i];
        switch (o.kind) {
            case OutputKind::State:
                outputs_[i] = x[o.index];
                break;
            case OutputKind::Excitation:
                outputs_[i] = u[o.index];
                break;
            case OutputKind::CoordinateAccel:
                // x holds the coordinates, then their speeds, in model order.
                outputs_[i] = data_.xdot[plant_.num_coordinates() + o.index];
                break;
            case OutputKind::MarkerPosition:
                outputs_[i] = marker_coordinate(o.index, o.field);
                break;
            case OutputKind::MuscleQuantity:
                outputs_[i] = muscle_field_value(plant_.muscle_outputs(workspace, o.index),
                                                 static_cast<MuscleField>(o.field),
                                                 plant_.muscle_path_length(workspace, o.index),
                                                 plant_.muscle_path_speed(workspace, o.index));
                break;
        }
    }
}

}  // namespace sinew
