// Reads a model file of any supported format into a ModelSpec, by its extension.
#pragma once
#include <string>

#include "model/model_spec.h"

namespace sinew {

// .osim (OpenSim 2.x-4.x), .urdf (skeleton alone), .xml: a muscle sidecar (root <SinewMuscles>,
// URDF plus muscles, docs/urdf.md) or else an OpenSim model. Throws sinew::Error naming the file
// for unknown formats. `strict`: unknown elements in an .osim file are errors, not warnings
// (the load option strict=on).
ModelSpec read_model_file(const std::string &path, bool strict = false);

}  // namespace sinew
