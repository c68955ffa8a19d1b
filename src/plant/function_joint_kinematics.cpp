// Cross-joint kinematics of function-based CustomJoints; see function_joint_kinematics.h.
#include "plant/function_joint_kinematics.h"

namespace sinew {

using SimTK::Rotation;
using SimTK::SpatialVec;
using SimTK::UnitVec3;
using SimTK::Vec3;

FunctionJointKinematics::FunctionJointKinematics(const std::array<Axis, 6> &axes, int num_u)
    : axes_(axes), num_u_(num_u) {
    for (int i = 0; i < 3; ++i)
        if (axes_[i].coordinate < 0 && value(i, nullptr) != 0.0) constant_rotation_ = true;
}

double FunctionJointKinematics::value(int axis, const double *q) const {
    const Axis &a = axes_[axis];
    if (!a.function) return 0.0;
    return a.function->value(a.coordinate >= 0 ? q[a.coordinate] : 0.0);
}

double FunctionJointKinematics::derivative(int axis, const double *q, int order) const {
    const Axis &a = axes_[axis];
    if (!a.function || a.coordinate < 0) return 0.0;
    return a.function->derivative(q[a.coordinate], order);
}

namespace {

// The rotation by `angle` about a unit axis, as Simbody builds it.
Rotation turn(double angle, const Vec3 &axis) {
    return Rotation(angle, UnitVec3(axis, true));
}

// The three rotation axes after the rotations before each: a0, R(a0) a1, R(a0) R(a1) a2.
void rotated_axes(const double angle[3], const Vec3 axis[3], Vec3 out[3]) {
    const Rotation R1 = turn(angle[0], axis[0]);
    const Rotation R2 = R1 * turn(angle[1], axis[1]);
    out[0] = axis[0];
    out[1] = R1 * axis[1];
    out[2] = R2 * axis[2];
}

}  // namespace

void FunctionJointKinematics::positions(const double *q, Cache &cache, SimTK::Transform &X_FM,
                                        SpatialVec *H_FM) const {
    for (int i = 0; i < 6; ++i) {
        cache.value[i] = value(i, q);
        cache.slope[i] = derivative(i, q, 1);
    }
    const Rotation R1 = turn(cache.value[0], axes_[0].direction);
    const Rotation R2 = R1 * turn(cache.value[1], axes_[1].direction);
    X_FM =
        SimTK::Transform(R2 * turn(cache.value[2], axes_[2].direction),
                         cache.value[3] * axes_[3].direction + cache.value[4] * axes_[4].direction +
                             cache.value[5] * axes_[5].direction);
    const Vec3 axis[3] = {axes_[0].direction, axes_[1].direction, axes_[2].direction};
    if (constant_rotation_) {  // H's axes as Simbody's: constant rotations count as zero
        double angle[3];
        for (int i = 0; i < 3; ++i) angle[i] = axes_[i].coordinate >= 0 ? cache.value[i] : 0.0;
        rotated_axes(angle, axis, cache.rotation_axis);
    } else {
        cache.rotation_axis[0] = axis[0];
        cache.rotation_axis[1] = R1 * axis[1];
        cache.rotation_axis[2] = R2 * axis[2];
    }
    for (int j = 0; j < num_u_; ++j) {
        double s[6];
        for (int i = 0; i < 6; ++i) s[i] = axes_[i].coordinate == j ? cache.slope[i] : 0.0;
        const Vec3 *W = cache.rotation_axis;
        H_FM[j] = SpatialVec(
            W[0] * s[0] + W[1] * s[1] + W[2] * s[2],
            axes_[3].direction * s[3] + axes_[4].direction * s[4] + axes_[5].direction * s[5]);
    }
}

void FunctionJointKinematics::velocities(const double *q, const double *u, const Cache &cache,
                                         const SpatialVec *H_FM, SpatialVec *HDot_FM) const {
    Vec3 W[3];
    if (constant_rotation_) {
        const Vec3 axis[3] = {axes_[0].direction, axes_[1].direction, axes_[2].direction};
        rotated_axes(cache.value, axis, W);
    } else {
        for (int i = 0; i < 3; ++i) W[i] = cache.rotation_axis[i];
    }
    // The angular velocities Simbody turns the second and third axes with (see the header).
    Vec3 first(0), but_third(0);
    for (int k = 0; k < num_u_; ++k) {
        if (k == 0) first = H_FM[0][0] * u[0];
        if (k != 2) but_third += H_FM[k][0] * u[k];
    }
    const Vec3 W_dot[3] = {Vec3(0), first % W[1], but_third % W[2]};
    double curvature[6];  // f'' u of each axis's coordinate
    for (int i = 0; i < 6; ++i)
        curvature[i] = axes_[i].coordinate >= 0 ? derivative(i, q, 2) * u[axes_[i].coordinate] : 0;
    for (int j = 0; j < num_u_; ++j) {
        double s[3], c[6];
        for (int i = 0; i < 6; ++i) {
            const bool mine = axes_[i].coordinate == j;
            if (i < 3) s[i] = mine ? cache.slope[i] : 0.0;
            c[i] = mine ? curvature[i] : 0.0;
        }
        HDot_FM[j] = SpatialVec(
            W_dot[0] * s[0] + W_dot[1] * s[1] + W_dot[2] * s[2] + W[0] * c[0] + W[1] * c[1] +
                W[2] * c[2],
            axes_[3].direction * c[3] + axes_[4].direction * c[4] + axes_[5].direction * c[5]);
    }
}

}  // namespace sinew
