#include "plant/tree_stages.h"

#include "model/error.h"
#include "plant/evaluation.h"
#include "plant/muscle_force.h"
#include "plant/plant.h"
#include "plant/spec_geometry.h"

namespace sinew {

namespace {

// Own kinematics need every force to be one that takes poses and velocities from them:
// gravity, and the muscle force (with external loads and actuators).
bool forces_take_own_kinematics(const Plant &plant) {
    const int own_forces =
        (plant.gravity_force_index() >= 0 ? 1 : 0) + (plant.muscle_force_index() >= 0 ? 1 : 0);
    return plant.force_subsystem().getNumForces() == own_forces;
}

}  // namespace

std::unique_ptr<const EvaluationStages> make_evaluation_stages(const Plant &plant,
                                                               const SimTK::State &model_state) {
    // Contact forces read the contact subsystem's Dynamics-stage cache: those plants take
    // Simbody's realize, as those with a constraint the own equations do not cover do.
    const LoadOptions &options = plant.options();
    std::unique_ptr<const OwnConstraints> constraints;
    if (!options.direct_dynamics || plant.system().hasContactSubsystem() ||
        !make_own_constraints(plant, constraints))
        return std::make_unique<SimbodyStages>(plant);
    auto tree = std::make_unique<TreeDynamics>(plant.matter(), model_state, plant.function_joints(),
                                               plant.motion_bodies());
    if (options.own_kinematics && tree->own_kinematics() && forces_take_own_kinematics(plant))
        return std::make_unique<OwnTreeStages>(plant, std::move(tree), std::move(constraints),
                                               model_state);
    return std::make_unique<TreeStages>(plant, std::move(tree), std::move(constraints),
                                        model_state);
}

// ---- TreeStages -----------------------------------------------------------------------------

TreeStages::TreeStages(const Plant &plant, std::unique_ptr<TreeDynamics> tree,
                       std::unique_ptr<const OwnConstraints> constraints,
                       const SimTK::State &model_state)
    : SimbodyStages(plant), tree_(std::move(tree)), constraints_(std::move(constraints)) {
    const auto &matter = plant.matter();
    body_weight_.assign(matter.getNumBodies(), SimTK::Vec3(0));
    body_mass_center_.assign(matter.getNumBodies(), SimTK::Vec3(0));
    for (int b = 1; b < matter.getNumBodies(); ++b) {
        const SimTK::MassProperties &mp = matter.getMobilizedBody(SimTK::MobilizedBodyIndex(b))
                                              .getBodyMassProperties(model_state);
        body_weight_[b] = mp.getMass() * to_vec3(plant.spec().gravity);
        body_mass_center_[b] = mp.getMassCenter();
    }
}

void TreeStages::make_data(StageData &d) const {
    EvaluationStages::make_data(d);
    const int nb = plant_.matter().getNumBodies(), nu = d.state.getNU();
    d.body_forces.resize(nb);
    d.body_one.resize(nb);
    d.particles.resize(plant_.matter().getNumParticles());
    d.mobility_forces.resize(nu);
    d.mobility_one.resize(nu);
    d.udot.assign(nu, 0.0);
    d.q.assign(d.state.getNQ(), 0.0);
    d.u.assign(nu, 0.0);
    tree_->make_scratch(d.tree);
    if (constraints_) constraints_->make_scratch(*tree_, nu, d.constraints);
}

// Contiguous data through pointers: each Vector element access is an out-of-line call.
void TreeStages::clear_forces(StageData &d) {
    const int nb = d.body_forces.size(), nu = d.mobility_forces.size();
    SimTK::SpatialVec *body = nb > 0 ? &d.body_forces[0] : nullptr;
    double *mobility = nu > 0 ? &d.mobility_forces[0] : nullptr;
    for (int b = 0; b < nb; ++b) body[b] = SimTK::SpatialVec(SimTK::Vec3(0), SimTK::Vec3(0));
    for (int i = 0; i < nu; ++i) mobility[i] = 0.0;
}

void TreeStages::add_gravity(const SimTK::Transform *X_GB, StageData &d) const {
    const int nb = d.body_forces.size();
    SimTK::SpatialVec *body = nb > 0 ? &d.body_forces[0] : nullptr;
    for (int b = 1; b < nb; ++b) {
        const SimTK::Vec3 r = X_GB[b].R() * body_mass_center_[b];
        body[b] += SimTK::SpatialVec(r % body_weight_[b], body_weight_[b]);
    }
}

void TreeStages::throw_singular(int mobilized_body, double t) const {
    std::string name = "#" + std::to_string(mobilized_body);
    const int nb = static_cast<int>(plant_.spec().bodies.size());
    for (int b = 0; b < nb; ++b)
        if (plant_.body_mobod(b) == mobilized_body) name = "'" + plant_.spec().bodies[b].name + "'";
    throw DiscardError("body " + name +
                       " makes the mass matrix singular at t = " + std::to_string(t) +
                       " (it has no mass or inertia for its joint to move): the model cannot "
                       "be evaluated here");
}

void TreeStages::muscles_and_forces(const EvaluationCache &, StageData &d) const {
    const SimTK::State &s = d.state;
    const int nb = d.body_forces.size(), nu = d.mobility_forces.size();
    clear_forces(d);
    tree_->load_poses(s, d.tree);
    // The muscle force adds to what is there; the others write their own arrays.
    const SimTK::GeneralForceSubsystem &forces = plant_.force_subsystem();
    for (int f = 0; f < forces.getNumForces(); ++f) {
        const SimTK::Force &force = forces.getForce(SimTK::ForceIndex(f));
        if (force.isDisabled(s)) continue;
        if (f == plant_.muscle_force_index()) {
            plant_.muscle_force()->calcForce(s, d.body_forces, d.particles, d.mobility_forces);
        } else if (f == plant_.gravity_force_index()) {
            add_gravity(d.tree.pose.data(), d);
        } else {
            force.calcForceContribution(s, d.body_one, d.particles, d.mobility_one);
            SimTK::SpatialVec *body = nb > 0 ? &d.body_forces[0] : nullptr;
            double *mobility = nu > 0 ? &d.mobility_forces[0] : nullptr;
            const SimTK::SpatialVec *body_one = nb > 0 ? &d.body_one[0] : nullptr;
            const double *mobility_one = nu > 0 ? &d.mobility_one[0] : nullptr;
            for (int b = 0; b < nb; ++b) body[b] += body_one[b];
            for (int i = 0; i < nu; ++i) mobility[i] += mobility_one[i];
        }
    }
}

void TreeStages::accelerations(const EvaluationCache &, StageData &d) const {
    const SimTK::State &s = d.state;
    const int nb = d.body_forces.size(), nu = d.mobility_forces.size();
    const SimTK::SpatialVec *body = nb > 0 ? &d.body_forces[0] : nullptr;
    const double *mobility = nu > 0 ? &d.mobility_forces[0] : nullptr;
    prescribe_accelerations(s.getTime(), d);
    if (const int singular = tree_->accelerations(s, body, mobility, d.tree, d.udot.data()))
        throw_singular(singular, s.getTime());
    if (constraints_) {
        tree_->load_velocities(s, d.tree);
        const double *q = s.getNQ() > 0 ? &s.getQ()[0] : nullptr;
        const double *u = nu > 0 ? &s.getU()[0] : nullptr;
        constrain_accelerations(s.getTime(), q, u, d);
    }
    const int nq = s.getNQ();
    const SimTK::Vector &qdot_v = s.getQDot();
    const SimTK::Vector &zdot_v = s.updZDot();  // written by the muscle force
    const double *qdot = qdot_v.size() > 0 ? &qdot_v[0] : nullptr;
    const double *zdot = zdot_v.size() > 0 ? &zdot_v[0] : nullptr;
    const StateLayout &layout = plant_.layout();
    for (int i = 0; i < layout.size(); ++i) {
        const int y = layout.y_index(i);
        d.xdot[i] = y < nq ? qdot[y] : y < nq + nu ? d.udot[y - nq] : zdot[y - nq - nu];
    }
}

// ---- OwnTreeStages --------------------------------------------------------------------------

void OwnTreeStages::load(const EvaluationCache &, unsigned changed, StageData &d) const {
    if (changed) d.state_holds_point = false;
    // The evaluation keeps its muscle results in the State's workspace (Instance stage).
    if (d.state.getSystemStage() < SimTK::Stage::Instance)
        plant_.system().realize(d.state, SimTK::Stage::Instance);
}

void OwnTreeStages::positions(const EvaluationCache &point, StageData &d) const {
    for (int c = 0; c < plant_.num_coordinates(); ++c)
        d.q[plant_.coordinate_q_index(c)] = point.x()[c];
    tree_->positions(d.q.data(), d.tree);
}

void OwnTreeStages::velocities(const EvaluationCache &point, StageData &d) const {
    const int nc = plant_.num_coordinates();
    for (int c = 0; c < nc; ++c) d.u[plant_.coordinate_u_index(c)] = point.x()[nc + c];
    tree_->velocities(d.q.data(), d.u.data(), d.tree);
}

// The plant's only forces (make_evaluation_stages allows own kinematics with no others);
// Sinew never disables a force.
void OwnTreeStages::muscles_and_forces(const EvaluationCache &point, StageData &d) const {
    clear_forces(d);
    if (plant_.gravity_force_index() >= 0) add_gravity(d.tree.pose.data(), d);
    if (const MuscleForceImpl *muscle_force = plant_.muscle_force()) {
        if (d.paths_from_state) muscle_force->workspace(d.state).paths_current = false;
        d.paths_from_state = false;
        const int nc = plant_.num_coordinates();
        MuscleForceImpl::Arguments args;
        args.time = point.t();
        args.q = point.x();
        args.qdot = point.x() + nc;  // pins and sliders
        args.z = point.x() + 2 * nc;
        args.zdot = d.xdot.data() + 2 * nc;
        args.input = point.u();
        muscle_force->calc_force_given(d.state, args, d.tree.pose.data(), d.tree.velocity.data(),
                                       d.body_forces, d.mobility_forces);
    }
}

void OwnTreeStages::accelerations(const EvaluationCache &point, StageData &d) const {
    const int nb = d.body_forces.size(), nu = d.mobility_forces.size();
    const SimTK::SpatialVec *body = nb > 0 ? &d.body_forces[0] : nullptr;
    const double *mobility = nu > 0 ? &d.mobility_forces[0] : nullptr;
    prescribe_accelerations(point.t(), d);
    if (const int singular = tree_->accelerations(body, mobility, d.tree, d.udot.data()))
        throw_singular(singular, point.t());
    constrain_accelerations(point.t(), d.q.data(), d.u.data(), d);
    const int nc = plant_.num_coordinates();
    for (int c = 0; c < nc; ++c) {
        d.xdot[c] = point.x()[nc + c];
        d.xdot[nc + c] = d.udot[plant_.coordinate_u_index(c)];
    }
}

void OwnTreeStages::realize_state(const EvaluationCache &point, SimTK::Stage stage,
                                  StageData &d) const {
    if (!d.state_holds_point) {
        d.state.setTime(point.t());
        plant_.layout().x_to_state(point.x(), d.state);
        if (plant_.num_inputs() > 0) plant_.set_excitations(d.state, point.u());
        d.state_holds_point = true;
    }
    // Its users (equilibrium, moment arms, Simbody's own Dynamics stage) compute paths there.
    if (stage >= SimTK::Stage::Position) d.paths_from_state = true;
    plant_.system().realize(d.state, stage);
}

}  // namespace sinew
