// The stub host's blocks; see blocks.h.
#include "blocks.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>

#include "host_error.h"
#include "io/controls_file.h"
#include "io/storage.h"
#include "model/error.h"
#include "sfunction_block.h"

namespace sinew::stub {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::vector<double> expand(const std::vector<double> &v, size_t n) {
    if (v.size() == n) return v;
    if (v.size() == 1) return std::vector<double>(n, v[0]);
    throw HostError("a parameter has " + std::to_string(v.size()) + " values, expected 1 or " +
                    std::to_string(n));
}

// The controls or table columns a reader gives, or a HostError naming the block.
template <typename Read>
std::vector<CurveSourceBlock::Curve> read_curves(const char *type, const std::string &block,
                                                 Read &&read) {
    try {
        return read().controls;
    } catch (const sinew::Error &e) {
        throw HostError(std::string(type) + " '" + block + "': " + e.what());
    }
}

}  // namespace

// ---- constant, step ---------------------------------------------------------------------------

ConstantBlock::ConstantBlock(std::string name, std::vector<double> value)
    : Block(std::move(name)), value_(std::move(value)) {
    if (value_.empty()) throw HostError("constant '" + this->name() + "': no value");
}
std::vector<int> ConstantBlock::declare() {
    return {static_cast<int>(value_.size())};
}
std::vector<int> ConstantBlock::set_input_widths(const std::vector<int> &) {
    return declare();
}
void ConstantBlock::outputs(double, const double *, bool) {
    out[0] = value_;
}

StepBlock::StepBlock(std::string name, double time, std::vector<double> before,
                     std::vector<double> after)
    : Block(std::move(name)), time_(time) {
    size_t n = std::max(before.size(), after.size());
    before_ = expand(before, n);
    after_ = expand(after, n);
}
std::vector<int> StepBlock::declare() {
    return {static_cast<int>(before_.size())};
}
std::vector<int> StepBlock::set_input_widths(const std::vector<int> &) {
    return declare();
}
void StepBlock::outputs(double t, const double *, bool major) {
    if (major) switched_ = t >= time_;
    out[0] = switched_ ? after_ : before_;
}
double StepBlock::next_breakpoint(double t) const {
    return t < time_ ? time_ : kInf;
}

// ---- curves -----------------------------------------------------------------------------------

CurveSourceBlock::CurveSourceBlock(std::string name, const char *type, std::vector<Curve> curves)
    : Block(std::move(name)), type_(type), curves_(std::move(curves)) {}

std::unique_ptr<CurveSourceBlock> CurveSourceBlock::from_controls(
    std::string name, const std::string &path, const std::vector<std::string> &names) {
    auto curves = read_curves("controlset", name, [&] { return sinew::read_controls_file(path); });
    auto block =
        std::make_unique<CurveSourceBlock>(std::move(name), "controlset", std::move(curves));
    if (!names.empty()) block->reorder(names);
    return block;
}

std::unique_ptr<CurveSourceBlock> CurveSourceBlock::from_storage(
    std::string name, const std::string &path, const std::vector<std::string> &columns) {
    auto curves = read_curves(
        "table", name, [&] { return sinew::controls_from_table(sinew::read_storage(path), path); });
    std::vector<Curve> chosen;
    if (columns.empty()) {
        chosen = std::move(curves);
    } else {
        for (const auto &c : columns) {
            auto it = std::find_if(curves.begin(), curves.end(),
                                   [&](const Curve &k) { return k.name == c; });
            if (it == curves.end())
                throw HostError("table '" + name + "': " + path + " has no column '" + c + "'");
            chosen.push_back(*it);
        }
    }
    return std::make_unique<CurveSourceBlock>(std::move(name), "table", std::move(chosen));
}

void CurveSourceBlock::reorder(const std::vector<std::string> &names) {
    std::vector<Curve> ordered;
    missing_.clear();
    for (const auto &n : names) {
        auto it = std::find_if(curves_.begin(), curves_.end(), [&](const Curve &k) {
            return k.name == n || sinew::control_target(k.name) == n;
        });
        if (it != curves_.end()) {
            ordered.push_back(*it);
            ordered.back().name = n;
        } else {
            Curve zero;
            zero.name = n;
            zero.nodes = {sinew::ControlNode{0.0, 0.0}};
            ordered.push_back(zero);
            missing_.push_back(n);
        }
    }
    curves_ = std::move(ordered);
}

void CurveSourceBlock::report_missing() const {
    if (missing_.empty()) return;
    std::string list;
    for (const auto &m : missing_) list += (list.empty() ? "" : ", ") + m;
    const char *plural = missing_.size() > 1 ? "s" : "";
    if (strict_)
        throw HostError("controlset '" + name() + "': no control for input" + plural + " " + list +
                        " (strict=on)");
    std::fprintf(stderr,
                 "Warning: %s: no control for input%s %s; they get 0 (strict=on makes this an "
                 "error)\n",
                 name().c_str(), plural, list.c_str());
}

void CurveSourceBlock::resolve(Diagram &diagram) {
    if (for_block_.empty()) return;
    auto *s = dynamic_cast<SfunctionBlock *>(diagram.find(for_block_));
    if (s == nullptr)
        throw HostError("controlset '" + name() + "': for=" + for_block_ +
                        " is not an sfunction block");
    auto names = s->model_input_names();
    if (names.empty())
        throw HostError("controlset '" + name() + "': cannot read the input names of '" +
                        for_block_ +
                        "' (its model does not load, or the module is not sinew_sfun)");
    reorder(names);
    resolved_ = true;
    report_missing();
}

std::vector<int> CurveSourceBlock::declare() {
    if (curves_.empty()) throw HostError(std::string(type_) + " '" + name() + "': no curves");
    // Ordered for an S-function's inputs, the width is that model's input count, known only
    // once resolve() has run (after every declaration): until then it follows.
    if (!for_block_.empty() && !resolved_) return {-1};
    return {static_cast<int>(curves_.size())};
}
std::vector<int> CurveSourceBlock::set_input_widths(const std::vector<int> &) {
    return declare();
}
void CurveSourceBlock::outputs(double t, const double *, bool) {
    for (size_t i = 0; i < curves_.size(); ++i) out[0][i] = curves_[i].value(t);
}
std::string CurveSourceBlock::output_label(int port, int i) const {
    if (port == 0 && i < static_cast<int>(curves_.size()))
        return curves_[static_cast<size_t>(i)].name;
    return Block::output_label(port, i);
}

// ---- math -------------------------------------------------------------------------------------

GainBlock::GainBlock(std::string name, std::vector<double> k)
    : Block(std::move(name)), k_(std::move(k)) {
    if (k_.empty()) throw HostError("gain '" + this->name() + "': no k");
}
std::vector<int> GainBlock::declare() {
    return {-1};
}
std::vector<int> GainBlock::set_input_widths(const std::vector<int> &w) {
    try {
        k_ = expand(k_, static_cast<size_t>(w[0]));
    } catch (const HostError &e) {
        throw HostError("gain '" + name() + "': k: " + e.what());
    }
    return {w[0]};
}
void GainBlock::outputs(double, const double *, bool) {
    for (size_t i = 0; i < out[0].size(); ++i) out[0][i] = k_[i] * *in[0][i];
}

MatrixGainBlock::MatrixGainBlock(std::string name, int rows, std::vector<double> k)
    : Block(std::move(name)), rows_(rows), k_(std::move(k)) {
    if (rows_ < 1) throw HostError("matrix '" + this->name() + "': rows must be >= 1");
    if (k_.empty() || k_.size() % static_cast<size_t>(rows_) != 0)
        throw HostError("matrix '" + this->name() + "': k has " + std::to_string(k_.size()) +
                        " values, not a multiple of rows=" + std::to_string(rows_));
}
std::vector<int> MatrixGainBlock::declare() {
    return {rows_};
}
std::vector<int> MatrixGainBlock::set_input_widths(const std::vector<int> &w) {
    cols_ = static_cast<int>(k_.size()) / rows_;
    if (w[0] != cols_)
        throw HostError("matrix '" + name() + "': K is " + std::to_string(rows_) + " x " +
                        std::to_string(cols_) + ", but the input has width " +
                        std::to_string(w[0]));
    return {rows_};
}
void MatrixGainBlock::outputs(double, const double *, bool) {
    for (int r = 0; r < rows_; ++r) {
        double s = 0;
        const double *row = k_.data() + static_cast<size_t>(r) * static_cast<size_t>(cols_);
        for (int c = 0; c < cols_; ++c) s += row[c] * *in[0][static_cast<size_t>(c)];
        out[0][static_cast<size_t>(r)] = s;
    }
}

SumBlock::SumBlock(std::string name, std::string signs)
    : Block(std::move(name)), signs_(std::move(signs)) {
    if (signs_.empty() || signs_.find_first_not_of("+-") != std::string::npos)
        throw HostError("sum '" + this->name() + "': signs must be a string of + and -, got '" +
                        signs_ + "'");
}
std::vector<int> SumBlock::declare() {
    return {-1};
}
std::vector<int> SumBlock::set_input_widths(const std::vector<int> &w) {
    width_ = 1;
    for (int x : w) width_ = std::max(width_, x);
    for (size_t p = 0; p < w.size(); ++p)
        if (w[p] != width_ && w[p] != 1)
            throw HostError("sum '" + name() + "': input " + std::to_string(p + 1) + " has width " +
                            std::to_string(w[p]) + ", expected 1 or " + std::to_string(width_));
    return {width_};
}
void SumBlock::outputs(double, const double *, bool) {
    for (int i = 0; i < width_; ++i) {
        double s = 0;
        for (size_t p = 0; p < signs_.size(); ++p) {
            const auto &ptrs = in[p];
            if (ptrs.empty()) continue;
            double v = *ptrs[ptrs.size() == 1 ? 0 : static_cast<size_t>(i)];
            s += signs_[p] == '-' ? -v : v;
        }
        out[0][static_cast<size_t>(i)] = s;
    }
}

SaturationBlock::SaturationBlock(std::string name, double lo, double hi)
    : Block(std::move(name)), lo_(lo), hi_(hi) {
    if (!(lo_ <= hi_)) throw HostError("saturation '" + this->name() + "': lo must be <= hi");
}
std::vector<int> SaturationBlock::declare() {
    return {-1};
}
std::vector<int> SaturationBlock::set_input_widths(const std::vector<int> &w) {
    return {w[0]};
}
void SaturationBlock::outputs(double, const double *, bool) {
    for (size_t i = 0; i < out[0].size(); ++i) out[0][i] = std::min(hi_, std::max(lo_, *in[0][i]));
}

PidBlock::PidBlock(std::string name, double kp, double ki, double kd, double n)
    : Block(std::move(name)), kp_(kp), ki_(ki), kd_(kd), n_(n) {
    if (kd_ != 0 && !(n_ > 0))
        throw HostError("pid '" + this->name() + "': the filter coefficient N must be > 0");
}
std::vector<int> PidBlock::declare() {
    return {-1};
}
std::vector<int> PidBlock::set_input_widths(const std::vector<int> &w) {
    width_ = w[0];
    return {w[0]};
}
void PidBlock::outputs(double, const double *x, bool) {
    for (int i = 0; i < width_; ++i) {
        double e = *in[0][static_cast<size_t>(i)];
        double integral = x[2 * i], filter = x[2 * i + 1];
        double d = kd_ != 0 ? kd_ * n_ * (e - filter) : 0.0;
        out[0][static_cast<size_t>(i)] = kp_ * e + ki_ * integral + d;
    }
}
void PidBlock::derivatives(double, const double *x, double *dx) {
    for (int i = 0; i < width_; ++i) {
        double e = *in[0][static_cast<size_t>(i)];
        dx[2 * i] = e;
        dx[2 * i + 1] = kd_ != 0 ? n_ * (e - x[2 * i + 1]) : 0.0;
    }
}

// ---- random -----------------------------------------------------------------------------------

RandomBlock::RandomBlock(std::string name, double lo, double hi, double period, std::uint64_t seed,
                         int width)
    : Block(std::move(name)), lo_(lo), hi_(hi), period_(period), seed_(seed), width_(width) {
    if (!(period_ > 0)) throw HostError("random '" + this->name() + "': period must be > 0");
    if (!(lo_ <= hi_)) throw HostError("random '" + this->name() + "': lo must be <= hi");
    if (width_ < 1) throw HostError("random '" + this->name() + "': width must be >= 1");
}
std::vector<int> RandomBlock::declare() {
    return {width_};
}
std::vector<int> RandomBlock::set_input_widths(const std::vector<int> &) {
    return declare();
}
void RandomBlock::configure(double t0, double) {
    t0_ = t0;
    interval_ = -1;
}
long RandomBlock::interval_at(double t) const {
    return static_cast<long>(std::floor((t - t0_) / period_ + 1e-9));
}
double RandomBlock::value(long interval, int element) const {
    // splitmix64 of (seed, interval, element): uniform in [0, 1) from the top 53 bits.
    std::uint64_t z =
        seed_ + 0x9E3779B97F4A7C15ull * (static_cast<std::uint64_t>(interval) * 1024u +
                                         static_cast<std::uint64_t>(element) + 1u);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    double u = static_cast<double>(z >> 11) * (1.0 / 9007199254740992.0);
    return lo_ + (hi_ - lo_) * u;
}
void RandomBlock::outputs(double t, const double *, bool major) {
    if (major || interval_ < 0) interval_ = interval_at(t);
    for (int i = 0; i < width_; ++i) out[0][static_cast<size_t>(i)] = value(interval_, i);
}
double RandomBlock::next_breakpoint(double t) const {
    return t0_ + static_cast<double>(interval_at(t) + 1) * period_;
}

// ---- logger -----------------------------------------------------------------------------------

LoggerBlock::LoggerBlock(std::string name, std::string path, std::vector<std::string> labels)
    : Block(std::move(name)), path_(std::move(path)), labels_(std::move(labels)) {}

std::vector<int> LoggerBlock::set_input_widths(const std::vector<int> &w) {
    width_ = w.empty() ? 0 : w[0];
    return {};
}

void LoggerBlock::start() {
    if (!labels_.empty() && static_cast<int>(labels_.size()) != width_)
        throw HostError("log '" + name() + "': " + std::to_string(labels_.size()) + " labels for " +
                        std::to_string(width_) + " logged values");
    if (labels_.empty() && diagram_ != nullptr) {
        for (const auto &s : diagram_->sources_of(name(), 0)) {
            Block *b = diagram_->find(s.block);
            int n = s.count < 0
                        ? static_cast<int>(b->out[static_cast<size_t>(s.port)].size()) - s.first
                        : s.count;
            for (int i = 0; i < n; ++i) labels_.push_back(b->output_label(s.port, s.first + i));
        }
    }
    times_.clear();
    rows_.clear();
}

void LoggerBlock::outputs(double t, const double *, bool major) {
    if (!major) return;
    std::vector<double> row(static_cast<size_t>(width_));
    for (int i = 0; i < width_; ++i) row[static_cast<size_t>(i)] = *in[0][static_cast<size_t>(i)];
    if (!times_.empty() && t == times_.back()) {
        rows_.back() = row;  // the same time again (after a reset): keep the latest
        return;
    }
    times_.push_back(t);
    rows_.push_back(std::move(row));
}

void LoggerBlock::finish() {
    partial_path_.clear();
    if (path_.empty()) return;
    if (diagram_ == nullptr || diagram_->completed()) {
        write_sto(path_, name(), labels_, times_, rows_);
        return;
    }
    // A failed run leaves the earlier result alone and keeps its own rows beside it.
    std::string stem = path_;
    const auto dot = stem.rfind('.');
    if (dot != std::string::npos && stem.find('/', dot) == std::string::npos) stem.resize(dot);
    partial_path_ = stem + ".partial.sto";
    write_sto(partial_path_, name(), labels_, times_, rows_);
}

namespace {

// 10^k, k = 0..22: exact in a double.
constexpr double kPowerOfTen[23] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                    1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                                    1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};

char *format_g15_slow(double v, char *buf) {
    return std::to_chars(buf, buf + 32, v, std::chars_format::general, 15).ptr;
}

}  // namespace

char *format_g15(double v, char *buf) {
    const double a = std::fabs(v);
    if (!(a >= 1e-8 && a < 1e15)) return format_g15_slow(v, buf);  // also 0, NaN and inf
    // The decimal exponent e (10^e <= a < 10^(e+1)), from a first guess corrected against
    // exact powers of ten (a * 10^(14 - e) is then below 10^15 < 2^53).
    std::uint64_t bits;
    std::memcpy(&bits, &a, sizeof bits);
    const int binary = static_cast<int>((bits >> 52) & 0x7ff) - 1023;  // a in [2^b, 2^(b+1))
    int e = (binary * 78913) >> 18;  // floor(binary log10(2)): e or e - 1
    auto scaled = [&](int exponent, double &hi, double &lo) {
        // a * 10^(14 - exponent) exactly, as hi + lo (for 14 - exponent in 0..22, 10^k is
        // exact and the product's rounding error is exactly lo).
        const double p = kPowerOfTen[14 - exponent];
        hi = a * p;
        lo = std::fma(a, p, -hi);
    };
    if (e < -8) e = -8;
    if (e > 14) e = 14;
    double hi, lo;
    scaled(e, hi, lo);
    if (hi >= 1e15 && e < 14) scaled(++e, hi, lo);
    if (hi < 1e14 && e > -8) scaled(--e, hi, lo);
    if (hi < 1e14 || hi >= 1e15) return format_g15_slow(v, buf);
    // Round the exact value hi + lo to the nearest integer N (15 digits); within 1e-9 of a
    // half the exact decision is left to std::to_chars.
    double whole = static_cast<double>(static_cast<std::uint64_t>(hi));  // floor: 0 < hi < 2^53
    double frac = (hi - whole) + lo;                                     // hi - whole is exact
    if (frac < 0.0) {
        whole -= 1.0;
        frac += 1.0;
    }
    if (std::fabs(frac - 0.5) < 1e-9) return format_g15_slow(v, buf);
    std::uint64_t n = static_cast<std::uint64_t>(whole) + (frac > 0.5 ? 1 : 0);
    if (n >= 1000000000000000ULL) {  // rounded up to 10^15: one more digit of exponent
        n /= 10;
        ++e;
    }
    // The 15 digits, two at a time: 7 from n / 10^8, then 8 from n % 10^8.
    static constexpr char kPairs[] =
        "00010203040506070809101112131415161718192021222324252627282930313233343536373839"
        "40414243444546474849505152535455565758596061626364656667686970717273747576777879"
        "8081828384858687888990919293949596979899";
    char digits[16];
    std::uint32_t high = static_cast<std::uint32_t>(n / 100000000ULL);
    std::uint32_t low = static_cast<std::uint32_t>(n % 100000000ULL);
    for (int i = 14; i > 7; i -= 2) {
        std::memcpy(digits + i - 1, kPairs + 2 * (low % 100), 2);
        low /= 100;
    }
    for (int i = 6; i > 0; i -= 2) {
        std::memcpy(digits + i - 1, kPairs + 2 * (high % 100), 2);
        high /= 100;
    }
    digits[0] = static_cast<char>('0' + high);
    int last = 14;  // the last digit kept: %g drops trailing zeros
    while (last > 0 && digits[last] == '0') --last;
    char *out = buf;
    if (v < 0) *out++ = '-';
    if (e >= -4 && e < 15) {  // fixed notation
        if (e >= 0) {
            for (int i = 0; i <= e; ++i) *out++ = digits[i];
            if (last > e) {
                *out++ = '.';
                for (int i = e + 1; i <= last; ++i) *out++ = digits[i];
            }
        } else {
            *out++ = '0';
            *out++ = '.';
            for (int i = 0; i < -e - 1; ++i) *out++ = '0';
            for (int i = 0; i <= last; ++i) *out++ = digits[i];
        }
        return out;
    }
    *out++ = digits[0];  // scientific notation, d.ddde-XX
    if (last > 0) {
        *out++ = '.';
        for (int i = 1; i <= last; ++i) *out++ = digits[i];
    }
    *out++ = 'e';
    *out++ = e < 0 ? '-' : '+';
    const int x = e < 0 ? -e : e;
    if (x >= 100) *out++ = static_cast<char>('0' + x / 100);
    *out++ = static_cast<char>('0' + (x / 10) % 10);
    *out++ = static_cast<char>('0' + x % 10);
    return out;
}

void write_sto(const std::string &path, const std::string &name,
               const std::vector<std::string> &labels, const std::vector<double> &times,
               const std::vector<std::vector<double>> &rows) {
    const std::string partial = path + ".tmp";
    std::ofstream f(partial);
    if (!f) throw HostError("log: cannot write '" + path + "'");
    f << name << "\nversion=1\nnRows=" << times.size() << "\nnColumns=" << labels.size() + 1
      << "\ninDegrees=no\nendheader\ntime";
    for (const auto &l : labels) f << '\t' << l;
    f << '\n';
    // As printf's %.15g (a 1 s arm26 run logs ~10^4 numbers), each row formatted in place: a
    // number takes at most 24 characters, and its tab or newline one more.
    std::vector<char> line;
    for (size_t r = 0; r < times.size(); ++r) {
        line.resize(32 * (rows[r].size() + 1));
        char *end = format_g15(times[r], line.data());
        for (double v : rows[r]) {
            *end++ = '\t';
            end = format_g15(v, end);
        }
        *end++ = '\n';
        f.write(line.data(), static_cast<std::streamsize>(end - line.data()));
    }
    f.close();
    if (!f || std::rename(partial.c_str(), path.c_str()) != 0) {
        std::remove(partial.c_str());
        throw HostError("log: error writing '" + path + "'");
    }
}

}  // namespace sinew::stub
