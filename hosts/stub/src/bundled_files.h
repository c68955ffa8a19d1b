// Files that ship with Sinew (models/...), found from the running program rather than the
// working directory, so that defaults work from any folder.
#pragma once
#include <string>

namespace sinew::stub {

// The path of a bundled file, e.g. bundled_file("models/arm26.osim"): the first that exists of
// $SINEW_DATA_DIR/<relative>, <executable's folder>/../share/sinew/<relative> (an installed
// tree) and <source tree>/<relative> (a build tree). When none exists, the last candidate, so
// that the error names a real place.
std::string bundled_file(const std::string &relative);

// <executable's folder>/<relative> when that file exists, else "".
std::string beside_executable(const std::string &relative);

}  // namespace sinew::stub
