#include "model/model_spec.h"

namespace sinew {

std::string where_text(const SourceLocation &w) {
    if (w.file.empty()) return "";
    return w.file + (w.line > 0 ? ":" + std::to_string(w.line) : "") + ": ";
}

const char *joint_type_name(JointType type) {
    switch (type) {
        case JointType::Custom:
            return "CustomJoint";
        case JointType::Pin:
            return "PinJoint";
        case JointType::Weld:
            return "WeldJoint";
        case JointType::Slider:
            return "SliderJoint";
        case JointType::Ball:
            return "BallJoint";
        case JointType::Free:
            return "FreeJoint";
        case JointType::Planar:
            return "PlanarJoint";
        case JointType::Universal:
            return "UniversalJoint";
        case JointType::Gimbal:
            return "GimbalJoint";
    }
    return "UnknownJoint";
}

namespace {
template <class T>
int index_by_name(const std::vector<T> &items, const std::string &name) {
    for (std::size_t i = 0; i < items.size(); ++i)
        if (items[i].name == name) return static_cast<int>(i);
    return -1;
}
}  // namespace

int ModelSpec::find_body(const std::string &name) const {
    return index_by_name(bodies, name);
}
int ModelSpec::find_coordinate(const std::string &name) const {
    return index_by_name(coordinates, name);
}
int ModelSpec::find_force(const std::string &name) const {
    return index_by_name(forces, name);
}

}  // namespace sinew
