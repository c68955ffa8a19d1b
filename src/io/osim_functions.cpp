// The .osim reader: function elements. See osim_reader_impl.h.
#include <utility>

#include "io/osim_reader_impl.h"
#include "model/error.h"

namespace sinew::osim {

bool is_function_type(const std::string &n) {
    return n == "Constant" || n == "LinearFunction" || n == "SimmSpline" ||
           n == "NaturalCubicSpline" || n == "PiecewiseLinearFunction" ||
           n == "PolynomialFunction" || n == "Polynomial" || n == "MultiplierFunction" ||
           n == "PiecewiseConstantFunction" || n == "Sine" || n == "StepFunction";
}

FunctionPtr Reader::function(const Element *e, bool *unit_linear) const {
    const std::string type = e->Name();
    if (unit_linear) *unit_linear = false;
    try {
        if (type == "Constant") {
            return make_constant(opt_number(e, "value", 0.0));
        }
        if (type == "LinearFunction") {
            std::vector<double> c{1.0, 0.0};
            if (const Element *ce = e->FirstChildElement("coefficients")) c = numbers(e, ce, 2);
            if (unit_linear) *unit_linear = (c[0] == 1.0 || c[0] == -1.0);
            return make_linear(c[0], c[1]);
        }
        if (type == "SimmSpline" || type == "NaturalCubicSpline" ||
            type == "PiecewiseLinearFunction" || type == "PiecewiseConstantFunction") {
            const Element *xe = e->FirstChildElement("x");
            const Element *ye = e->FirstChildElement("y");
            if (!xe || !ye) fail(e, "needs both x and y");
            std::vector<double> x = numbers(e, xe), y = numbers(e, ye);
            if (x.size() != y.size())
                fail(e, "x has " + std::to_string(x.size()) + " values but y has " +
                            std::to_string(y.size()));
            if (type == "PiecewiseLinearFunction")
                return make_piecewise_linear(std::move(x), std::move(y));
            if (type == "PiecewiseConstantFunction")
                return make_piecewise_constant(std::move(x), std::move(y));
            return make_natural_cubic_spline(std::move(x), std::move(y));
        }
        if (type == "PolynomialFunction" || type == "Polynomial") {
            const Element *ce = e->FirstChildElement("coefficients");
            if (!ce) fail(e, "needs coefficients");
            return make_polynomial(numbers(e, ce));
        }
        if (type == "Sine")
            return make_sine(opt_number(e, "amplitude", 1.0), opt_number(e, "omega", 1.0),
                             opt_number(e, "phase", 0.0), opt_number(e, "offset", 0.0));
        if (type == "StepFunction")
            return make_step(opt_number(e, "transition_start_time", 0.99),
                             opt_number(e, "transition_end_time", 1.01),
                             opt_number(e, "start_value", 0.0), opt_number(e, "end_value", 1.0));
        if (type == "MultiplierFunction") {
            const Element *inner = function_child(e, "function");
            if (!inner) fail(e, "needs a function to scale");
            return make_multiplier(function(inner), opt_number(e, "scale", 1.0));
        }
    } catch (const Error &err) {
        const std::string what = err.what();
        if (what.rfind(file_ + ":", 0) == 0) throw;
        fail(e, what);
    }
    fail(e, "unsupported function type '" + type + "'");
}

const Element *Reader::function_child(const Element *owner, const char *tag) const {
    if (const Element *wrapper = owner->FirstChildElement(tag)) {
        for (const Element *c = wrapper->FirstChildElement(); c; c = c->NextSiblingElement())
            if (is_function_type(c->Name())) return c;
        if (wrapper->FirstChildElement())
            fail(wrapper->FirstChildElement(), "unsupported function type");
        return nullptr;
    }
    const Element *unnamed = nullptr;
    for (const Element *c = owner->FirstChildElement(); c; c = c->NextSiblingElement()) {
        if (!is_function_type(c->Name())) continue;
        if (attr_name(c) == tag) return c;
        if (!unnamed) unnamed = c;
    }
    return unnamed;
}

}  // namespace sinew::osim
