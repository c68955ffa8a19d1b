// sinew_derivatives and sinew_outputs at random states of a model, through the C ABI, for
// instruction counts (run it under callgrind and read sinew_derivatives' inclusive cost divided
// by the call count) and for bit-identity across code changes: it prints a hash of every bit of
// every result. States: coordinates uniform in their ranges (at most +-pi), speeds uniform in
// [-1, 1] rad/s or m/s, muscle states the model's initial values times a uniform [0.7, 1.3];
// excitations uniform in [0, 1]. The same seed gives the same states on every machine. Or, for
// states along a simulation, the rows of a states file (columns matched by state name, as
// `sinew forward` writes them), each with random excitations.
// usage: bench_random_derivatives [MODEL.osim] [STATES | FILE.sto] [LOAD_OPTIONS]
//        (defaults: models/arm26.osim, 2000, none)
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "io/model_reader.h"
#include "sinew/sinew.h"

namespace {

// FNV-1a over the bytes of n doubles, continued from h.
std::uint64_t hash_doubles(std::uint64_t h, const double *v, int n) {
    for (int i = 0; i < n; ++i) {
        unsigned char bytes[sizeof(double)];
        std::memcpy(bytes, &v[i], sizeof bytes);
        for (unsigned char b : bytes) h = (h ^ b) * 1099511628211ull;
    }
    return h;
}

// Random states as the header describes, one row of `nx` values per state.
std::vector<double> random_states(const sinew::ModelSpec &spec, const std::vector<double> &x0,
                                  int count, std::mt19937_64 &rng) {
    const int nc = static_cast<int>(spec.coordinates.size());
    const int nx = static_cast<int>(x0.size());
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    std::vector<double> states(static_cast<size_t>(count) * nx);
    for (int k = 0; k < count; ++k) {
        double *x = &states[static_cast<size_t>(k) * nx];
        for (int c = 0; c < nc && c < nx; ++c) {
            const double lo = std::max(spec.coordinates[c].range_min, -3.14159);
            const double hi = std::min(spec.coordinates[c].range_max, 3.14159);
            x[c] = lo + (hi - lo) * unit(rng);
        }
        for (int i = nc; i < 2 * nc && i < nx; ++i) x[i] = -1.0 + 2.0 * unit(rng);
        for (int i = 2 * nc; i < nx; ++i) x[i] = x0[i] * (0.7 + 0.6 * unit(rng));
    }
    return states;
}

// The rows of a states file, one row of the model's states each; empty (with a message) if a
// state has no column.
std::vector<double> file_states(const sinew_model *m, const char *path) {
    char err[1024];
    sinew_storage *table = nullptr;
    if (sinew_storage_load(path, &table, err, sizeof err) != SINEW_OK) {
        std::printf("%s\n", err);
        return {};
    }
    const int nx = sinew_num_states(m), rows = sinew_storage_num_rows(table);
    std::vector<double> states(static_cast<size_t>(rows) * nx);
    for (int i = 0; i < nx; ++i) {
        const int col = sinew_storage_column_index(table, sinew_state_name(m, i));
        if (col < 0) {
            std::printf("%s: no column for state '%s'\n", path, sinew_state_name(m, i));
            sinew_storage_free(table);
            return {};
        }
        for (int r = 0; r < rows; ++r)
            states[static_cast<size_t>(r) * nx + i] = sinew_storage_value(table, r, col);
    }
    sinew_storage_free(table);
    return states;
}

bool ends_with(const std::string &s, const std::string &tail) {
    return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

}  // namespace

int main(int argc, char **argv) {
    const std::string file =
        argc > 1 ? argv[1] : std::string(SINEW_SOURCE_DIR) + "/models/arm26.osim";
    const std::string which = argc > 2 ? argv[2] : "2000";
    const bool from_file = ends_with(which, ".sto");
    const int count = from_file ? 1 : std::atoi(which.c_str());
    const char *options = argc > 3 ? argv[3] : nullptr;
    if (count < 1) {
        std::printf("STATES must be a positive count, got '%s'\n", argv[2]);
        return 1;
    }
    char err[1024];
    sinew_model *m = nullptr;
    sinew_instance *s = nullptr;
    if (sinew_model_load_ex(file.c_str(), options, &m, err, sizeof err) != SINEW_OK ||
        sinew_instance_new(m, &s) != SINEW_OK) {
        std::printf("%s\n", m ? "cannot create an instance" : err);
        sinew_model_free(m);
        return 1;
    }
    const int nx = sinew_num_states(m), nu = sinew_num_inputs(m), ny = sinew_num_outputs(m);
    std::vector<double> x0(nx), xdot(nx), u(nu), y(ny);
    sinew_initial_states(s, 0.0, x0.data());
    std::mt19937_64 rng(23);
    const std::vector<double> states =
        from_file ? file_states(m, which.c_str())
                  : random_states(sinew::read_model_file(file), x0, count, rng);
    const int rows = nx > 0 ? static_cast<int>(states.size()) / nx : 0;
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    std::uint64_t h_xdot = 14695981039346656037ull, h_y = h_xdot;
    int failed = 0;
    for (int k = 0; k < rows; ++k) {
        for (double &v : u) v = unit(rng);
        const double *x = &states[static_cast<size_t>(k) * nx];
        if (sinew_derivatives(s, 0.0, x, u.data(), xdot.data()) != SINEW_OK ||
            sinew_outputs(s, 0.0, x, u.data(), y.data()) != SINEW_OK) {
            ++failed;
            continue;
        }
        h_xdot = hash_doubles(h_xdot, xdot.data(), nx);
        h_y = hash_doubles(h_y, y.data(), ny);
    }
    std::printf("%s: %d states (%d failed), %d derivatives, %d outputs each\n", file.c_str(), rows,
                failed, nx, ny);
    std::printf("hash of derivatives %016llx, of outputs %016llx\n",
                static_cast<unsigned long long>(h_xdot), static_cast<unsigned long long>(h_y));
    sinew_instance_free(s);
    sinew_model_free(m);
    return rows == 0 || failed == rows ? 1 : 0;
}
