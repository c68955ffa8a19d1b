// The power balance behind the muscle tests: without gravity the only applied forces are the
// muscles' tensions along their paths, so the rate of change of kinetic energy,
// u . (M udot + c(q, u)) with c the Coriolis and gyroscopic terms, must equal the sum over
// muscles of tension x shortening speed. Shared by the arm26 and gait-model tests.
#pragma once
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "io/storage.h"
#include "plant/instance.h"
#include "plant/plant.h"

namespace sinew::test {

struct PowerBalance {
    double worst = 0;  // largest |dKE/dt - P|, W
    double scale = 0;  // largest |P|, W
    int compared = 0;
};

// Over every `every`-th row of `states` (a forward run of `plant`), with all excitations set to
// `excitation` (they do not enter the instantaneous balance).
inline PowerBalance power_balance(const std::shared_ptr<const Plant> &plant, const Storage &states,
                                  size_t every, double excitation) {
    PowerBalance b;
    Instance inst(plant);
    std::vector<double> xdot(plant->num_states()), u(plant->num_inputs(), excitation);
    for (size_t i = 0; i < states.rows.size(); i += every) {
        const auto &row = states.rows[i];
        EXPECT_EQ(inst.derivatives(row[0], row.data() + 1, u.data(), xdot.data()), Status::Ok)
            << inst.message();
        // Realized to Velocity for Simbody's inertial forces below (Sinew's own kinematics
        // leave it unrealized); at the same arguments the load sets nothing, so the muscles'
        // results stay those of the derivatives.
        EXPECT_EQ(inst.load(row[0], row.data() + 1, u.data(), SimTK::Stage::Velocity), Status::Ok);
        const SimTK::State &s = inst.state();
        // The accelerations the host sees (xdot's speed entries), in Simbody's U order.
        const int nc = plant->num_coordinates();
        SimTK::Vector udot(s.getNU(), 0.0);
        for (int c = 0; c < nc; ++c) udot[plant->coordinate_u_index(c)] = xdot[nc + c];
        SimTK::Vector inertial;  // M udot + c with no applied forces
        plant->matter().calcResidualForceIgnoringConstraints(
            s, SimTK::Vector(s.getNU(), 0.0),
            SimTK::Vector_<SimTK::SpatialVec>(plant->matter().getNumBodies(),
                                              SimTK::SpatialVec(SimTK::Vec3(0), SimTK::Vec3(0))),
            udot, inertial);
        const double ke_rate = ~s.getU() * inertial;
        double power = 0;
        for (int m = 0; m < plant->num_muscles(); ++m)
            power += -plant->muscle_outputs(s, m).tendon_force * plant->muscle_path_speed(s, m);
        b.worst = std::max(b.worst, std::fabs(ke_rate - power));
        b.scale = std::max(b.scale, std::fabs(power));
        ++b.compared;
    }
    return b;
}

}  // namespace sinew::test
