#include "plant/output_selection.h"

#include <sstream>

#include "model/error.h"
#include "plant/plant.h"

namespace sinew {

double muscle_field_value(const muscle::MuscleOutputs &mo, MuscleField field, double length,
                          double speed) {
    switch (field) {
        case MuscleField::TendonForce:
            return mo.tendon_force;
        case MuscleField::Activation:
            return mo.activation;
        case MuscleField::FiberLength:
            return mo.fiber_length;
        case MuscleField::FiberVelocity:
            return mo.fiber_velocity;
        case MuscleField::NormalizedFiberLength:
            return mo.normalized_fiber_length;
        case MuscleField::PennationAngle:
            return mo.pennation_angle;
        case MuscleField::TendonLength:
            return mo.tendon_length;
        case MuscleField::ActiveFiberForce:
            return mo.active_fiber_force;
        case MuscleField::PassiveFiberForce:
            return mo.passive_fiber_force;
        case MuscleField::Length:
            return length;
        case MuscleField::LengtheningSpeed:
            return speed;
    }
    return 0.0;
}

OutputSelection::OutputSelection(const Plant &plant, const std::string &list) {
    add_available(plant);
    std::stringstream items(list.empty() ? "states" : list);
    std::string item;
    while (std::getline(items, item, ',')) {
        while (!item.empty() && item.front() == ' ') item.erase(item.begin());
        while (!item.empty() && item.back() == ' ') item.pop_back();
        if (!item.empty()) select(plant, item);
    }
}

void OutputSelection::add_available(const Plant &plant) {
    const ModelSpec &spec = plant.spec();
    for (int i = 0; i < plant.num_states(); ++i)
        available_.push_back({plant.state_names()[i], OutputKind::State, i, 0, false});
    for (int c = 0; c < plant.num_coordinates(); ++c)
        available_.push_back(
            {spec.coordinates[c].name + ".acceleration", OutputKind::CoordinateAccel, c, 0, false});
    static const struct {
        const char *suffix;
        MuscleField field;
    } fields[] = {{"tendon_force", MuscleField::TendonForce},
                  {"fiber_velocity", MuscleField::FiberVelocity},
                  {"normalized_fiber_length", MuscleField::NormalizedFiberLength},
                  {"pennation_angle", MuscleField::PennationAngle},
                  {"tendon_length", MuscleField::TendonLength},
                  {"active_fiber_force", MuscleField::ActiveFiberForce},
                  {"passive_fiber_force", MuscleField::PassiveFiberForce},
                  {"length", MuscleField::Length},
                  {"lengthening_speed", MuscleField::LengtheningSpeed}};
    for (int m = 0; m < plant.num_muscles(); ++m) {
        const Plant::MuscleEntry &muscle = plant.muscles()[m];
        available_.push_back(
            {muscle.model->name() + ".excitation", OutputKind::Excitation, muscle.input, 0, true});
        for (const auto &f : fields)
            available_.push_back({muscle.model->name() + "." + f.suffix, OutputKind::MuscleQuantity,
                                  m, static_cast<int>(f.field), false});
    }
    for (const auto &a : plant.actuators())
        available_.push_back(
            {a.model->name() + ".control", OutputKind::Excitation, a.input, 0, true});
    for (int j = 0; j < plant.num_path_forces(); ++j) {
        const Plant::PathForceEntry &p = plant.path_forces()[j];
        const std::string &name = spec.forces[p.force_index].name;
        const int k = plant.num_muscles() + j;  // its workspace index
        if (p.input >= 0)
            available_.push_back({name + ".control", OutputKind::Excitation, p.input, 0, true});
        available_.push_back({name + ".tension", OutputKind::MuscleQuantity, k,
                              static_cast<int>(MuscleField::TendonForce), p.input >= 0});
        available_.push_back({name + ".length", OutputKind::MuscleQuantity, k,
                              static_cast<int>(MuscleField::Length), false});
        available_.push_back({name + ".lengthening_speed", OutputKind::MuscleQuantity, k,
                              static_cast<int>(MuscleField::LengtheningSpeed), false});
    }
    for (size_t k = 0; k < spec.markers.size(); ++k)
        for (int axis = 0; axis < 3; ++axis)
            available_.push_back({spec.markers[k].name + "." + "xyz"[axis],
                                  OutputKind::MarkerPosition, static_cast<int>(k), axis, false});
}

void OutputSelection::select(const Plant &plant, const std::string &item) {
    const int nc = plant.num_coordinates();
    auto add_suffix = [&](const std::string &suffix) {
        for (const auto &o : available_)
            if (o.name.size() > suffix.size() &&
                o.name.compare(o.name.size() - suffix.size(), suffix.size(), suffix) == 0)
                selected_.push_back(o);
    };
    static const struct {
        const char *group, *suffix;
    } suffix_groups[] = {{"activations", ".activation"},
                         {"fiber_lengths", ".fiber_length"},
                         {"muscle_forces", ".tendon_force"},
                         {"excitations", ".excitation"},
                         {"accelerations", ".acceleration"}};
    if (item == "states") {
        for (int i = 0; i < plant.num_states(); ++i) selected_.push_back(available_[i]);
        return;
    }
    if (item == "coordinates" || item == "speeds") {
        const int first = item == "coordinates" ? 0 : nc;
        for (int i = 0; i < nc; ++i) selected_.push_back(available_[first + i]);
        return;
    }
    for (const auto &g : suffix_groups)
        if (item == g.group) {
            add_suffix(g.suffix);
            return;
        }
    bool found = false;
    for (const auto &o : available_)
        if (o.name == item) {
            selected_.push_back(o);
            found = true;
        }
    if (!found)
        throw Error(plant.spec().source_file + ": output '" + item +
                    "' is not an output of this model (see `sinew info`)");
}

bool OutputSelection::feedthrough() const {
    for (const auto &o : selected_)
        if (o.feedthrough) return true;
    return false;
}

bool OutputSelection::has(OutputKind kind) const {
    for (const auto &o : selected_)
        if (o.kind == kind) return true;
    return false;
}

}  // namespace sinew
