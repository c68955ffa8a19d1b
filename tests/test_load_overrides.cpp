// The set=ELEMENT.PROPERTY=VALUE load option: overrides reach the built plant, and unknown
// elements, properties and bad values are errors naming them.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "io/model_reader.h"
#include "model/error.h"
#include "plant/load_options.h"
#include "plant/plant.h"
#include "test_support.h"

namespace {

using sinew::LoadOptions;
using sinew::Plant;

std::shared_ptr<const Plant> build(const std::string &options) {
    return Plant::build(sinew::read_model_file(sinew::test::source_path("models/arm26.osim")),
                        sinew::parse_load_options(options));
}

// The message of the error building with these options throws ("" when none).
std::string build_error(const std::string &options) {
    try {
        build(options);
    } catch (const sinew::Error &e) {
        return e.what();
    }
    return "";
}

double state_default(const Plant &plant, const std::string &name) {
    std::vector<double> x(static_cast<std::size_t>(plant.num_states()));
    plant.state_to_x(plant.default_state(), x.data());
    for (int i = 0; i < plant.num_states(); ++i)
        if (plant.state_names()[static_cast<std::size_t>(i)] == name)
            return x[static_cast<std::size_t>(i)];
    ADD_FAILURE() << "no state " << name;
    return NAN;
}

TEST(LoadOverrides, ParsesEachSetInOrder) {
    const LoadOptions o = sinew::parse_load_options(
        "set=BIClong.max_isometric_force=600; set=r_elbow_flex.default_value=0.5");
    ASSERT_EQ(o.overrides.size(), 2u);
    EXPECT_EQ(o.overrides[0].path, "BIClong.max_isometric_force");
    EXPECT_EQ(o.overrides[0].value, "600");
    EXPECT_EQ(o.overrides[1].path, "r_elbow_flex.default_value");
    EXPECT_EQ(o.overrides[1].value, "0.5");
    EXPECT_THROW(sinew::parse_load_options("set=BIClong"), sinew::Error);
    EXPECT_THROW(sinew::parse_load_options("set=BIClong.max_isometric_force="), sinew::Error);
}

TEST(LoadOverrides, ReachThePlant) {
    const auto nominal = build("");
    const auto changed =
        build("set=BIClong.max_isometric_force=600;set=r_elbow_flex.default_value=0.5");
    const int f = changed->spec().find_force("BIClong");
    ASSERT_GE(f, 0);
    EXPECT_EQ(
        changed->spec().forces[static_cast<std::size_t>(f)].properties.at("max_isometric_force"),
        "600");
    EXPECT_NE(
        nominal->spec().forces[static_cast<std::size_t>(f)].properties.at("max_isometric_force"),
        "600");
    EXPECT_EQ(state_default(*changed, "r_elbow_flex"), 0.5);
    EXPECT_NE(state_default(*nominal, "r_elbow_flex"), 0.5);
    // A body's mass and a Thelen property the file leaves at its default.
    const auto heavier = build("set=r_humerus.mass=3.5;set=TRIlong.FmaxTendonStrain=0.04");
    const int b = heavier->spec().find_body("r_humerus");
    ASSERT_GT(b, 0);
    EXPECT_EQ(heavier->spec().bodies[static_cast<std::size_t>(b)].mass, 3.5);
}

TEST(LoadOverrides, ReachTheMuscleModel) {
    // The muscle the plant built uses the new value, not the file's.
    auto fmax = [](const std::string &options) {
        const auto plant = build(options);
        for (const auto &m : plant->muscles())
            if (m.model->name() == "BIClong") return m.model->max_isometric_force();
        ADD_FAILURE() << "no muscle BIClong";
        return 0.0;
    };
    EXPECT_EQ(fmax("set=BIClong.max_isometric_force=1234.5"), 1234.5);
    EXPECT_NE(fmax(""), 1234.5);
}

TEST(LoadOverrides, UnknownNamesAndBadValuesAreNamed) {
    std::string e = build_error("set=BIClonx.max_isometric_force=600");
    EXPECT_NE(e.find("BIClonx"), std::string::npos) << e;
    EXPECT_NE(e.find("no force, coordinate or body"), std::string::npos) << e;

    e = build_error("set=BIClong.max_isometric_forc=600");
    EXPECT_NE(e.find("max_isometric_forc'"), std::string::npos) << e;
    EXPECT_NE(e.find("BIClong"), std::string::npos) << e;

    e = build_error("set=BIClong.max_isometric_force=lots");
    EXPECT_NE(e.find("'lots' is not a finite number"), std::string::npos) << e;

    e = build_error("set=r_elbow_flex.default_valu=0.5");
    EXPECT_NE(e.find("default_valu'"), std::string::npos) << e;

    e = build_error("set=r_elbow_flex.locked=maybe");
    EXPECT_NE(e.find("true or false"), std::string::npos) << e;

    e = build_error("set=r_humerus.mass=-2");
    EXPECT_NE(e.find("mass must be > 0"), std::string::npos) << e;

    // A number the muscle model refuses: the build names the muscle and the property.
    e = build_error("set=BIClong.max_isometric_force=-5");
    EXPECT_NE(e.find("BIClong"), std::string::npos) << e;
    EXPECT_NE(e.find("max_isometric_force"), std::string::npos) << e;
}

}  // namespace
