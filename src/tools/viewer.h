// `sinew view`: a self-contained HTML viewer of a result. Sinew computes every frame at the
// result file's times (body poses, muscle paths with their wrap arcs, markers, external force
// arrows); the page (three.js, inlined) only draws them, with play, pause, scrub, speed,
// orbit/pan/zoom and a plot of any column linked to the time cursor. See docs/viewing.md.
#pragma once
#include <array>
#include <string>
#include <vector>

#include "model/model_spec.h"
#include "plant/load_options.h"

namespace sinew {

// An arrow drawn at a point fixed on a body, its force (N) read from columns of the result or
// of an extra file; an empty column name means 0.
struct ViewerArrow {
    std::string name;
    std::string body;
    Vec3d point{0, 0, 0};  // in the body frame
    std::array<std::string, 3> columns;
};

struct ViewerOptions {
    std::string results_file;  // states (.sto) or motion (.mot)
    std::string model_file;
    LoadOptions load;
    std::string output = "view.html";
    std::string geometry_dir;  // meshes; empty: the Geometry folder beside the model
    std::string three_js;      // three.min.js; empty: $SINEW_THREE_JS, then Debian's path
    std::vector<std::string> extra_files;  // more columns for the plot and the arrows
    std::vector<ViewerArrow> arrows;
    std::string title;  // default: the model's name and the results file's name
};

struct ViewerResult {
    std::string path;  // the HTML written
    int frames = 0;
    int meshes_loaded = 0;
    std::vector<std::string> missing_meshes;  // mesh files named by the model, not found
    std::vector<std::string> shape_bodies;    // bodies drawn with simple shapes
    std::string warning;                      // one line listing what was missing, or empty
};

// Where three.js is read from: `explicit_path`, else $SINEW_THREE_JS, else Debian's
// libjs-three. Throws sinew::Error naming the package when none exists.
std::string find_three_js(const std::string &explicit_path);

// Computes the frames and writes the HTML. Throws sinew::Error for bad input (files, columns,
// bodies), naming the file and the value.
ViewerResult write_viewer(const ViewerOptions &options);

// Parses --arrow's "BODY@x,y,z=COLX,COLY,COLZ" (COLY, COLZ may be empty or left out).
ViewerArrow parse_viewer_arrow(const std::string &text);

}  // namespace sinew
