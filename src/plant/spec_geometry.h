// ModelSpec geometry (plain arrays) as Simbody values, for the plant's builders.
#pragma once
#include <SimTKcommon.h>

#include "model/model_spec.h"

namespace sinew {

inline SimTK::Vec3 to_vec3(const Vec3d &v) {
    return SimTK::Vec3(v[0], v[1], v[2]);
}

// OpenSim placements: translation, then body-fixed X-Y-Z rotation.
inline SimTK::Transform to_transform(const Placement &p) {
    const SimTK::Rotation R(SimTK::BodyRotationSequence, p.xyz_body_rotation[0], SimTK::XAxis,
                            p.xyz_body_rotation[1], SimTK::YAxis, p.xyz_body_rotation[2],
                            SimTK::ZAxis);
    return SimTK::Transform(R, to_vec3(p.translation));
}

}  // namespace sinew
