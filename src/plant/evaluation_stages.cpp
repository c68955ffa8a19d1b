#include "plant/evaluation_stages.h"

#include "plant/evaluation.h"
#include "plant/plant.h"

namespace sinew {

void EvaluationStages::make_data(StageData &d) const {
    d.xdot.assign(plant_.num_states(), 0.0);
}

void SimbodyStages::load(const EvaluationCache &point, unsigned changed, StageData &d) const {
    const StateLayout &layout = plant_.layout();
    const int nc = plant_.num_coordinates();
    if (changed & (kTime | kCoordinates)) {
        d.state.setTime(point.t());
        layout.x_to_state(point.x(), d.state);
    } else if (changed & kSpeeds) {
        layout.x_tail_to_state(point.x(), nc, d.state);
    } else if (changed & kMuscleStates) {
        layout.x_tail_to_state(point.x(), 2 * nc, d.state);
    }
    if ((changed & kInputs) && plant_.num_inputs() > 0) plant_.set_excitations(d.state, point.u());
}

void SimbodyStages::positions(const EvaluationCache &, StageData &d) const {
    plant_.system().realize(d.state, SimTK::Stage::Position);
}

void SimbodyStages::velocities(const EvaluationCache &, StageData &d) const {
    plant_.system().realize(d.state, SimTK::Stage::Velocity);
}

void SimbodyStages::muscles_and_forces(const EvaluationCache &, StageData &d) const {
    plant_.system().realize(d.state, SimTK::Stage::Dynamics);
}

void SimbodyStages::accelerations(const EvaluationCache &, StageData &d) const {
    plant_.system().realize(d.state, SimTK::Stage::Acceleration);
    plant_.layout().ydot_to_xdot(d.state, d.xdot.data());
}

void SimbodyStages::realize_state(const EvaluationCache &, SimTK::Stage stage, StageData &d) const {
    plant_.system().realize(d.state, stage);
}

}  // namespace sinew
