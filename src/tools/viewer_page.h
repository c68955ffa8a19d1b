// The HTML and JavaScript of `sinew view`'s page, with the places where the writer puts the
// three.js, OrbitControls and the frames (internal to tools/viewer.cpp).
#pragma once
#include <string>

namespace sinew {

// The page with the markers /*SINEW_THREE_JS*/, /*SINEW_ORBIT_CONTROLS*/ and /*SINEW_DATA*/
// still in it.
std::string viewer_page_template();

}  // namespace sinew
