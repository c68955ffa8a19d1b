// Wrap surfaces: the dispatch to each surface's file and OpenSim's quadrant names. See
// wrap_surfaces.h. The structure of each surface's code (which candidate tangent point is chosen,
// which tolerances, which iteration) mirrors OpenSim 4.1 so that path lengths agree; comments
// note where OpenSim's behaviour is surprising and kept on purpose.
#include "path/wrap_surfaces.h"

#include "path/wrap_kinds.h"

namespace sinew::path {

using SimTK::Vec3;

bool parse_quadrant(const std::string &q, int &wrap_axis, int &wrap_sign) {
    if (q == "-x" || q == "-X") {
        wrap_axis = 0, wrap_sign = -1;
    } else if (q == "x" || q == "+x" || q == "X" || q == "+X") {
        wrap_axis = 0, wrap_sign = 1;
    } else if (q == "-y" || q == "-Y") {
        wrap_axis = 1, wrap_sign = -1;
    } else if (q == "y" || q == "+y" || q == "Y" || q == "+Y") {
        wrap_axis = 1, wrap_sign = 1;
    } else if (q == "-z" || q == "-Z") {
        wrap_axis = 2, wrap_sign = -1;
    } else if (q == "z" || q == "+z" || q == "Z" || q == "+Z") {
        wrap_axis = 2, wrap_sign = 1;
    } else if (q == "all" || q == "ALL" || q == "All" || q == "Unassigned" || q.empty()) {
        wrap_axis = 0, wrap_sign = 0;
    } else {
        return false;
    }
    return true;
}

WrapStatus wrap_segment(const WrapSurface &surface, WrapMethod method, const Vec3 &p1,
                        const Vec3 &p2, bool single_wrap, const WrapOptions &options,
                        WrapSegmentResult &out) {
    const bool refine = !(options.skip_cylinder_refinement && single_wrap);
    switch (surface.type) {
        case WrapType::Cylinder:
            return internal::wrap_cylinder(surface, p1, p2, refine, options.cylinder_geodesic, out);
        case WrapType::Sphere:
            return internal::wrap_sphere(surface, p1, p2, out);
        case WrapType::Ellipsoid:
            return internal::wrap_ellipsoid(surface, method, p1, p2, options.ellipsoid_geodesic,
                                            out);
        case WrapType::Torus:
            return internal::wrap_torus(surface, p1, p2, true, options.cylinder_geodesic, out);
    }
    return WrapStatus::NoWrap;
}

namespace detail {

WrapStatus wrap_cylinder_unscreened(const WrapSurface &cylinder, const Vec3 &p1, const Vec3 &p2,
                                    bool refine, bool exact_geodesic, WrapSegmentResult &out) {
    return internal::wrap_cylinder(cylinder, p1, p2, refine, exact_geodesic, out, false);
}

}  // namespace detail

}  // namespace sinew::path
