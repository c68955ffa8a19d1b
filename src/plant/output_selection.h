// The outputs y of a plant: every output it offers and the selection the load option `outputs`
// made (comma-separated groups or names; default "states"). Built once by the Plant.
#pragma once
#include <string>
#include <vector>

#include "muscle/muscle_model.h"

namespace sinew {

class Plant;

// What one output of the block is.
enum class OutputKind {
    State,            // x[index]
    Excitation,       // u[index] (after clamping)
    MuscleQuantity,   // muscle `index`, field `field`
    CoordinateAccel,  // coordinate `index`'s acceleration
    MarkerPosition,   // marker `index`, component `field` (ground frame)
};
enum class MuscleField {
    TendonForce,
    Activation,
    FiberLength,
    FiberVelocity,
    NormalizedFiberLength,
    PennationAngle,
    TendonLength,
    ActiveFiberForce,
    PassiveFiberForce,
    Length,
    LengtheningSpeed
};
struct OutputSpec {
    std::string name;
    OutputKind kind = OutputKind::State;
    int index = 0;
    int field = 0;
    bool feedthrough = false;  // depends directly on u
};

// The value of `field` among a path's muscle results (or a path force's, whose tension is
// tendon_force), its path length and lengthening speed.
double muscle_field_value(const muscle::MuscleOutputs &results, MuscleField field, double length,
                          double speed);

class OutputSelection {
  public:
    OutputSelection() = default;
    // Every output of `plant` (its states, inputs, muscles, path forces and markers), and the
    // selection `list`. Throws sinew::Error naming the model file for an unknown name.
    OutputSelection(const Plant &plant, const std::string &list);

    const std::vector<OutputSpec> &selected() const { return selected_; }
    const std::vector<OutputSpec> &available() const { return available_; }
    // True when some selected output depends directly on u.
    bool feedthrough() const;
    bool has(OutputKind kind) const;

  private:
    void add_available(const Plant &plant);
    void select(const Plant &plant, const std::string &item);

    std::vector<OutputSpec> selected_, available_;
};

}  // namespace sinew
