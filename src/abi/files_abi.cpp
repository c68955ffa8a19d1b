// The C ABI's file readers: controls files and storage tables (include/sinew/sinew.h, "Controls
// and storage files"), over src/io's readers, so that every host reads them alike. Model
// queries go through the public calls (sinew_num_inputs, sinew_input_name), which lets the
// stub host's stand-in library compile this file unchanged.
#include <cstring>
#include <exception>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "abi/handle_registry.h"
#include "io/controls_file.h"
#include "io/storage.h"
#include "sinew/sinew.h"

struct sinew_controls {
    sinew::ControlSet set;
    std::vector<std::string> targets;  // sinew::control_target of each control's name
};

struct sinew_storage {
    sinew::Storage table;
};

namespace {

using sinew::abi::HandleRegistry;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// One registry per kind, never destroyed (as the models' and instances').
HandleRegistry &live_controls() {
    static HandleRegistry *registry = new HandleRegistry;
    return *registry;
}
HandleRegistry &live_storages() {
    static HandleRegistry *registry = new HandleRegistry;
    return *registry;
}

bool valid(const sinew_controls *c) {
    return live_controls().live(c);
}
bool valid(const sinew_storage *s) {
    return live_storages().live(s);
}

void copy_message(const std::string &text, char *err, size_t n) {
    if (!err || n == 0) return;
    const size_t len = text.size() < n - 1 ? text.size() : n - 1;
    std::memcpy(err, text.data(), len);
    err[len] = '\0';
}

const sinew::ControlCurve *curve(const sinew_controls *c, int i) {
    if (!valid(c) || i < 0 || i >= c->set.size()) return nullptr;
    return &c->set.controls[static_cast<std::size_t>(i)];
}

// Counts the inputs of m without a control in c, listing them in names ("A, B"), and fills
// control_of_input (nullable) with each input's control, -1 for none.
int unmatched_inputs(const sinew_controls *c, const sinew_model *m, int *control_of_input,
                     std::string &names) {
    int count = 0;
    const int nu = sinew_num_inputs(m);
    for (int i = 0; i < nu; ++i) {
        const char *input = sinew_input_name(m, i);
        const int k = input ? sinew::control_for_input(c->set, input) : -1;
        if (control_of_input) control_of_input[i] = k;
        if (k >= 0) continue;
        ++count;
        names += (names.empty() ? "" : ", ") + std::string(input ? input : "?");
    }
    return count;
}

std::string input_list(const sinew_model *m) {
    std::string names;
    const int nu = sinew_num_inputs(m);
    for (int i = 0; i < nu; ++i) {
        const char *input = sinew_input_name(m, i);
        names += (names.empty() ? "" : ", ") + std::string(input ? input : "?");
    }
    return names;
}

// Reads a file into a new handle: read(handle) fills it and returns "" or why the file is
// refused. On OK the handle is live and in *out; otherwise *out is null and err holds the
// message (an exception's too).
template <typename Handle, typename Read>
sinew_status load_handle(const char *call, const char *path, Handle **out, HandleRegistry &live,
                         char *err, size_t n, Read &&read) {
    if (out) *out = nullptr;
    if (!path || !out) {
        copy_message(std::string(call) + ": null path or output argument", err, n);
        return SINEW_ERROR;
    }
    copy_message("", err, n);
    try {
        auto handle = std::make_unique<Handle>();
        const std::string refused = read(*handle);
        if (!refused.empty()) {
            copy_message(refused, err, n);
            return SINEW_ERROR;
        }
        live.add(handle.get());
        *out = handle.release();
        return SINEW_OK;
    } catch (const std::exception &e) {
        copy_message(e.what(), err, n);
    } catch (...) {
        copy_message(std::string(path) + ": unknown error while reading", err, n);
    }
    return SINEW_ERROR;
}

// Why controls read from `path` do not fit the model m (nullable: any fits), or "".
std::string wrong_file_for(const sinew_controls &c, const sinew_model *m, const char *path) {
    if (!m) return "";
    const int nu = sinew_num_inputs(m);
    if (nu < 0) return std::string(path) + ": the model is null or freed";
    std::string unmatched;
    if (nu > 0 && unmatched_inputs(&c, m, nullptr, unmatched) == nu)
        return std::string(path) + ": no control names an input of the model (" + input_list(m) +
               ")";
    return "";
}

const std::vector<double> *row_of(const sinew_storage *s, int row) {
    if (!valid(s) || row < 0 || row >= s->table.num_rows()) return nullptr;
    return &s->table.rows[static_cast<std::size_t>(row)];
}

}  // namespace

extern "C" {

/* ---- Controls ----------------------------------------------------------------------------- */

sinew_status sinew_controls_load(const char *path, const sinew_model *m, sinew_controls **out,
                                 char *err, size_t n) {
    return load_handle("sinew_controls_load", path, out, live_controls(), err, n,
                       [&](sinew_controls &c) {
                           c.set = sinew::read_controls_file(path);
                           for (const sinew::ControlCurve &k : c.set.controls)
                               c.targets.push_back(sinew::control_target(k.name));
                           return wrong_file_for(c, m, path);
                       });
}

void sinew_controls_free(sinew_controls *c) {
    if (live_controls().remove(c)) delete c;  // a second free finds nothing to remove
}

int sinew_controls_num(const sinew_controls *c) {
    return valid(c) ? c->set.size() : -1;
}

const char *sinew_controls_name(const sinew_controls *c, int i) {
    const sinew::ControlCurve *k = curve(c, i);
    return k ? k->name.c_str() : nullptr;
}

const char *sinew_controls_target(const sinew_controls *c, int i) {
    return curve(c, i) ? c->targets[static_cast<std::size_t>(i)].c_str() : nullptr;
}

int sinew_controls_find(const sinew_controls *c, const char *input) {
    if (!valid(c) || !input) return -1;
    return sinew::control_for_input(c->set, input);
}

double sinew_controls_value(const sinew_controls *c, int i, double t) {
    const sinew::ControlCurve *k = curve(c, i);
    return k ? k->value(t) : kNaN;
}

sinew_status sinew_controls_eval(const sinew_controls *c, double t, double *values) {
    if (!valid(c) || !values) return SINEW_ERROR;
    for (std::size_t i = 0; i < c->set.controls.size(); ++i)
        values[i] = c->set.controls[i].value(t);
    return SINEW_OK;
}

sinew_status sinew_controls_map(const sinew_controls *c, const sinew_model *m, int strict,
                                int *control_of_input, char *err, size_t n) {
    copy_message("", err, n);
    if (!valid(c) || sinew_num_inputs(m) < 0 || (!control_of_input && sinew_num_inputs(m) > 0)) {
        copy_message("sinew_controls_map: null or freed controls, model or output", err, n);
        return SINEW_ERROR;
    }
    try {
        std::string names;
        const int missing = unmatched_inputs(c, m, control_of_input, names);
        if (missing == 0) return SINEW_OK;
        copy_message(std::string("no control for input") + (missing == 1 ? " " : "s ") + names, err,
                     n);
        return strict ? SINEW_ERROR : SINEW_WARNING;
    } catch (...) {
        copy_message("sinew_controls_map: out of memory", err, n);
        return SINEW_ERROR;
    }
}

int sinew_controls_num_nodes(const sinew_controls *c, int i) {
    const sinew::ControlCurve *k = curve(c, i);
    return k ? static_cast<int>(k->nodes.size()) : -1;
}

sinew_status sinew_controls_nodes(const sinew_controls *c, int i, double *t, double *v) {
    const sinew::ControlCurve *k = curve(c, i);
    if (!k || !t || !v) return SINEW_ERROR;
    for (std::size_t j = 0; j < k->nodes.size(); ++j) {
        t[j] = k->nodes[j].t;
        v[j] = k->nodes[j].value;
    }
    return SINEW_OK;
}

int sinew_controls_use_steps(const sinew_controls *c, int i) {
    const sinew::ControlCurve *k = curve(c, i);
    return k ? (k->use_steps ? 1 : 0) : -1;
}

int sinew_controls_extrapolate(const sinew_controls *c, int i) {
    const sinew::ControlCurve *k = curve(c, i);
    return k ? (k->extrapolate ? 1 : 0) : -1;
}

/* ---- Storage tables ----------------------------------------------------------------------- */

sinew_status sinew_storage_load(const char *path, sinew_storage **out, char *err, size_t n) {
    return load_handle("sinew_storage_load", path, out, live_storages(), err, n,
                       [&](sinew_storage &s) {
                           s.table = sinew::read_storage(path);
                           return std::string();
                       });
}

void sinew_storage_free(sinew_storage *s) {
    if (live_storages().remove(s)) delete s;  // a second free finds nothing to remove
}

int sinew_storage_num_rows(const sinew_storage *s) {
    return valid(s) ? s->table.num_rows() : -1;
}

int sinew_storage_num_columns(const sinew_storage *s) {
    return valid(s) ? s->table.num_columns() : -1;
}

const char *sinew_storage_column_name(const sinew_storage *s, int col) {
    if (!valid(s) || col < 0 || col >= s->table.num_columns()) return nullptr;
    return s->table.labels[static_cast<std::size_t>(col)].c_str();
}

int sinew_storage_column_index(const sinew_storage *s, const char *name) {
    if (!valid(s) || !name) return -1;
    return s->table.column(name);
}

double sinew_storage_time(const sinew_storage *s, int row) {
    const std::vector<double> *r = row_of(s, row);
    return r ? (*r)[0] : kNaN;
}

double sinew_storage_value(const sinew_storage *s, int row, int col) {
    const std::vector<double> *r = row_of(s, row);
    if (!r || col < 0 || col >= static_cast<int>(r->size())) return kNaN;
    return (*r)[static_cast<std::size_t>(col)];
}

sinew_status sinew_storage_row(const sinew_storage *s, int row, double *values) {
    const std::vector<double> *r = row_of(s, row);
    if (!r || !values) return SINEW_ERROR;
    std::memcpy(values, r->data(), r->size() * sizeof(double));
    return SINEW_OK;
}

double sinew_storage_interpolate(const sinew_storage *s, int col, double t) {
    return valid(s) ? sinew::interpolate(s->table, col, t) : kNaN;
}

int sinew_storage_in_degrees(const sinew_storage *s) {
    return valid(s) ? (s->table.in_degrees ? 1 : 0) : -1;
}

const char *sinew_storage_name(const sinew_storage *s) {
    return valid(s) ? s->table.name.c_str() : nullptr;
}

int sinew_storage_version(const sinew_storage *s) {
    return valid(s) ? s->table.version : -1;
}

int sinew_storage_declared_rows(const sinew_storage *s) {
    return valid(s) ? s->table.declared_rows : -1;
}

int sinew_storage_num_comments(const sinew_storage *s) {
    return valid(s) ? static_cast<int>(s->table.comments.size()) : -1;
}

const char *sinew_storage_comment(const sinew_storage *s, int i) {
    if (!valid(s) || i < 0 || i >= static_cast<int>(s->table.comments.size())) return nullptr;
    return s->table.comments[static_cast<std::size_t>(i)].c_str();
}

}  // extern "C"
