#include "options/options.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "io/io_text.h"

namespace sinew::cli {

namespace {

std::string format_bound(double v) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
}

std::string joined(const std::vector<std::string> &items, const char *separator) {
    std::string out;
    for (const auto &item : items) out += (out.empty() ? "" : separator) + item;
    return out;
}

const Option *find_option(const Command &command, const std::string &name) {
    for (const auto &o : command.options)
        if (o.name == name) return &o;
    return nullptr;
}

[[noreturn]] void unknown_option(const Command &command, const std::string &name) {
    std::vector<std::string> names;
    for (const auto &o : command.options) names.push_back(o.name);
    std::string near = closest(name, names);
    throw UsageError("unknown option --" + name +
                     (near.empty() ? std::string() : " (did you mean --" + near + "?)"));
}

bool in_range(const Option &o, double v) {
    const bool above = o.min_exclusive ? v > o.min : v >= o.min;
    return above && v <= o.max;
}

// Checks one value against its option's kind and range.
void check_value(const Option &o, const std::string &value) {
    const std::string what = "--" + o.name + " " + (value.empty() ? "''" : value);
    if (o.kind == Kind::Choice) {
        if (std::find(o.choices.begin(), o.choices.end(), value) == o.choices.end())
            throw UsageError(what + ": must be one of " + joined(o.choices, ", "));
        return;
    }
    if (o.kind != Kind::Number && o.kind != Kind::Integer) return;
    double v = 0;
    if (!iotext::parse_double(value, v))
        throw UsageError(what + ": not a number (allowed: " + range_text(o) + ")");
    if (!std::isfinite(v))
        throw UsageError(what + ": must be a finite number (allowed: " + range_text(o) + ")");
    if (o.kind == Kind::Integer && (v != std::floor(v) || std::fabs(v) > 2e9))
        throw UsageError(what + ": must be a whole number (allowed: " + range_text(o) + ")");
    if (!in_range(o, v)) throw UsageError(what + ": out of range (allowed: " + range_text(o) + ")");
}

// Text broken at spaces into lines of at most `width` characters, continued at column `indent`
// (the first line starts there already).
std::string wrapped(const std::string &text, std::size_t indent, std::size_t width) {
    std::string out;
    std::size_t column = indent, start = 0;
    while (start < text.size()) {
        std::size_t end = text.find(' ', start);
        if (end == std::string::npos) end = text.size();
        const std::string word = text.substr(start, end - start);
        if (column > indent && column + 1 + word.size() > width) {
            out += "\n" + std::string(indent, ' ');
            column = indent;
        } else if (column > indent) {
            out += ' ';
            ++column;
        }
        out += word;
        column += word.size();
        start = end + 1;
    }
    return out;
}

std::string placeholder(const Option &o) {
    if (o.kind == Kind::Flag) return "";
    if (o.kind == Kind::Choice) return joined(o.choices, "|");
    return o.placeholder.empty() ? "VALUE" : o.placeholder;
}

// A value parse() has checked, as a number (locale-independent, as every reader in src/io).
double parsed_number(const std::string &text) {
    double v = 0;
    iotext::parse_double(text, v);
    return v;
}

}  // namespace

bool Args::has(const std::string &name) const {
    return text(name) != nullptr;
}

const std::string *Args::text(const std::string &name) const {
    const std::string *found = nullptr;
    for (const auto &v : values)
        if (v.first == name) found = &v.second;
    return found;
}

double Args::number(const std::string &name, double fallback) const {
    const std::string *v = text(name);
    return v ? parsed_number(*v) : fallback;
}

int Args::integer(const std::string &name, int fallback) const {
    const std::string *v = text(name);
    return v ? static_cast<int>(parsed_number(*v)) : fallback;
}

Option option(const char *name, Kind kind, const char *placeholder, const char *help,
              const char *default_text, double min, bool min_exclusive, double max) {
    Option o;
    o.name = name;
    o.kind = kind;
    o.placeholder = placeholder;
    o.help = help;
    o.default_text = default_text;
    o.min = min;
    o.min_exclusive = min_exclusive;
    o.max = max;
    return o;
}

Option choice(const char *name, std::vector<std::string> choices, const char *help,
              const char *default_text) {
    Option o = option(name, Kind::Choice, "", help, default_text);
    o.choices = std::move(choices);
    return o;
}

Args parse(const Command &command, int argc, char **argv, int first) {
    Args args;
    for (int i = first; i < argc; ++i) {
        const std::string arg = argv[i];
        if (arg == "-h" || arg == "--help") {
            args.help = true;
            continue;
        }
        std::string spelled = arg;  // "-o" of an option whose short name is 'o': "--output"
        if (arg.size() == 2 && arg[0] == '-' && arg[1] != '-')
            for (const Option &o : command.options)
                if (o.short_name == arg[1]) spelled = "--" + o.name;
        if (spelled.rfind("--", 0) != 0 || spelled.size() == 2) {
            if (arg.size() > 1 && arg[0] == '-' && arg != "--" &&
                !(arg.size() > 1 &&
                  (std::isdigit(static_cast<unsigned char>(arg[1])) || arg[1] == '.')))
                throw UsageError("unknown option " + arg + " (options start with --)");
            args.positional.push_back(arg);
            continue;
        }
        std::string name = spelled.substr(2), value;
        const auto eq = name.find('=');
        const bool inline_value = eq != std::string::npos;
        if (inline_value) {
            value = name.substr(eq + 1);
            name.resize(eq);
        }
        const Option *o = find_option(command, name);
        if (!o) unknown_option(command, name);
        if (o->kind == Kind::Flag) {
            if (inline_value) throw UsageError("--" + name + " takes no value");
        } else if (!inline_value) {
            if (i + 1 >= argc)
                throw UsageError("--" + name + " needs a value (" + placeholder(*o) + ")");
            value = argv[++i];
        }
        check_value(*o, value);
        args.values.emplace_back(name, value);
    }
    if (args.help) return args;
    const int n = static_cast<int>(args.positional.size());
    if (n < command.min_positional || n > command.max_positional) {
        const std::string given = n == 0 ? std::string("none") : "'" + args.positional[0] + "'...";
        throw UsageError("expected " + command.synopsis + ", got " + std::to_string(n) +
                         " argument(s) (" + given + ")");
    }
    return args;
}

std::string range_text(const Option &o) {
    const bool low = std::isfinite(o.min), high = std::isfinite(o.max);
    const std::string lo = format_bound(o.min), hi = format_bound(o.max);
    const std::string kind = o.kind == Kind::Integer ? "a whole number" : "a number";
    if (low && high)
        return o.min_exclusive ? kind + " > " + lo + " and <= " + hi
                               : kind + " from " + lo + " to " + hi;
    if (low) return kind + (o.min_exclusive ? " > " : " >= ") + lo;
    if (high) return kind + " <= " + hi;
    return kind;
}

std::string usage(const Command &command) {
    std::string out = "usage: sinew " + command.name;
    if (!command.synopsis.empty()) out += " " + command.synopsis;
    if (!command.options.empty()) out += " [options]";
    out += "\n  " + command.summary + "\n";
    if (!command.options.empty()) out += "options:\n";
    for (const auto &o : command.options) {
        std::string left =
            o.short_name ? std::string("  -") + o.short_name + ", --" + o.name : "  --" + o.name;
        if (o.kind != Kind::Flag) left += " " + placeholder(o);
        std::string line = left;
        if (line.size() < 30)
            line += std::string(30 - line.size(), ' ');
        else
            line += "\n" + std::string(30, ' ');
        std::string help = o.help;
        if (o.kind == Kind::Number || o.kind == Kind::Integer) help += "; " + range_text(o);
        if (!o.default_text.empty()) help += " (default: " + o.default_text + ")";
        out += line + wrapped(help, 30, 98) + "\n";
    }
    out += "  -h, --help                  this help\n";
    if (!command.notes.empty()) out += command.notes;
    return out;
}

std::string closest(const std::string &word, const std::vector<std::string> &candidates) {
    std::string best;
    std::size_t best_distance = std::string::npos;
    // Letters compare without case: BICLONG is close to BIClong.
    auto same = [](char a, char b) {
        return std::tolower(static_cast<unsigned char>(a)) ==
               std::tolower(static_cast<unsigned char>(b));
    };
    for (const auto &c : candidates) {
        // Edit distance counting a swap of neighbours as one edit (optimal string alignment).
        const std::size_t n = word.size(), m = c.size();
        std::vector<std::vector<std::size_t>> d(n + 1, std::vector<std::size_t>(m + 1));
        for (std::size_t i = 0; i <= n; ++i) d[i][0] = i;
        for (std::size_t j = 0; j <= m; ++j) d[0][j] = j;
        for (std::size_t i = 1; i <= n; ++i)
            for (std::size_t j = 1; j <= m; ++j) {
                d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1,
                                    d[i - 1][j - 1] + (same(word[i - 1], c[j - 1]) ? 0 : 1)});
                if (i > 1 && j > 1 && same(word[i - 1], c[j - 2]) && same(word[i - 2], c[j - 1]))
                    d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
            }
        const std::size_t distance = d[n][m];
        if (distance < best_distance) {
            best_distance = distance;
            best = c;
        }
    }
    // Close: at most a third of the word's letters differ (and at least one may).
    return best_distance <= std::max<std::size_t>(1, word.size() / 3) ? best : std::string();
}

}  // namespace sinew::cli
