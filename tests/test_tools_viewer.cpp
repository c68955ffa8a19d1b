// The viewer writer as a library: meshes found as OpenSim finds them (a Geometry folder beside
// the model, or --geometry), missing ones listed once, bodies without a mesh drawn as shapes,
// and the page self-contained (the given three.js inlined, no network reference).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "model/error.h"
#include "test_support.h"
#include "tools/forward_tool.h"
#include "tools/viewer.h"

namespace {

namespace fs = std::filesystem;

std::string read(const std::string &path) {
    std::ifstream in(path);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

// A small ASCII mesh: one triangle.
const char *kTriangle =
    "<VTKFile type=\"PolyData\"><PolyData><Piece NumberOfPoints=\"3\" NumberOfPolys=\"1\">"
    "<Points><DataArray type=\"Float32\" NumberOfComponents=\"3\" format=\"ascii\">"
    "0 0 0 0.01 0 0 0 -0.2 0</DataArray></Points><Polys>"
    "<DataArray type=\"Int32\" Name=\"connectivity\">0 1 2</DataArray>"
    "<DataArray type=\"Int32\" Name=\"offsets\">3</DataArray></Polys></Piece></PolyData>"
    "</VTKFile>";

struct Fixture {
    std::string dir, model, states, three;
};

// arm26 with two meshes on the humerus (one present, one absent), in a scratch folder.
Fixture make_fixture(const std::string &name, bool geometry_beside) {
    Fixture f;
    f.dir = sinew::test::scratch_dir("viewer_" + name);
    std::string osim = read(sinew::test::source_path("models/arm26.osim"));
    const std::string body = "<Body name=\"r_humerus\">";
    osim.replace(osim.find(body), body.size(),
                 body +
                     "<attached_geometry><Mesh name=\"g1\"><mesh_file>tri.vtp</mesh_file>"
                     "<scale_factors>1 2 1</scale_factors></Mesh><Mesh name=\"g2\">"
                     "<mesh_file>absent.vtp</mesh_file></Mesh></attached_geometry>");
    f.model = sinew::test::write_scratch_file(f.dir, "arm26_meshes.osim", osim);
    const std::string mesh_dir = geometry_beside ? f.dir + "/Geometry" : f.dir + "/meshes";
    fs::create_directories(mesh_dir);
    sinew::test::write_scratch_file(mesh_dir, "tri.vtp", kTriangle);
    f.three = sinew::test::write_scratch_file(f.dir, "three_stub.js", "var THREE_STUB_MARKER = 1;");
    sinew::ForwardOptions o;
    o.model_file = sinew::test::source_path("models/arm26.osim");
    o.final_time = 0.05;
    o.report_interval = 0.01;
    o.results_directory = f.dir;
    o.name = "run";
    o.quiet = true;
    EXPECT_TRUE(sinew::run_forward(o).ok);
    f.states = f.dir + "/run_states.sto";
    return f;
}

TEST(Viewer, FindsMeshesBesideTheModelAndListsTheMissing) {
    Fixture f = make_fixture("beside", true);
    sinew::ViewerOptions o;
    o.results_file = f.states;
    o.model_file = f.model;
    o.three_js = f.three;
    o.output = f.dir + "/view.html";
    sinew::ViewerResult r = sinew::write_viewer(o);
    EXPECT_EQ(r.frames, 6);
    EXPECT_EQ(r.meshes_loaded, 1);
    ASSERT_EQ(r.missing_meshes, std::vector<std::string>{"absent.vtp"});
    // The humerus has a mesh; the other bodies are drawn as shapes.
    EXPECT_EQ(r.shape_bodies, (std::vector<std::string>{"base", "r_ulna_radius_hand"}));
    EXPECT_NE(r.warning.find("absent.vtp"), std::string::npos) << r.warning;
    const std::string page = read(o.output);
    EXPECT_NE(page.find("var THREE_STUB_MARKER = 1;"), std::string::npos);
    EXPECT_NE(page.find("\"name\":\"tri.vtp\""), std::string::npos);
    EXPECT_EQ(page.find("http://"), std::string::npos);
    EXPECT_EQ(page.find("https://"), std::string::npos);
    EXPECT_EQ(page.find("/*SINEW_DATA*/"), std::string::npos);
}

TEST(Viewer, GeometryOptionNamesTheMeshFolder) {
    Fixture f = make_fixture("option", false);
    sinew::ViewerOptions o;
    o.results_file = f.states;
    o.model_file = f.model;
    o.three_js = f.three;
    o.output = f.dir + "/view.html";
    EXPECT_EQ(sinew::write_viewer(o).meshes_loaded, 0);  // not beside the model
    o.geometry_dir = f.dir + "/meshes";
    EXPECT_EQ(sinew::write_viewer(o).meshes_loaded, 1);
}

TEST(Viewer, BadInputsNameTheProblem) {
    Fixture f = make_fixture("bad", true);
    sinew::ViewerOptions o;
    o.results_file = f.states;
    o.model_file = f.model;
    o.three_js = f.dir + "/no_three.js";
    o.output = f.dir + "/view.html";
    try {
        sinew::write_viewer(o);
        ADD_FAILURE() << "no error for a missing three.js";
    } catch (const sinew::Error &e) {
        EXPECT_NE(std::string(e.what()).find("no_three.js"), std::string::npos) << e.what();
    }
    o.three_js = f.three;
    o.arrows.push_back(sinew::parse_viewer_arrow("r_humerus@0,0,0=no_such_column"));
    try {
        sinew::write_viewer(o);
        ADD_FAILURE() << "no error for a missing column";
    } catch (const sinew::Error &e) {
        EXPECT_NE(std::string(e.what()).find("no_such_column"), std::string::npos) << e.what();
    }
    for (const char *bad : {"r_humerus", "r_humerus@0,0=x", "r_humerus@0,0,z=x", "@1,2,3=x",
                            "r_humerus@1,2,3=a,b,c,d"})
        EXPECT_THROW(sinew::parse_viewer_arrow(bad), sinew::Error) << bad;
    const sinew::ViewerArrow a = sinew::parse_viewer_arrow("pole@0,0.15,0=fx,,fz");
    EXPECT_EQ(a.body, "pole");
    EXPECT_EQ(a.point[1], 0.15);
    EXPECT_EQ(a.columns[0], "fx");
    EXPECT_EQ(a.columns[1], "");
    EXPECT_EQ(a.columns[2], "fz");
}

}  // namespace
