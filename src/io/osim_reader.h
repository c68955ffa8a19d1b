// Reader for OpenSim model files (.osim): the 4.0 layout (OpenSimDocument Version >= 40000,
// JointSet with frames and sockets) and the 2.x/3.x layout (Versions 20302..30516, joints
// nested in bodies). Fills a ModelSpec; every problem is a sinew::Error whose message names
// the file, line, element, its name and the offending value.
#pragma once
#include <string>

#include "model/model_spec.h"

namespace tinyxml2 {
class XMLElement;
}

namespace sinew {

// Reads and validates a model file. A child element OpenSim does not define for its element
// (a typo such as <gravty>) is a warning in ModelSpec::warnings naming file:line, the element
// and the closest known name (see osim_known_names.h); with `strict` it is an error.
ModelSpec read_osim_file(const std::string &path, bool strict = false);

// Reads and validates a model from XML text; `name_for_messages` stands for the file name in
// error messages and in ModelSpec::source_file.
ModelSpec read_osim_string(const std::string &xml, const std::string &name_for_messages,
                           bool strict = false);

// Reads the OpenSim 4.0-syntax sets that `holder` (an element of a document read from `file`)
// holds into `spec`, whose bodies, joints and coordinates are already filled (the URDF muscle
// sidecar, docs/urdf.md): <WrapObjectSet> (each wrap object names its body in <socket_frame>),
// <ForceSet> and <MarkerSet>, with frames named /bodyset/BODY, BODY or /ground. Errors name the
// file, line and element.
ModelSpec read_osim_component_sets(const tinyxml2::XMLElement *holder, const std::string &file,
                                   ModelSpec spec);

}  // namespace sinew
