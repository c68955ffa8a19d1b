#include "io/controls_file.h"

#include <cstring>

#include "io/io_text.h"
#include "model/error.h"

namespace sinew {

namespace {

bool is_table(const std::string &path) {
    const std::string lower = iotext::lower(path);
    auto ends = [&](const char *suffix) {
        const std::size_t n = std::strlen(suffix);
        return lower.size() >= n && lower.compare(lower.size() - n, n, suffix) == 0;
    };
    return ends(".sto") || ends(".mot");
}

void check_control_set(const ControlSet &set, const std::string &path) {
    if (set.controls.empty())
        throw Error(path + ": the ControlSet has no ControlLinear or ControlConstant");
    for (const ControlCurve &c : set.controls) {
        if (c.nodes.empty())
            throw Error(path + ":" + std::to_string(c.line) + ": " + c.type + " '" + c.name +
                        "' has no x_nodes");
    }
}

std::string number_text(double x) {
    return iotext::format_general(x, 17);
}

}  // namespace

ControlSet controls_from_table(const Storage &table, const std::string &path) {
    if (table.rows.empty()) throw Error(path + ": the table has no rows");
    if (table.num_columns() < 2) throw Error(path + ": the table has no control columns");
    for (int r = 1; r < table.num_rows(); ++r) {
        if (table.time(r) < table.time(r - 1))
            throw Error(path + ": row " + std::to_string(r + 1) + ": time " +
                        number_text(table.time(r)) + " is before the previous row's " +
                        number_text(table.time(r - 1)));
    }
    ControlSet set;
    set.name = table.name;
    set.path = path;
    for (int col = 1; col < table.num_columns(); ++col) {
        ControlCurve c;
        c.name = table.labels[static_cast<std::size_t>(col)];
        c.actuator = control_target(c.name);
        c.type = "table column";
        c.extrapolate = false;  // a table holds its end values
        c.nodes.reserve(table.rows.size());
        for (const std::vector<double> &row : table.rows)
            c.nodes.push_back(ControlNode{row[0], row[static_cast<std::size_t>(col)]});
        set.controls.push_back(std::move(c));
    }
    return set;
}

ControlSet read_controls_file(const std::string &path) {
    if (is_table(path)) return controls_from_table(read_storage(path), path);
    ControlSet set = read_control_set(path);
    check_control_set(set, path);
    return set;
}

std::string control_target(const std::string &control_name) {
    static const char kSuffix[] = ".excitation";
    constexpr std::size_t kSuffixLength = sizeof(kSuffix) - 1;
    const std::size_t slash = control_name.rfind('/');
    std::string base = slash == std::string::npos ? control_name : control_name.substr(slash + 1);
    if (base.size() > kSuffixLength &&
        base.compare(base.size() - kSuffixLength, kSuffixLength, kSuffix) == 0)
        base.resize(base.size() - kSuffixLength);
    return base;
}

int control_for_input(const ControlSet &controls, const std::string &input) {
    const int n = controls.size();
    for (int i = 0; i < n; ++i)
        if (controls.controls[static_cast<std::size_t>(i)].name == input) return i;
    for (int i = 0; i < n; ++i)
        if (control_target(controls.controls[static_cast<std::size_t>(i)].name) == input) return i;
    return -1;
}

}  // namespace sinew
