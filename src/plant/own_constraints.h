// Constrained accelerations on TreeDynamics (Sinew's own dynamics for constrained models).
// Internal to src/plant.
//
// With the tree's unconstrained udot0 (and body accelerations), each constraint equation j has
// an acceleration error aerr_j = G_j udot + b_j, written as Simbody 3.7 writes it (the same
// equations, so the same udot even where the state is off the velocity constraints). A unit
// multiplier of equation k acts as the generalized force G_k^T; the tree's response() gives
// M^-1 G_k^T. The multipliers solve the small dense system
//   (G M^-1 G^T) mu = -aerr(udot0),   udot = udot0 + M^-1 G^T mu,
// by Cholesky; redundant equations (a zero pivot) get no multiplier. Projection of positions
// and speeds onto the constraints stays Simbody's (Instance::project).
//
// Equations, in Ground (G): PointOnLine: the follower point S's acceleration relative to the
// line body B's coincident material point C, less 2 w_B x (v_S - v_C), along two fixed normals
// of the line; Point (Simbody's Ball): a_S - a_C less 2 w_A x (v_S - v_C), with A the bodies'
// nearest common ancestor (Simbody's frame for it); ConstantDistance (Rod): the second
// derivative of the points' distance; CoordinateCoupler: f'' u_i^2 + f' udot_i - udot_d;
// a single locked or prescribed coordinate: udot - f''(t). Weld constraints are not covered
// (the plant then keeps Simbody's path).
#pragma once
#include <Simbody.h>

#include <string>
#include <vector>

#include "model/function.h"
#include "plant/tree_dynamics.h"

namespace sinew {

class OwnConstraints {
  public:
    // Bodies are MobilizedBodyIndex values, points are in the body's frame; u are Simbody U
    // indices (the coordinates' q follow the same order: qdot = u on the mobilizers covered).
    void add_point_on_line(int line_body, const SimTK::Vec3 &direction,
                           const SimTK::Vec3 &point_on_line, int follower_body,
                           const SimTK::Vec3 &follower_point);
    void add_point(int body1, const SimTK::Vec3 &point1, int body2, const SimTK::Vec3 &point2);
    void add_distance(int body1, const SimTK::Vec3 &point1, int body2, const SimTK::Vec3 &point2);
    // f(q_independent) - q_dependent = 0.
    void add_coupler(FunctionPtr f, int independent_q, int independent_u, int dependent_u);
    // q_u = f(t).
    void add_prescribed(FunctionPtr f, int u);
    int num_equations() const { return num_equations_; }
    bool empty() const { return constraints_.empty(); }

    struct Scratch {
        int num_u = 0;
        std::vector<double> mu, S, rhs, keep;          // per equation (S: m x m)
        std::vector<double> udot;                      // per equation, per mobility
        std::vector<SimTK::SpatialVec> accelerations;  // per equation, per body
        std::vector<SimTK::SpatialVec> body_forces;    // per body
        std::vector<double> mobility_forces;           // per mobility
    };
    void make_scratch(const TreeDynamics &tree, int num_u, Scratch &c) const;

    // Corrects udot (the tree's accelerations() result, with w's poses, velocities and body
    // accelerations from the same evaluation) to satisfy the constraints at time t; q and u in
    // Simbody's order. No allocation.
    void solve(const TreeDynamics &tree, TreeDynamics::Scratch &w, double t, const double *q,
               const double *u, Scratch &c, double *udot) const;

  private:
    enum class Kind { PointOnLine, Point, Distance, Coupler, Prescribed };
    struct Constraint {
        Kind kind = Kind::Point;
        int body1 = 0, body2 = 0;       // PointOnLine: line body, follower body
        SimTK::Vec3 point1, point2;     // in body1's, body2's frames
        SimTK::Vec3 normal[2];          // PointOnLine: the line's normals, in body1's frame
        FunctionPtr function;           // Coupler (of q_i) and Prescribed (of t)
        int q1 = -1, u1 = -1, u2 = -1;  // Coupler: independent q and u, dependent u;
                                        // Prescribed: u1
        int first_equation = 0, num_equations = 0;
    };
    // Equation rows of constraint k for body accelerations A and udot: with the velocity
    // terms (the full error) or without (its linear part, G times the response).
    void errors(const TreeDynamics &tree, const Constraint &k, const TreeDynamics::Scratch &w,
                double t, const double *q, const double *u, const SimTK::SpatialVec *A,
                const double *udot, bool velocity_terms, double *out) const;
    // The generalized force of a unit multiplier of equation e of constraint k, into c's
    // body and mobility forces (zeroed first).
    void unit_force(const Constraint &k, int e, const TreeDynamics::Scratch &w, const double *q,
                    Scratch &c) const;

    std::vector<Constraint> constraints_;
    int num_equations_ = 0;
    void add(Constraint k, int equations);
};

}  // namespace sinew
