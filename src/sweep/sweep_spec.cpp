#include "sweep/sweep_spec.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "model/error.h"

namespace sinew::sweep {

namespace {

using Json = nlohmann::ordered_json;

constexpr long kMaxRuns = 10000000;  // a spec asking for more is surely a mistake
constexpr long kMaxListed = 10000000;

[[noreturn]] void fail(const std::string &path, const std::string &message) {
    throw Error(path + ": " + message);
}

Value value_of(const Spec &s, const std::string &where, const Json &j) {
    Value v;
    if (j.is_number()) {
        v.number = j.get<double>();
        if (!std::isfinite(v.number)) fail(s.path, where + ": not a finite number");
    } else if (j.is_string()) {
        v.is_text = true;
        v.text = j.get<std::string>();
    } else if (j.is_boolean()) {
        v.is_text = true;
        v.text = j.get<bool>() ? "on" : "off";
    } else {
        fail(s.path, where + ": expected a number or a string, got " + j.dump());
    }
    return v;
}

// [a, b] or [a, b, c] of finite numbers.
std::vector<double> numbers(const Spec &s, const std::string &where, const Json &j,
                            std::size_t least, std::size_t most) {
    if (!j.is_array() || j.size() < least || j.size() > most)
        fail(s.path, where + ": expected " + std::to_string(least) +
                         (most > least ? " or " + std::to_string(most) : std::string()) +
                         " numbers, got " + j.dump());
    std::vector<double> out;
    for (const auto &e : j) {
        if (!e.is_number() || !std::isfinite(e.get<double>()))
            fail(s.path, where + ": " + e.dump() + " is not a finite number");
        out.push_back(e.get<double>());
    }
    return out;
}

Value number_value(double x) {
    Value v;
    v.number = x;
    return v;
}

// first, first + step, ... up to last (computed as first + k step: no accumulated rounding).
void expand_range(const Spec &s, const std::string &where, const std::vector<double> &r,
                  Variation &v) {
    const double step = r.size() > 2 ? r[2] : 1.0;
    if (!(step > 0)) fail(s.path, where + ": the step must be > 0, got " + std::to_string(step));
    if (r[1] < r[0]) fail(s.path, where + ": the last value is below the first");
    const double count = std::floor((r[1] - r[0]) / step * (1 + 1e-12)) + 1;
    if (count > kMaxListed) fail(s.path, where + ": more than 10^7 values");
    for (long k = 0; k < static_cast<long>(count); ++k)
        v.values.push_back(number_value(r[0] + static_cast<double>(k) * step));
}

// count values from `from` to `to`, both included.
void expand_grid(const Spec &s, const std::string &where, const std::vector<double> &g,
                 Variation &v) {
    const double count = g[2];
    if (!(count >= 1) || count != std::floor(count) || count > kMaxListed)
        fail(s.path, where + ": the count must be a whole number from 1 to 10^7, got " +
                         std::to_string(count));
    const long n = static_cast<long>(count);
    for (long k = 0; k < n; ++k)
        v.values.push_back(number_value(n == 1 ? g[0]
                                               : g[0] + (g[1] - g[0]) * static_cast<double>(k) /
                                                            static_cast<double>(n - 1)));
}

Variation variation_of(const Spec &s, const std::string &name, const Json &j) {
    Variation v;
    v.name = name;
    const std::string where = "vary." + name;
    if (j.is_array()) {
        for (const auto &e : j) v.values.push_back(value_of(s, where, e));
    } else if (j.is_object() && j.size() == 1) {
        const std::string how = j.begin().key();
        const Json &arg = j.begin().value();
        const std::string at = where + "." + how;
        if (how == "list") {
            if (!arg.is_array()) fail(s.path, at + ": expected an array");
            for (const auto &e : arg) v.values.push_back(value_of(s, at, e));
        } else if (how == "range") {
            expand_range(s, at, numbers(s, at, arg, 2, 3), v);
        } else if (how == "grid") {
            expand_grid(s, at, numbers(s, at, arg, 3, 3), v);
        } else if (how == "uniform" || how == "integers" || how == "normal") {
            const std::vector<double> p = numbers(s, at, arg, 2, 2);
            v.a = p[0];
            v.b = p[1];
            v.draw = how == "uniform"    ? Variation::Draw::Uniform
                     : how == "integers" ? Variation::Draw::Integers
                                         : Variation::Draw::Normal;
            if (v.draw == Variation::Draw::Normal ? !(v.b >= 0) : !(v.b >= v.a))
                fail(s.path, at + ": " +
                                 (v.draw == Variation::Draw::Normal
                                      ? std::string("the standard deviation must be >= 0")
                                      : std::string("the upper bound is below the lower")));
            if (v.draw == Variation::Draw::Integers &&
                (v.a != std::floor(v.a) || v.b != std::floor(v.b) || std::fabs(v.a) > 9e15 ||
                 std::fabs(v.b) > 9e15))
                fail(s.path, at + ": the bounds must be whole numbers");
        } else {
            fail(s.path, where + ": unknown way to vary '" + how +
                             "' (known: list, range, grid, uniform, integers, normal)");
        }
    } else {
        fail(s.path, where +
                         ": expected an array of values or one of {\"list\": [...]}, "
                         "{\"range\": [first, last, step]}, {\"grid\": [from, to, count]}, "
                         "{\"uniform\": [lo, hi]}, {\"integers\": [lo, hi]}, "
                         "{\"normal\": [mean, sd]}");
    }
    if (v.draw == Variation::Draw::None && v.values.empty()) fail(s.path, where + ": no values");
    return v;
}

std::string resolved(const Spec &s, const std::string &p) {
    if (p.empty() || std::filesystem::path(p).is_absolute()) return p;
    return (std::filesystem::path(s.base_dir) / p).lexically_normal().string();
}

std::string text_field(const Spec &s, const Json &j, const char *key) {
    if (!j.is_string()) fail(s.path, std::string(key) + ": expected a string, got " + j.dump());
    return j.get<std::string>();
}

void read_kind(Spec &s, const Json &j) {
    const std::string k = text_field(s, j, "kind");
    if (k == "pole") {
        s.kind = RunKind::Pole;
    } else if (k == "forward") {
        s.kind = RunKind::Forward;
    } else if (k == "diagram") {
        s.kind = RunKind::Diagram;
    } else {
        fail(s.path, "kind: unknown kind '" + k + "' (known: pole, forward, diagram)");
    }
}

long whole(const Spec &s, const Json &j, const char *key, double lo, double hi) {
    if (!j.is_number() || j.get<double>() != std::floor(j.get<double>()) || j.get<double>() < lo ||
        j.get<double>() > hi)
        fail(s.path, std::string(key) + ": expected a whole number from " +
                         std::to_string(static_cast<long long>(lo)) + " to " +
                         std::to_string(static_cast<long long>(hi)) + ", got " + j.dump());
    return static_cast<long>(j.get<double>());
}

void read_field(Spec &s, const std::string &key, const Json &j) {
    if (key == "kind") {
        read_kind(s, j);
    } else if (key == "model") {
        s.model = resolved(s, text_field(s, j, "model"));
    } else if (key == "diagram") {
        s.diagram = resolved(s, text_field(s, j, "diagram"));
    } else if (key == "reference") {
        s.reference = resolved(s, text_field(s, j, "reference"));
    } else if (key == "output") {
        s.output = resolved(s, text_field(s, j, "output"));
    } else if (key == "sto_dir") {
        s.sto_dir = resolved(s, text_field(s, j, "sto_dir"));
    } else if (key == "samples") {
        s.samples = whole(s, j, "samples", 1, kMaxRuns);
    } else if (key == "random_seed") {
        s.random_seed = static_cast<std::uint64_t>(whole(s, j, "random_seed", 0, 9e15));
    } else if (key == "fixed") {
        if (!j.is_object()) fail(s.path, "fixed: expected an object of name: value");
        for (auto it = j.begin(); it != j.end(); ++it)
            s.fixed.emplace_back(it.key(), value_of(s, "fixed." + it.key(), it.value()));
    } else if (key == "vary") {
        if (!j.is_object()) fail(s.path, "vary: expected an object of name: values");
        for (auto it = j.begin(); it != j.end(); ++it)
            s.vary.push_back(variation_of(s, it.key(), it.value()));
    } else if (key == "metrics") {
        if (!j.is_array() || j.empty()) fail(s.path, "metrics: expected a non-empty array");
        for (const auto &m : j) s.metrics.push_back(text_field(s, m, "metrics"));
    } else {
        fail(s.path, "unknown key '" + key +
                         "' (known: kind, model, diagram, reference, fixed, vary, samples, "
                         "random_seed, metrics, output, sto_dir)");
    }
}

void check_names(const Spec &s) {
    std::vector<std::string> seen;
    auto once = [&](const std::string &name) {
        for (const auto &n : seen)
            if (n == name) fail(s.path, "parameter '" + name + "' is given twice");
        seen.push_back(name);
    };
    for (const auto &f : s.fixed) once(f.first);
    for (const auto &v : s.vary) once(v.name);
    std::vector<std::string> metrics;
    for (const auto &m : s.metrics) {
        for (const auto &n : metrics)
            if (n == m) fail(s.path, "metric '" + m + "' is listed twice");
        metrics.push_back(m);
    }
}

// splitmix64: a fixed, well-mixed function of its input.
std::uint64_t mix(std::uint64_t x) {
    x += 0x9E3779B97F4A7C15ull;
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
    return x ^ (x >> 31);
}

std::uint64_t name_hash(const std::string &name) {
    std::uint64_t h = 1469598103934665603ull;  // FNV-1a
    for (unsigned char c : name) h = (h ^ c) * 1099511628211ull;
    return h;
}

// A uniform number in [0, 1) for (seed, parameter, sample, stream).
double unit(std::uint64_t seed, const std::string &name, long sample, int stream) {
    const std::uint64_t x =
        mix(mix(mix(seed) ^ name_hash(name)) ^
            (static_cast<std::uint64_t>(sample) * 2 + static_cast<unsigned>(stream)));
    return static_cast<double>(x >> 11) * (1.0 / 9007199254740992.0);
}

double draw(const Spec &s, const Variation &v, long sample) {
    const double u = unit(s.random_seed, v.name, sample, 0);
    switch (v.draw) {
        case Variation::Draw::Uniform:
            return v.a + (v.b - v.a) * u;
        case Variation::Draw::Integers:
            return v.a + std::floor(u * (v.b - v.a + 1));
        case Variation::Draw::Normal: {
            const double u2 = unit(s.random_seed, v.name, sample, 1);
            return v.a + v.b * std::sqrt(-2 * std::log(1 - u)) * std::cos(2 * M_PI * u2);
        }
        case Variation::Draw::None:
            break;
    }
    return 0;
}

}  // namespace

std::string value_text(const Value &v) {
    if (v.is_text) return v.text;
    char buf[40];
    const auto end = std::to_chars(buf, buf + sizeof buf, v.number).ptr;  // shortest exact
    return std::string(buf, end);
}

const char *run_kind_name(RunKind kind) {
    switch (kind) {
        case RunKind::Pole:
            return "pole";
        case RunKind::Forward:
            return "forward";
        case RunKind::Diagram:
            return "diagram";
    }
    return "?";
}

Spec parse_spec(const std::string &text, const std::string &path) {
    Spec s;
    s.path = path;
    s.base_dir = std::filesystem::path(path).parent_path().string();
    if (s.base_dir.empty()) s.base_dir = ".";
    Json j;
    try {
        j = Json::parse(text, nullptr, true, true);  // comments allowed
    } catch (const nlohmann::json::exception &e) {
        fail(path, std::string("cannot be read as JSON: ") + e.what());
    }
    if (!j.is_object()) fail(path, "expected a JSON object");
    if (!j.contains("kind")) fail(path, "no \"kind\" (pole, forward or diagram)");
    if (!j.contains("metrics")) fail(path, "no \"metrics\" (the values each run keeps)");
    for (auto it = j.begin(); it != j.end(); ++it) read_field(s, it.key(), it.value());
    check_names(s);
    if (s.output.empty())
        s.output = resolved(s, std::filesystem::path(path).stem().string() + ".csv");
    if (run_count(s) > kMaxRuns) fail(path, "more than 10^7 runs");
    return s;
}

Spec read_spec(const std::string &path) {
    std::ifstream in(path);
    if (!in) throw Error(path + ": cannot read the sweep spec");
    std::stringstream text;
    text << in.rdbuf();
    return parse_spec(text.str(), path);
}

long run_count(const Spec &spec) {
    double n = static_cast<double>(spec.samples);
    for (const auto &v : spec.vary)
        if (v.draw == Variation::Draw::None) n *= static_cast<double>(v.values.size());
    return n > static_cast<double>(kMaxRuns) ? kMaxRuns + 1 : static_cast<long>(n);
}

RunValues run_values(const Spec &spec, long index) {
    RunValues r;
    r.index = index;
    r.values = spec.fixed;
    const long sample = index % spec.samples;
    long combination = index / spec.samples;
    // The first listed parameter varies slowest: strides from the last one backwards.
    std::vector<long> choice(spec.vary.size(), 0);
    for (std::size_t k = spec.vary.size(); k-- > 0;) {
        const Variation &v = spec.vary[k];
        if (v.draw != Variation::Draw::None) continue;
        const long n = static_cast<long>(v.values.size());
        choice[k] = combination % n;
        combination /= n;
    }
    for (std::size_t k = 0; k < spec.vary.size(); ++k) {
        const Variation &v = spec.vary[k];
        if (v.draw == Variation::Draw::None)
            r.values.emplace_back(v.name, v.values[static_cast<std::size_t>(choice[k])]);
        else
            r.values.emplace_back(v.name, number_value(draw(spec, v, sample)));
    }
    return r;
}

std::vector<std::string> table_header(const Spec &spec) {
    std::vector<std::string> h{"run"};
    for (const auto &v : spec.vary) h.push_back(v.name);
    for (const auto &m : spec.metrics) h.push_back(m);
    h.push_back("status");
    h.push_back("message");
    return h;
}

}  // namespace sinew::sweep
