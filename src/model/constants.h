// Mathematical constants shared by every module (one definition, so that they agree bit for bit).
#pragma once

namespace sinew {

// pi to double precision (the same value as SimTK::Pi and M_PI).
constexpr double kPi = 3.14159265358979323846;

}  // namespace sinew
