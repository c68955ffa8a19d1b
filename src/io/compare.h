// Comparing two storages (e.g. a Sinew result against an OpenSim reference) column by column.
#pragma once
#include <string>
#include <vector>

#include "io/state_names.h"
#include "io/storage.h"

namespace sinew {


struct CompareOptions {
    // A file with inDegrees=yes has its rotational columns (looks_rotational, or is_rotational
    // if set) converted to radians before differencing, so a degrees file compares with a
    // radians one. The differences are then in radians for those columns.
    bool angles_in_radians = true;
    ColumnPredicate is_rotational;  // empty: looks_rotational
    // Only compare rows of A with t in [t_begin, t_end] (and inside B's span).
    double t_begin = -1e300;
    double t_end = 1e300;
};

struct ColumnDifference {
    std::string name;     // canonical name
    std::string label_a;  // as in A
    std::string label_b;  // as in B
    int column_a = -1;
    int column_b = -1;
    double scale_a = 1;  // factor applied to A's values (pi/180 for a degrees column)
    double scale_b = 1;
    double rms = 0;      // sqrt(mean((a - b)^2)) over the rows compared
    double max_abs = 0;  // largest |a - b|
    double time_of_max = 0;
    int rows = 0;  // rows compared (the same for every column)
};

struct StorageComparison {
    std::vector<ColumnDifference> columns;  // columns of A found in B, in A's order
    std::vector<std::string> only_in_a;     // labels of A with no match in B
    std::vector<std::string> only_in_b;
    int rows = 0;                   // rows of A inside the common time span (0: nothing compared)
    double t_begin = 0, t_end = 0;  // common span actually used

    // The difference for a column by canonical or exact label; null if not compared.
    const ColumnDifference *find(const std::string &label) const;
};

// For every column of A whose label matches one of B's (exactly, or else by canonical name),
// B is interpolated linearly at each of A's times inside the common span and the RMS and the
// largest absolute difference are computed. Throws sinew::Error if either storage's times
// decrease somewhere. A result with rows == 0 or no columns compared nothing: treat that as a
// failure.
StorageComparison compare_storages(const Storage &a, const Storage &b,
                                   const CompareOptions &options = {});

// A readable table of the comparison (one line per column).
std::string format_comparison(const StorageComparison &c);

}  // namespace sinew
