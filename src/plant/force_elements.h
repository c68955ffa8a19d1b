// Force elements other than muscles: actuators driven by one control each (CoordinateActuator,
// PointActuator, TorqueActuator) and passive elements (SpringGeneralizedForce,
// CoordinateLimitForce, ExpressionBasedCoordinateForce, PointToPointSpring, BushingForce,
// HuntCrossleyForce on ContactSphere / ContactHalfSpace), as OpenSim defines them.
#pragma once
#include <Simbody.h>

#include <memory>
#include <string>
#include <vector>

#include "model/model_spec.h"

namespace sinew {

// What a force element needs of the plant being built: bodies as Simbody mobilized bodies and
// coordinates as Simbody Q and U indices.
struct ForceBuildContext {
    const ModelSpec &spec;
    SimTK::MultibodySystem &system;
    SimTK::SimbodyMatterSubsystem &matter;
    SimTK::GeneralForceSubsystem &forces;
    const std::vector<SimTK::MobilizedBodyIndex> &body_mobod;  // by ModelSpec body
    const std::vector<int> &coordinate_q, &coordinate_u;       // by ModelSpec coordinate
};

// An actuator with one control: its tension (force or torque) is optimal_force * control.
class Actuator {
  public:
    virtual ~Actuator() = default;
    const std::string &name() const { return name_; }
    const std::string &type() const { return type_; }
    double optimal_force() const { return optimal_force_; }
    // OpenSim's min_control / max_control (informative: OpenSim's actuators do not clamp).
    double min_control() const { return min_control_; }
    double max_control() const { return max_control_; }
    // Applies the actuator's load for `control` with the bodies at poses X_GB (by ModelSpec
    // body: Simbody's, or Sinew's own kinematics). Does not allocate.
    virtual void apply(const SimTK::Transform *X_GB, double control,
                       SimTK::Vector_<SimTK::SpatialVec> &body_forces,
                       SimTK::Vector &mobility_forces) const = 0;

  protected:
    std::string name_, type_;
    double optimal_force_ = 1.0;
    double min_control_ = -SimTK::Infinity, max_control_ = SimTK::Infinity;
};
using ActuatorPtr = std::shared_ptr<const Actuator>;

// True for the actuator classes make_actuator builds.
bool is_actuator_type(const std::string &type);
// Builds an actuator; throws sinew::Error naming file, line, element and value.
ActuatorPtr make_actuator(const ForceSpec &fs, const ForceBuildContext &ctx);

// True for the passive force classes add_passive_force builds.
bool is_passive_force_type(const std::string &type);
// Adds a passive force element to ctx.forces (and contact geometry to the system's contact
// subsystem). Throws sinew::Error naming file, line, element and value.
void add_passive_force(const ForceSpec &fs, const ForceBuildContext &ctx);

// The tension of a path force other than a muscle, as OpenSim defines it:
//  - PathActuator: optimal_force * control (the control is an input, not bounded);
//  - PathSpring: stiffness * stretch * (1 + dissipation * lengthening speed), where the stretch
//    max(0, length - resting_length) is never negative (a slack spring pulls with 0). As in
//    OpenSim the tension itself is not clamped: it would turn negative only when shortening
//    faster than 1 / dissipation.
// The plant applies it along the force's GeometryPath as it does a muscle's tension.
struct PathForceLaw {
    enum class Kind { Actuator, Spring };
    Kind kind = Kind::Actuator;
    double optimal_force = 1.0;                                            // PathActuator
    double min_control = -SimTK::Infinity, max_control = SimTK::Infinity;  // informative
    double stiffness = 0, resting_length = 0, dissipation = 0;             // PathSpring
    double tension(double length, double lengthening_speed, double control) const {
        if (kind == Kind::Actuator) return optimal_force * control;
        const double stretch = length > resting_length ? length - resting_length : 0.0;
        return stiffness * stretch * (1.0 + dissipation * lengthening_speed);
    }
};

// True for PathActuator and PathSpring.
bool is_path_force_type(const std::string &type);
// Reads a path force's law; throws sinew::Error naming file, line, element and value.
PathForceLaw make_path_force_law(const ForceSpec &fs);

// OpenSim's CoordinateLimitForce in SI units (rad or m): a stiffness that rises smoothly
// (Simbody's quintic step) from 0 at the limit to its full value `transition` beyond it, plus
// damping with the same smooth onset. Public for tests.
struct CoordinateLimit {
    double upper_limit = 0, upper_stiffness = 0;
    double lower_limit = 0, lower_stiffness = 0;
    double damping = 0, transition = 0;
    double force(double q, double qdot) const;
    double potential_energy(double q) const;
};

// A scalar expression in named variables, as ExpressionBasedCoordinateForce writes them
// (OpenSim evaluates them with Lepton): numbers, variables, + - * / ^, unary minus,
// parentheses, and the functions sin cos tan asin acos atan atan2 sinh cosh tanh exp log sqrt
// abs min max pow square cube recip step floor ceil sec csc cot. Immutable once parsed.
class Expression {
  public:
    // Throws sinew::Error naming the first token it does not support.
    Expression(const std::string &text, const std::vector<std::string> &variables);
    // values[i] is the value of variables[i]. No allocation.
    double evaluate(const double *values) const;
    const std::string &text() const { return text_; }

    enum class Op {
        Number,
        Variable,
        Add,
        Sub,
        Mul,
        Div,
        Pow,
        Neg,
        Sin,
        Cos,
        Tan,
        Asin,
        Acos,
        Atan,
        Atan2,
        Sinh,
        Cosh,
        Tanh,
        Exp,
        Log,
        Sqrt,
        Abs,
        Min,
        Max,
        Square,
        Cube,
        Recip,
        Step,
        Floor,
        Ceil,
        Sec,
        Csc,
        Cot
    };
    struct Node {
        Op op = Op::Number;
        double value = 0;  // Number
        int variable = -1;
        int a = -1, b = -1;  // operand nodes
    };

  private:
    double eval(int node, const double *values) const;
    std::string text_;
    std::vector<Node> nodes_;
    int root_ = -1;
};

}  // namespace sinew
