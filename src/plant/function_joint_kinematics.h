// Kinematics of one CustomJoint built as Simbody's function-based mobilizer (a CustomJoint that
// is not a plain pin): its cross-joint transform X_FM, hinge H_FM and hinge derivative HDot_FM
// from the joint's q and u (qdot = u), for TreeDynamics' own kinematics. Internal to src/plant.
//
// The transform is three rotations about the first three axes, applied in order (each about
// the axis as the previous rotations left it), then a translation along the last three, each
// by its TransformAxis function of at most one of the joint's coordinates. The hinge and its
// derivative follow Simbody 3.7's function-based mobilizer term by term, including two of its
// choices that a derivation from scratch would not make: H's rotation axes ignore the angles of
// constant (coordinate-free) rotations, and HDot's derivative of the second and third axes
// turns them with the angular velocity of the first mobility (second axis) and of every
// mobility but the third (third axis) rather than with the rotations before them. The results
// then equal Simbody's to rounding, which the agreement tests check.
#pragma once
#include <Simbody.h>

#include <array>

#include "model/function.h"

namespace sinew {

class FunctionJointKinematics {
  public:
    struct Axis {
        FunctionPtr function;   // null: constant 0
        int coordinate = -1;    // the joint's mobility it depends on; -1: none (a constant)
        SimTK::Vec3 direction;  // unit
    };
    FunctionJointKinematics(const std::array<Axis, 6> &axes, int num_u);

    int num_u() const { return num_u_; }

    // What positions() leaves for velocities() (per evaluation, no allocation).
    struct Cache {
        double value[6] = {}, slope[6] = {};
        SimTK::Vec3 rotation_axis[3];  // the rotation axes H uses, in F
    };
    // X_FM and the hinge columns H_FM (angular; linear, for M's origin, in F), one per mobility.
    void positions(const double *q, Cache &cache, SimTK::Transform &X_FM,
                   SimTK::SpatialVec *H_FM) const;
    // HDot_FM, one column per mobility, after positions() at the same q.
    void velocities(const double *q, const double *u, const Cache &cache,
                    const SimTK::SpatialVec *H_FM, SimTK::SpatialVec *HDot_FM) const;

  private:
    double value(int axis, const double *q) const;
    double derivative(int axis, const double *q, int order) const;

    std::array<Axis, 6> axes_;
    int num_u_ = 0;
    // A constant rotation whose angle is not zero: HDot's axes then differ from H's.
    bool constant_rotation_ = false;
};

}  // namespace sinew
