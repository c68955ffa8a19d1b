#include "fmi2_importer.h"

#include <dlfcn.h>
#include <sys/stat.h>
#include <tinyxml2.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdarg>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

namespace fmihost {

namespace {

// ---- zip (stored entries) ----------------------------------------------------------------

uint32_t get16(const std::string &b, size_t at) {
    return static_cast<unsigned char>(b[at]) | (static_cast<unsigned char>(b[at + 1]) << 8);
}
uint32_t get32(const std::string &b, size_t at) {
    return get16(b, at) | (get16(b, at + 2) << 16);
}

uint32_t crc32(const char *data, size_t n) {
    uint32_t c = 0xFFFFFFFFu;
    for (size_t i = 0; i < n; ++i) {
        c ^= static_cast<unsigned char>(data[i]);
        for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    }
    return c ^ 0xFFFFFFFFu;
}

void make_dirs(const std::string &path) {
    for (size_t i = 1; i <= path.size(); ++i) {
        if (i == path.size() || path[i] == '/') {
            std::string part = path.substr(0, i);
            if (mkdir(part.c_str(), 0755) != 0 && errno != EEXIST)
                throw ImportError("cannot create folder " + part + ": " + std::strerror(errno));
        }
    }
}

std::string read_all(const std::string &path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw ImportError(path + ": cannot open file");
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

// ---- the logger: prints, and keeps the last error for the exception -------------------

struct LogSink {
    std::string last_error;
    std::string last_message;
    bool echo = true;
    long warnings = 0;
};

void logger(fmi2ComponentEnvironment env, fmi2String instance, fmi2Status status,
            fmi2String category, fmi2String format, ...) {
    char text[8192];
    va_list args;
    va_start(args, format);
    std::vsnprintf(text, sizeof text, format ? format : "", args);
    va_end(args);
    auto *sink = static_cast<LogSink *>(env);
    static const char *names[] = {"OK", "Warning", "Discard", "Error", "Fatal", "Pending"};
    const char *sname = status >= fmi2OK && status <= fmi2Pending ? names[status] : "?";
    if (sink) {
        sink->last_message = text;
        if (status >= fmi2Error) sink->last_error = text;
        if (status == fmi2Warning) ++sink->warnings;
        if (!sink->echo) return;
    }
    std::fprintf(stderr, "fmu %s [%s] %s: %s\n", instance ? instance : "", sname,
                 category ? category : "", text);
}

template <typename F>
void load_symbol(void *handle, const char *name, F *&out, const std::string &so) {
    out = reinterpret_cast<F *>(dlsym(handle, name));
    if (!out) throw ImportError(so + ": the FMU binary does not export " + name);
}

}  // namespace

void unzip_stored(const std::string &zip_path, const std::string &dir) {
    const std::string z = read_all(zip_path);
    // The end-of-central-directory record: the last signature within the final 64 KiB + 22.
    size_t eocd = std::string::npos;
    for (size_t i = z.size() >= 22 ? z.size() - 22 : 0;; --i) {
        if (get32(z, i) == 0x06054b50u) {
            eocd = i;
            break;
        }
        if (i == 0 || z.size() - i > 65557) break;
    }
    if (z.size() < 22 || eocd == std::string::npos)
        throw ImportError(zip_path + ": not a zip archive (no end of central directory)");
    const uint32_t count = get16(z, eocd + 10);
    size_t at = get32(z, eocd + 16);
    for (uint32_t k = 0; k < count; ++k) {
        if (at + 46 > z.size() || get32(z, at) != 0x02014b50u)
            throw ImportError(zip_path + ": damaged central directory");
        const uint32_t method = get16(z, at + 10), crc = get32(z, at + 16);
        const uint32_t csize = get32(z, at + 20), usize = get32(z, at + 24);
        const uint32_t nlen = get16(z, at + 28), xlen = get16(z, at + 30), clen = get16(z, at + 32);
        const uint32_t local = get32(z, at + 42);
        const std::string name = z.substr(at + 46, nlen);
        at += 46 + nlen + xlen + clen;
        if (name.empty() || name[0] == '/' || name.find("..") != std::string::npos)
            throw ImportError(zip_path + ": refusing entry name '" + name + "'");
        const std::string target = dir + "/" + name;
        if (name.back() == '/') {
            make_dirs(target);
            continue;
        }
        if (method != 0)
            throw ImportError(zip_path + ": entry " + name + " is compressed (method " +
                              std::to_string(method) +
                              "); this importer reads stored entries: unzip the FMU and give the "
                              "folder instead");
        if (local + 30 > z.size() || get32(z, local) != 0x04034b50u)
            throw ImportError(zip_path + ": damaged local header of " + name);
        const size_t data = local + 30 + get16(z, local + 26) + get16(z, local + 28);
        if (csize != usize || data + usize > z.size())
            throw ImportError(zip_path + ": bad sizes for " + name);
        if (crc32(z.data() + data, usize) != crc)
            throw ImportError(zip_path + ": CRC mismatch for " + name);
        auto slash = target.find_last_of('/');
        make_dirs(target.substr(0, slash));
        std::ofstream out(target, std::ios::binary | std::ios::trunc);
        out.write(z.data() + data, usize);
        if (!out) throw ImportError("cannot write " + target);
    }
}

Description read_description(const std::string &path) {
    tinyxml2::XMLDocument doc;
    if (doc.LoadFile(path.c_str()) != tinyxml2::XML_SUCCESS)
        throw ImportError(path + ": " + (doc.ErrorStr() ? doc.ErrorStr() : "cannot read"));
    const auto *root = doc.FirstChildElement("fmiModelDescription");
    if (!root) throw ImportError(path + ": no <fmiModelDescription>");
    Description d;
    auto attr = [](const tinyxml2::XMLElement *e, const char *name) {
        const char *v = e->Attribute(name);
        return std::string(v ? v : "");
    };
    d.fmi_version = attr(root, "fmiVersion");
    d.model_name = attr(root, "modelName");
    d.guid = attr(root, "guid");
    d.number_of_event_indicators = root->IntAttribute("numberOfEventIndicators", 0);
    if (d.fmi_version != "2.0")
        throw ImportError(path + ": fmiVersion '" + d.fmi_version + "', this importer reads 2.0");
    const auto *me = root->FirstChildElement("ModelExchange");
    if (!me) throw ImportError(path + ": no <ModelExchange> (not a Model Exchange FMU)");
    d.model_identifier = attr(me, "modelIdentifier");
    const auto *vars = root->FirstChildElement("ModelVariables");
    if (!vars) throw ImportError(path + ": no <ModelVariables>");
    for (const auto *v = vars->FirstChildElement("ScalarVariable"); v;
         v = v->NextSiblingElement("ScalarVariable")) {
        Variable var;
        var.name = attr(v, "name");
        var.vr = v->UnsignedAttribute("valueReference", 0);
        var.causality = attr(v, "causality");
        if (var.causality.empty()) var.causality = "local";
        if (const auto *real = v->FirstChildElement("Real")) {
            var.has_start = real->Attribute("start") != nullptr;
            var.start = real->DoubleAttribute("start", 0.0);
            var.derivative_of = real->IntAttribute("derivative", 0);
        }
        const int index = static_cast<int>(d.variables.size());
        if (var.causality == "input") d.inputs.push_back(index);
        if (var.causality == "output") d.outputs.push_back(index);
        d.variables.push_back(var);
    }
    const auto *structure = root->FirstChildElement("ModelStructure");
    const auto *ders = structure ? structure->FirstChildElement("Derivatives") : nullptr;
    for (const auto *u = ders ? ders->FirstChildElement("Unknown") : nullptr; u;
         u = u->NextSiblingElement("Unknown")) {
        const int index = u->IntAttribute("index", 0);
        if (index < 1 || index > static_cast<int>(d.variables.size()))
            throw ImportError(path + ": Derivatives/Unknown index " + std::to_string(index) +
                              " out of range");
        const Variable &der = d.variables[index - 1];
        if (der.derivative_of < 1 || der.derivative_of > static_cast<int>(d.variables.size()))
            throw ImportError(path + ": '" + der.name + "' has no valid derivative attribute");
        d.derivatives.push_back(index - 1);
        d.states.push_back(der.derivative_of - 1);
    }
    return d;
}

Binary::Binary(const std::string &so) {
    handle = dlopen(so.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) throw ImportError(std::string("dlopen: ") + dlerror());
    load_symbol(handle, "fmi2Instantiate", instantiate, so);
    load_symbol(handle, "fmi2FreeInstance", free_instance, so);
    load_symbol(handle, "fmi2SetDebugLogging", set_debug_logging, so);
    load_symbol(handle, "fmi2SetupExperiment", setup_experiment, so);
    load_symbol(handle, "fmi2EnterInitializationMode", enter_initialization_mode, so);
    load_symbol(handle, "fmi2ExitInitializationMode", exit_initialization_mode, so);
    load_symbol(handle, "fmi2Terminate", terminate, so);
    load_symbol(handle, "fmi2GetReal", get_real, so);
    load_symbol(handle, "fmi2SetReal", set_real, so);
    load_symbol(handle, "fmi2EnterEventMode", enter_event_mode, so);
    load_symbol(handle, "fmi2NewDiscreteStates", new_discrete_states, so);
    load_symbol(handle, "fmi2EnterContinuousTimeMode", enter_continuous_time_mode, so);
    load_symbol(handle, "fmi2CompletedIntegratorStep", completed_integrator_step, so);
    load_symbol(handle, "fmi2SetTime", set_time, so);
    load_symbol(handle, "fmi2SetContinuousStates", set_continuous_states, so);
    load_symbol(handle, "fmi2GetContinuousStates", get_continuous_states, so);
    load_symbol(handle, "fmi2GetDerivatives", get_derivatives, so);
    load_symbol(handle, "fmi2GetEventIndicators", get_event_indicators, so);
    load_symbol(handle, "fmi2GetVersion", get_version, so);
    load_symbol(handle, "fmi2GetTypesPlatform", get_types_platform, so);
}

Binary::~Binary() {
    if (handle) dlclose(handle);
}

namespace {

// One simulation: the component, its inputs, and the evaluation f(t, x) the integrator uses.
class Simulation {
  public:
    Simulation(const std::string &dir, const Description &d, const RunOptions &o)
        : bin_(dir + "/binaries/linux64/" + d.model_identifier + ".so") {
        sink_.echo = true;
        callbacks_.logger = logger;
        callbacks_.componentEnvironment = &sink_;
        if (std::string(bin_.get_version()) != "2.0")
            throw ImportError("the FMU binary reports FMI version " +
                              std::string(bin_.get_version()));
        const std::string uri =
            o.resource_uri.empty() ? "file://" + dir + "/resources" : o.resource_uri;
        c_ =
            bin_.instantiate(d.model_identifier.c_str(), fmi2ModelExchange, d.guid.c_str(),
                             uri.c_str(), &callbacks_, fmi2False, o.logging ? fmi2True : fmi2False);
        if (!c_) throw ImportError("fmi2Instantiate failed: " + sink_.last_error);
        n_ = d.states.size();
        for (int i : d.inputs) {
            input_vr_.push_back(d.variables[i].vr);
            std::function<double(double)> f;
            const double start = d.variables[i].start;
            if (!(o.input_source && o.input_source(d.variables[i].name, f)))
                f = [start](double) { return start; };
            input_fn_.push_back(f);
        }
        u_.resize(input_vr_.size());
    }
    ~Simulation() {
        if (c_) {
            // fmi2Terminate is allowed only in event and continuous-time mode.
            if (running_ && !failed_) bin_.terminate(c_);
            bin_.free_instance(c_);
        }
    }

    void check(fmi2Status s, const char *call) {
        if (s == fmi2Warning) ++warnings_;
        failed_ = failed_ || s > fmi2Discard;
        if (s > fmi2Discard) throw ImportError(std::string(call) + " failed: " + sink_.last_error);
    }

    void set_inputs(double t) {
        for (size_t i = 0; i < u_.size(); ++i) u_[i] = input_fn_[i](t);
        if (!u_.empty())
            check(bin_.set_real(c_, input_vr_.data(), u_.size(), u_.data()), "fmi2SetReal(inputs)");
    }

    // x0 after initialization, in continuous-state order.
    std::vector<double> initialize(double t0, double tstop) {
        check(bin_.setup_experiment(c_, fmi2False, 0.0, t0, fmi2True, tstop),
              "fmi2SetupExperiment");
        check(bin_.enter_initialization_mode(c_), "fmi2EnterInitializationMode");
        set_inputs(t0);
        check(bin_.exit_initialization_mode(c_), "fmi2ExitInitializationMode");
        running_ = true;
        settle_event();
        check(bin_.enter_continuous_time_mode(c_), "fmi2EnterContinuousTimeMode");
        std::vector<double> x(n_);
        check(bin_.get_continuous_states(c_, x.data(), n_), "fmi2GetContinuousStates");
        return x;
    }

    void settle_event() {
        fmi2EventInfo info{};
        info.newDiscreteStatesNeeded = fmi2True;
        while (info.newDiscreteStatesNeeded) {
            check(bin_.new_discrete_states(c_, &info), "fmi2NewDiscreteStates");
            if (info.terminateSimulation) throw ImportError("the FMU asked to terminate");
        }
    }

    // f(t, x): false when the FMU discards x (the step must shrink).
    bool derivatives(double t, const double *x, double *xdot) {
        ++evaluations_;
        check(bin_.set_time(c_, t), "fmi2SetTime");
        set_inputs(t);
        check(bin_.set_continuous_states(c_, x, n_), "fmi2SetContinuousStates");
        fmi2Status s = bin_.get_derivatives(c_, xdot, n_);
        if (s == fmi2Discard) return false;
        check(s, "fmi2GetDerivatives");
        for (size_t i = 0; i < n_; ++i)
            if (!std::isfinite(xdot[i])) return false;
        return true;
    }

    // After an accepted step: true if the FMU changed x at an event (x is re-read).
    bool completed_step(double t, double *x) {
        fmi2Boolean enter_event = fmi2False, terminate = fmi2False;
        check(bin_.set_time(c_, t), "fmi2SetTime");
        check(bin_.set_continuous_states(c_, x, n_), "fmi2SetContinuousStates");
        check(bin_.completed_integrator_step(c_, fmi2True, &enter_event, &terminate),
              "fmi2CompletedIntegratorStep");
        if (terminate) throw ImportError("the FMU asked to terminate");
        if (!enter_event) return false;
        check(bin_.enter_event_mode(c_), "fmi2EnterEventMode");
        settle_event();
        check(bin_.enter_continuous_time_mode(c_), "fmi2EnterContinuousTimeMode");
        check(bin_.get_continuous_states(c_, x, n_), "fmi2GetContinuousStates");
        return true;
    }

    size_t n() const { return n_; }
    long evaluations() const { return evaluations_; }
    long warnings() const { return warnings_; }

  private:
    Binary bin_;
    LogSink sink_;
    fmi2CallbackFunctions callbacks_{};
    fmi2Component c_ = nullptr;
    bool running_ = false, failed_ = false;  // past initialization; a call failed
    size_t n_ = 0;
    std::vector<fmi2ValueReference> input_vr_;
    std::vector<std::function<double(double)>> input_fn_;
    std::vector<double> u_;
    long evaluations_ = 0, warnings_ = 0;
};

// Dormand-Prince 5(4) coefficients (Dormand & Prince 1980), FSAL.
constexpr double c2 = 1.0 / 5, c3 = 3.0 / 10, c4 = 4.0 / 5, c5 = 8.0 / 9;
constexpr double a21 = 1.0 / 5;
constexpr double a31 = 3.0 / 40, a32 = 9.0 / 40;
constexpr double a41 = 44.0 / 45, a42 = -56.0 / 15, a43 = 32.0 / 9;
constexpr double a51 = 19372.0 / 6561, a52 = -25360.0 / 2187, a53 = 64448.0 / 6561,
                 a54 = -212.0 / 729;
constexpr double a61 = 9017.0 / 3168, a62 = -355.0 / 33, a63 = 46732.0 / 5247, a64 = 49.0 / 176,
                 a65 = -5103.0 / 18656;
constexpr double b1 = 35.0 / 384, b3 = 500.0 / 1113, b4 = 125.0 / 192, b5 = -2187.0 / 6784,
                 b6 = 11.0 / 84;
// Error coefficients: 5th-order minus 4th-order weights.
constexpr double e1 = 71.0 / 57600, e3 = -71.0 / 16695, e4 = 71.0 / 1920, e5 = -17253.0 / 339200,
                 e6 = 22.0 / 525, e7 = -1.0 / 40;

// A Dormand-Prince step's stage derivatives k1..k7, stage point y and solution xn.
struct DopriStages {
    std::vector<double> k1, k2, k3, k4, k5, k6, k7, y, xn;
    explicit DopriStages(size_t n) : k1(n), k2(n), k3(n), k4(n), k5(n), k6(n), k7(n), y(n), xn(n) {}
};

// The stages of a step of size h from (t, x), k1 given, and the solution xn with its
// derivative k7 (first same as last); false if the FMU discards an evaluation.
bool dopri_step(Simulation &sim, double t, double h, const std::vector<double> &x, DopriStages &w) {
    const size_t n = x.size();
    auto stage = [&](std::vector<double> &out, double ts, auto &&combine) {
        for (size_t i = 0; i < n; ++i) w.y[i] = x[i] + h * combine(i);
        return sim.derivatives(ts, w.y.data(), out.data());
    };
    const auto &k1 = w.k1, &k2 = w.k2, &k3 = w.k3, &k4 = w.k4, &k5 = w.k5, &k6 = w.k6;
    const bool ok =
        stage(w.k2, t + c2 * h, [&](size_t i) { return a21 * k1[i]; }) &&
        stage(w.k3, t + c3 * h, [&](size_t i) { return a31 * k1[i] + a32 * k2[i]; }) &&
        stage(w.k4, t + c4 * h,
              [&](size_t i) { return a41 * k1[i] + a42 * k2[i] + a43 * k3[i]; }) &&
        stage(w.k5, t + c5 * h,
              [&](size_t i) { return a51 * k1[i] + a52 * k2[i] + a53 * k3[i] + a54 * k4[i]; }) &&
        stage(w.k6, t + h, [&](size_t i) {
            return a61 * k1[i] + a62 * k2[i] + a63 * k3[i] + a64 * k4[i] + a65 * k5[i];
        });
    if (!ok) return false;
    for (size_t i = 0; i < n; ++i)
        w.xn[i] = x[i] + h * (b1 * k1[i] + b3 * k3[i] + b4 * k4[i] + b5 * k5[i] + b6 * k6[i]);
    return sim.derivatives(t + h, w.xn.data(), w.k7.data());
}

// The step's error estimate, RMS over the states of its size relative to the tolerance.
double dopri_error(double h, const std::vector<double> &x, const DopriStages &w, double tolerance) {
    const size_t n = x.size();
    double err = 0;
    for (size_t i = 0; i < n; ++i) {
        const double e = h * (e1 * w.k1[i] + e3 * w.k3[i] + e4 * w.k4[i] + e5 * w.k5[i] +
                              e6 * w.k6[i] + e7 * w.k7[i]);
        const double scale = tolerance + tolerance * std::max(std::fabs(x[i]), std::fabs(w.xn[i]));
        err += (e / scale) * (e / scale);
    }
    return std::sqrt(err / static_cast<double>(n ? n : 1));
}

}  // namespace

RunResult run(const std::string &dir, const Description &d, const RunOptions &o) {
    if (d.number_of_event_indicators != 0)
        throw ImportError("this importer does not handle state events (numberOfEventIndicators " +
                          std::to_string(d.number_of_event_indicators) + ")");
    Simulation sim(dir, d, o);
    RunResult r;
    for (int i : d.states) r.state_names.push_back(d.variables[i].name);
    const size_t n = sim.n();
    std::vector<double> x = sim.initialize(o.start, o.stop);
    DopriStages w(n);
    double t = o.start;
    auto record = [&](double time) {
        std::vector<double> row{time};
        row.insert(row.end(), x.begin(), x.end());
        r.rows.push_back(std::move(row));
    };
    record(t);
    if (!sim.derivatives(t, x.data(), w.k1.data()))
        throw ImportError("the FMU cannot evaluate its initial state");
    double h = o.initial_step;
    double next_report = o.report_interval > 0 ? o.start + o.report_interval : o.stop;
    int report_index = 1;
    double h_free = h;           // the step size before clipping to a report time
    bool clipped_retry = false;  // the current clipped step was rejected or discarded before
    const double eps = 1e-12 * std::max(1.0, std::fabs(o.stop));
    while (t < o.stop - eps) {
        if (r.steps + r.rejected > o.max_steps)
            throw ImportError("more than " + std::to_string(o.max_steps) + " steps");
        if (o.max_step > 0) h = std::min(h, o.max_step);
        const double target = std::min(next_report, o.stop);
        bool to_target = false;
        if (!clipped_retry) h_free = h;
        if (t + h >= target - eps) {
            h = target - t;
            to_target = true;
        }
        const bool ok = dopri_step(sim, t, h, x, w);
        if (!ok) {  // discarded: retry smaller
            ++r.discarded;
            clipped_retry = to_target;
            h *= 0.25;
            if (h < 1e-14) throw ImportError("step size underflow at t = " + std::to_string(t));
            continue;
        }
        const double err = dopri_error(h, x, w, o.tolerance);
        const double factor =
            err == 0 ? 5.0 : std::min(5.0, std::max(0.2, 0.9 * std::pow(err, -0.2)));
        if (err > 1.0) {
            ++r.rejected;
            clipped_retry = to_target;
            h *= std::min(1.0, factor);
            continue;
        }
        const double h_used = h;
        t = to_target ? target : t + h;
        x = w.xn;
        w.k1 = w.k7;  // first same as last
        ++r.steps;
        if (sim.completed_step(t, x.data())) {
            if (!sim.derivatives(t, x.data(), w.k1.data()))
                throw ImportError("the FMU cannot evaluate its state after an event");
        }
        if (to_target) {
            record(t);
            next_report =
                o.report_interval > 0 ? o.start + (++report_index) * o.report_interval : o.stop;
            if (next_report > o.stop - eps) next_report = o.stop;
            // A short step to hit a report time says nothing about the step size: go back to
            // the size the error control had before clipping, unless the clipped step failed.
            h = clipped_retry ? h_used * factor : std::max(h_free, h_used * factor);
        } else {
            h = h_used * factor;
        }
        clipped_retry = false;
    }
    r.evaluations = sim.evaluations();
    r.warnings = sim.warnings();
    return r;
}

}  // namespace fmihost
