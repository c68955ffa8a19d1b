#include "io/compare.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "io/io_text.h"
#include "io/state_names.h"
#include "model/constants.h"
#include "model/error.h"

namespace sinew {

const ColumnDifference *StorageComparison::find(const std::string &label) const {
    for (const ColumnDifference &c : columns) {
        if (c.label_a == label || c.label_b == label || c.name == label) return &c;
    }
    std::string canonical = canonical_state_name(label);
    for (const ColumnDifference &c : columns) {
        if (c.name == canonical) return &c;
    }
    return nullptr;
}

StorageComparison compare_storages(const Storage &a, const Storage &b,
                                   const CompareOptions &options) {
    if (!times_nondecreasing(a)) {
        throw Error("compare: storage '" + a.name + "' has decreasing times");
    }
    if (!times_nondecreasing(b)) {
        throw Error("compare: storage '" + b.name + "' has decreasing times");
    }
    const ColumnPredicate rotational =
        options.is_rotational ? options.is_rotational : ColumnPredicate(looks_rotational);
    auto scale_for = [&](const Storage &s, const std::string &label) {
        if (options.angles_in_radians && s.in_degrees && rotational(label)) return kPi / 180.0;
        return 1.0;
    };

    StorageComparison result;
    std::vector<bool> b_used(b.labels.size(), false);
    std::vector<std::string> b_canonical(b.labels.size());
    for (std::size_t j = 1; j < b.labels.size(); ++j) {
        b_canonical[j] = canonical_state_name(b.labels[j]);
    }
    for (std::size_t i = 1; i < a.labels.size(); ++i) {
        int match = -1;
        for (std::size_t j = 1; j < b.labels.size() && match < 0; ++j) {
            if (!b_used[j] && b.labels[j] == a.labels[i]) match = static_cast<int>(j);
        }
        std::string canonical = canonical_state_name(a.labels[i]);
        for (std::size_t j = 1; j < b.labels.size() && match < 0; ++j) {
            if (!b_used[j] && b_canonical[j] == canonical) match = static_cast<int>(j);
        }
        if (match < 0) {
            result.only_in_a.push_back(a.labels[i]);
            continue;
        }
        b_used[static_cast<std::size_t>(match)] = true;
        ColumnDifference d;
        d.name = canonical;
        d.label_a = a.labels[i];
        d.label_b = b.labels[static_cast<std::size_t>(match)];
        d.column_a = static_cast<int>(i);
        d.column_b = match;
        d.scale_a = scale_for(a, d.label_a);
        d.scale_b = scale_for(b, d.label_b);
        result.columns.push_back(d);
    }
    for (std::size_t j = 1; j < b.labels.size(); ++j) {
        if (!b_used[j]) result.only_in_b.push_back(b.labels[j]);
    }
    if (a.rows.empty() || b.rows.empty()) return result;

    const double t0 = std::max({a.rows.front()[0], b.rows.front()[0], options.t_begin});
    const double t1 = std::min({a.rows.back()[0], b.rows.back()[0], options.t_end});
    if (!(t0 <= t1)) return result;
    result.t_begin = t0;
    result.t_end = t1;

    std::vector<double> sum_sq(result.columns.size(), 0.0);
    for (const std::vector<double> &row : a.rows) {
        const double t = row[0];
        if (t < t0 || t > t1) continue;
        ++result.rows;
        for (std::size_t k = 0; k < result.columns.size(); ++k) {
            ColumnDifference &d = result.columns[k];
            double va = row[static_cast<std::size_t>(d.column_a)] * d.scale_a;
            double vb = interpolate(b, d.column_b, t) * d.scale_b;
            double diff = std::fabs(va - vb);
            if (std::isnan(diff)) diff = std::numeric_limits<double>::infinity();
            sum_sq[k] += diff * diff;
            if (diff > d.max_abs || d.rows == 0) {
                d.max_abs = diff;
                d.time_of_max = t;
            }
            ++d.rows;
        }
    }
    for (std::size_t k = 0; k < result.columns.size(); ++k) {
        ColumnDifference &d = result.columns[k];
        d.rms = d.rows > 0 ? std::sqrt(sum_sq[k] / d.rows) : 0.0;
    }
    return result;
}

std::string format_comparison(const StorageComparison &c) {
    std::ostringstream out;
    char line[512];
    std::snprintf(line, sizeof(line), "%d rows compared over t = [%g, %g], %zu columns\n", c.rows,
                  c.t_begin, c.t_end, c.columns.size());
    out << line;
    for (const ColumnDifference &d : c.columns) {
        std::snprintf(line, sizeof(line), "  %-28s rms %-12.6g max %-12.6g at t = %g%s\n",
                      d.name.c_str(), d.rms, d.max_abs, d.time_of_max,
                      (d.scale_a != 1 || d.scale_b != 1) ? "  (rad)" : "");
        out << line;
    }
    if (!c.only_in_a.empty()) {
        out << "  only in A:";
        for (const auto &l : c.only_in_a) out << ' ' << l;
        out << '\n';
    }
    if (!c.only_in_b.empty()) {
        out << "  only in B:";
        for (const auto &l : c.only_in_b) out << ' ' << l;
        out << '\n';
    }
    return out.str();
}

}  // namespace sinew
