// The diagram description parser and builder; see description.h.
#include "description.h"

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "blocks.h"
#include "bundled_files.h"
#include "host_error.h"
#include "io/io_text.h"
#include "sfunction_block.h"

#ifndef SINEW_STUB_DEFAULT_SFUNCTION
#define SINEW_STUB_DEFAULT_SFUNCTION ""
#endif

namespace sinew::stub {

namespace {

std::string where(const std::string &source, int line) {
    return source + ":" + std::to_string(line) + ": ";
}

// Splits a line into words; "double quoted" words may hold spaces (key="a b" too).
std::vector<std::string> tokenize(const std::string &line, const std::string &at) {
    std::vector<std::string> words;
    std::string word;
    bool in_word = false, quoted = false;
    for (char c : line) {
        if (quoted) {
            if (c == '"')
                quoted = false;
            else
                word += c;
            continue;
        }
        if (c == '"') {
            quoted = true;
            in_word = true;
        } else if (c == '#') {
            break;
        } else if (c == ' ' || c == '\t' || c == '\r') {
            if (in_word) words.push_back(word);
            word.clear();
            in_word = false;
        } else {
            word += c;
            in_word = true;
        }
    }
    if (quoted) throw HostError(at + "unterminated quote");
    if (in_word) words.push_back(word);
    return words;
}

// Locale-independent (the host runs inside MATLAB, Octave or Python, whose locale the user
// sets); a value beyond double's range is refused rather than taken as infinite.
double to_number(const std::string &text, const std::string &what) {
    double v = 0;
    if (!sinew::iotext::parse_double(text, v) ||
        (std::isinf(v) && sinew::iotext::lower(text).find("inf") == std::string::npos))
        throw HostError(what + ": expected a number, got '" + text + "'");
    return v;
}

std::vector<double> to_numbers(const std::string &text, const std::string &what) {
    std::vector<double> values;
    std::stringstream ss(text);
    std::string item;
    while (std::getline(ss, item, ',')) values.push_back(to_number(item, what));
    if (values.empty()) throw HostError(what + ": expected numbers, got '" + text + "'");
    return values;
}

std::vector<std::string> to_names(const std::string &text) {
    std::vector<std::string> names;
    std::stringstream ss(text);
    std::string item;
    while (std::getline(ss, item, ','))
        if (!item.empty()) names.push_back(item);
    return names;
}

int to_int(const std::string &text, const std::string &what) {
    double v = to_number(text, what);
    if (v != static_cast<double>(static_cast<long>(v)))
        throw HostError(what + ": expected an integer, got '" + text + "'");
    return static_cast<int>(v);
}

// "blk", "blk:2", "blk:1[3]", "blk:1[2:4]" (ports and elements 1-based, ranges inclusive).
SignalRef parse_ref(const std::string &text, const std::string &at) {
    SignalRef ref;
    std::string rest = text;
    size_t bracket = rest.find('[');
    std::string range;
    if (bracket != std::string::npos) {
        if (rest.back() != ']') throw HostError(at + "bad element range in '" + text + "'");
        range = rest.substr(bracket + 1, rest.size() - bracket - 2);
        rest = rest.substr(0, bracket);
    }
    size_t colon = rest.find(':');
    ref.block = rest.substr(0, colon);
    if (ref.block.empty()) throw HostError(at + "missing block name in '" + text + "'");
    if (colon != std::string::npos) {
        ref.port = to_int(rest.substr(colon + 1), at + "port of '" + text + "'") - 1;
        if (ref.port < 0) throw HostError(at + "ports count from 1 in '" + text + "'");
    }
    if (!range.empty()) {
        size_t c = range.find(':');
        int a = to_int(range.substr(0, c), at + "element of '" + text + "'");
        int b = c == std::string::npos
                    ? a
                    : to_int(range.substr(c + 1), at + "element of '" + text + "'");
        if (a < 1 || b < a)
            throw HostError(at + "bad element range in '" + text + "' (1-based, inclusive)");
        ref.first = a - 1;
        ref.count = b - a + 1;
    }
    return ref;
}

bool is_absolute(const std::string &p) {
    return !p.empty() && p[0] == '/';
}

std::string resolve_path(const std::string &base, const std::string &p) {
    if (p.empty() || base.empty() || is_absolute(p)) return p;
    return base + "/" + p;
}

const std::set<std::string> kPathKeys = {
    "file", "model_file", "controls_file", "initial_states_file", "external_loads_file", "module"};

}  // namespace

void apply_solver_setting(SolverOptions &o, const std::string &key, const std::string &value) {
    const std::string what = "solver " + key;
    const bool autov = value == "auto";
    if (key == "reltol") {
        o.reltol = autov ? 1e-3 : to_number(value, what);
    } else if (key == "abstol") {
        o.abstol = autov ? std::vector<double>{} : to_numbers(value, what);
    } else if (key == "max_step") {
        o.max_step = autov ? 0 : to_number(value, what);
    } else if (key == "initial_step") {
        o.initial_step = autov ? 0 : to_number(value, what);
    } else if (key == "fixed_step") {
        o.fixed_step = autov ? 0 : to_number(value, what);
    } else if (key == "min_step") {
        o.min_step = autov ? 0 : to_number(value, what);
    } else if (key == "max_steps") {
        o.max_steps = autov ? 10000000 : static_cast<long>(to_number(value, what));
    } else if (key == "auto_scale_abstol") {
        o.auto_scale_abstol = value == "on" || value == "1" || value == "true";
    } else {
        throw HostError(
            "unknown solver setting '" + key +
            "' (reltol, abstol, max_step, initial_step, fixed_step, min_step, max_steps)");
    }
}

Description parse_description(const std::string &text, const std::string &source,
                              const std::string &base_dir) {
    Description d;
    d.source = source;
    d.base_dir = base_dir;
    std::stringstream ss(text);
    std::string line;
    int number = 0;
    std::set<std::string> names;
    while (std::getline(ss, line)) {
        ++number;
        const std::string at = where(source, number);
        auto words = tokenize(line, at);
        if (words.empty()) continue;
        const std::string &kw = words[0];
        try {
            if (kw == "name") {
                if (words.size() != 2) throw HostError("name takes one word");
                d.name = words[1];
            } else if (kw == "time") {
                if (words.size() != 3) throw HostError("time takes the start and stop times");
                d.t0 = to_number(words[1], "start time");
                d.tf = to_number(words[2], "stop time");
                if (!(d.tf >= d.t0)) throw HostError("stop time is before start time");
            } else if (kw == "solver") {
                if (words.size() < 2)
                    throw HostError(
                        "solver needs a name (ode45, ode4, ode15s, ode113, ode23s, ode23tb)");
                d.solver.kind = parse_solver_kind(words[1]);
                for (size_t i = 2; i < words.size(); ++i) {
                    size_t eq = words[i].find('=');
                    if (eq == std::string::npos)
                        throw HostError("expected key=value, got '" + words[i] + "'");
                    apply_solver_setting(d.solver, words[i].substr(0, eq), words[i].substr(eq + 1));
                }
            } else if (kw == "block") {
                if (words.size() < 3) throw HostError("block takes a name and a type");
                BlockLine b;
                b.name = words[1];
                b.type = words[2];
                b.line = number;
                if (!names.insert(b.name).second)
                    throw HostError("a block named '" + b.name + "' exists already");
                for (size_t i = 3; i < words.size(); ++i) {
                    size_t eq = words[i].find('=');
                    if (eq == std::string::npos)
                        throw HostError("expected key=value, got '" + words[i] + "'");
                    std::string key = words[i].substr(0, eq), value = words[i].substr(eq + 1);
                    if (kPathKeys.count(key)) value = resolve_path(base_dir, value);
                    b.params[key] = value;
                }
                d.blocks.push_back(std::move(b));
            } else if (kw == "connect") {
                ConnectLine c;
                c.line = number;
                size_t arrow = 0;
                for (size_t i = 1; i < words.size(); ++i)
                    if (words[i] == "->") arrow = i;
                if (arrow < 2 || arrow + 2 != words.size())
                    throw HostError("connect takes SOURCE... -> DESTINATION[:PORT]");
                for (size_t i = 1; i < arrow; ++i) c.sources.push_back(parse_ref(words[i], ""));
                SignalRef dst = parse_ref(words[arrow + 1], "");
                if (dst.count >= 0) throw HostError("a destination takes no element range");
                c.dst = dst.block;
                c.dst_port = dst.port;
                d.connects.push_back(std::move(c));
            } else {
                throw HostError("unknown keyword '" + kw +
                                "' (name, time, solver, block, connect)");
            }
        } catch (const HostError &e) {
            std::string msg = e.what();
            if (msg.rfind(source, 0) == 0) throw;
            throw HostError(at + msg);
        }
    }
    return d;
}

Description read_description(const std::string &path) {
    std::ifstream f(path);
    if (!f) throw HostError(path + ": cannot open the diagram description");
    std::stringstream ss;
    ss << f.rdbuf();
    size_t slash = path.rfind('/');
    std::string base = slash == std::string::npos ? "." : path.substr(0, slash);
    if (base.empty()) base = "/";
    return parse_description(ss.str(), path, base);
}

std::string default_sfunction_module() {
    const char *env = std::getenv("SINEW_SFUNCTION");
    if (env != nullptr && *env != '\0') return env;
#ifdef SINEW_STUB_INSTALLED_SFUNCTION
    // An installed program: the module installed beside it, not the build tree's.
    const std::string installed = beside_executable(SINEW_STUB_INSTALLED_SFUNCTION);
    if (!installed.empty()) return installed;
#endif
    return SINEW_STUB_DEFAULT_SFUNCTION;
}

namespace {

class Params {
  public:
    Params(const BlockLine &b, const std::string &at) : b_(b), at_(at) {}
    bool has(const std::string &k) const { return b_.params.count(k) != 0; }
    std::string text(const std::string &k, const std::string &fallback = "") {
        used_.insert(k);
        auto it = b_.params.find(k);
        return it == b_.params.end() ? fallback : it->second;
    }
    std::string required(const std::string &k) {
        if (!has(k)) throw HostError(at_ + b_.type + " block '" + b_.name + "' needs " + k + "=");
        return text(k);
    }
    double number(const std::string &k, double fallback) {
        if (!has(k)) {
            used_.insert(k);
            return fallback;
        }
        return to_number(text(k), at_ + b_.name + "." + k);
    }
    std::vector<double> numbers(const std::string &k) {
        return to_numbers(required(k), at_ + b_.name + "." + k);
    }
    void check_all_used() const {
        for (const auto &kv : b_.params)
            if (!used_.count(kv.first))
                throw HostError(at_ + b_.type + " block '" + b_.name + "': unknown parameter '" +
                                kv.first + "'");
    }

  private:
    const BlockLine &b_;
    std::string at_;
    std::set<std::string> used_;
};

const char *const kSfunParams[6] = {"model_file",          "controls_file", "initial_states_file",
                                    "external_loads_file", "outputs",       "model_options"};

std::unique_ptr<Block> make_block(const BlockLine &b, const std::string &at,
                                  const BuildOptions &options) {
    Params p(b, at);
    std::unique_ptr<Block> block;
    const std::string &t = b.type;
    if (t == "constant") {
        block = std::make_unique<ConstantBlock>(b.name, p.numbers("value"));
    } else if (t == "step") {
        double time = p.number("time", 1.0);  // Simulink's default step time
        std::vector<double> before =
            p.has("before") ? p.numbers("before") : std::vector<double>{0.0};
        std::vector<double> after = p.has("after") ? p.numbers("after") : std::vector<double>{1.0};
        block = std::make_unique<StepBlock>(b.name, time, before, after);
    } else if (t == "table") {
        if (p.has("file")) {
            block =
                CurveSourceBlock::from_storage(b.name, p.text("file"), to_names(p.text("columns")));
        } else {
            CurveSourceBlock::Curve c;
            c.name = b.name;
            c.extrapolate = false;  // a table holds its end values
            const std::vector<double> times = p.numbers("times"), values = p.numbers("values");
            if (times.size() != values.size())
                throw HostError(at + "table '" + b.name + "': times and values differ in length");
            for (size_t i = 1; i < times.size(); ++i)
                if (times[i] < times[i - 1])
                    throw HostError(at + "table '" + b.name + "': times must increase");
            for (size_t i = 0; i < times.size(); ++i)
                c.nodes.push_back(sinew::ControlNode{times[i], values[i]});
            block = std::make_unique<CurveSourceBlock>(b.name, "table",
                                                       std::vector<CurveSourceBlock::Curve>{c});
        }
    } else if (t == "controlset") {
        auto cs =
            CurveSourceBlock::from_controls(b.name, p.required("file"), to_names(p.text("names")));
        if (p.has("for")) cs->set_for_block(p.text("for"));
        const std::string strict = p.text("strict", "off");
        if (strict != "on" && strict != "off")
            throw HostError(at + "controlset '" + b.name + "': strict=" + strict +
                            " (allowed: on, off)");
        cs->set_strict(strict == "on");
        if (p.has("names")) cs->report_missing();
        block = std::move(cs);
    } else if (t == "gain") {
        block = std::make_unique<GainBlock>(b.name, p.numbers("k"));
    } else if (t == "matrix") {
        block = std::make_unique<MatrixGainBlock>(b.name, static_cast<int>(p.number("rows", 1)),
                                                  p.numbers("k"));
    } else if (t == "sum") {
        block = std::make_unique<SumBlock>(b.name, p.text("signs", "++"));
    } else if (t == "saturation") {
        block =
            std::make_unique<SaturationBlock>(b.name, p.number("lo", -0.5), p.number("hi", 0.5));
    } else if (t == "pid") {
        block = std::make_unique<PidBlock>(b.name, p.number("kp", 1), p.number("ki", 0),
                                           p.number("kd", 0), p.number("n", 100));
    } else if (t == "random") {
        block = std::make_unique<RandomBlock>(b.name, p.number("lo", -1), p.number("hi", 1),
                                              p.number("period", 0.1),
                                              static_cast<std::uint64_t>(p.number("seed", 0)),
                                              static_cast<int>(p.number("width", 1)));
    } else if (t == "log") {
        block = std::make_unique<LoggerBlock>(b.name, p.text("file"), to_names(p.text("labels")));
    } else if (t == "sfunction") {
        std::string module = p.text("module", options.default_sfunction);
        if (module.empty())
            throw HostError(at + "sfunction '" + b.name +
                            "': no module= and no default S-function module");
        std::vector<std::string> params;
        for (const char *k : kSfunParams) params.push_back(p.text(k));
        if (p.has("params")) {
            int n = static_cast<int>(p.number("params", 6));
            if (n < 0) n = 0;
            params.resize(static_cast<size_t>(n));
        }
        auto s = std::make_unique<SfunctionBlock>(b.name, module, params);
        s->set_recording(options.record_calls);
        block = std::move(s);
    } else {
        throw HostError(
            at + "unknown block type '" + t +
            "' (constant, step, table, controlset, gain, matrix, sum, saturation, pid, random, "
            "log, sfunction)");
    }
    p.check_all_used();
    return block;
}

}  // namespace

void build_diagram(const Description &d, Diagram &diagram, const BuildOptions &options) {
    for (const auto &b : d.blocks) {
        const std::string at = where(d.source, b.line);
        try {
            diagram.add(make_block(b, at, options));
        } catch (const HostError &e) {
            std::string msg = e.what();
            if (msg.rfind(d.source, 0) == 0) throw;
            throw HostError(at + msg);
        }
    }
    for (const auto &c : d.connects) {
        try {
            diagram.connect(c.dst, c.dst_port, c.sources);
        } catch (const HostError &e) {
            throw HostError(where(d.source, c.line) + e.what());
        }
    }
}

}  // namespace sinew::stub
