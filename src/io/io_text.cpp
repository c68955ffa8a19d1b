#include "io/io_text.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <utility>
#include <vector>

namespace sinew::iotext {

std::string_view trim(std::string_view s) {
    const char *ws = " \t\r\n";
    std::size_t b = s.find_first_not_of(ws);
    if (b == std::string_view::npos) return {};
    std::size_t e = s.find_last_not_of(ws);
    return s.substr(b, e - b + 1);
}

std::vector<std::string> split_words(std::string_view s) {
    const char *ws = " \t\r\n\v\f";
    std::vector<std::string> words;
    for (std::size_t b = s.find_first_not_of(ws); b != std::string_view::npos;) {
        const std::size_t e = s.find_first_of(ws, b);
        words.emplace_back(s.substr(b, e == std::string_view::npos ? s.npos : e - b));
        b = e == std::string_view::npos ? e : s.find_first_not_of(ws, e);
    }
    return words;
}

std::string squeeze(std::string_view s) {
    std::string out;
    bool space = false;
    for (char c : s) {
        if (c == ' ' || c == '\t' || c == '\r' || c == '\n') {
            space = !out.empty();
        } else {
            if (space) out += ' ';
            out += c;
            space = false;
        }
    }
    return out;
}

bool parse_double(std::string_view s, double &out) {
    s = trim(s);
    if (s.empty()) return false;
    // from_chars takes no leading '+'; accept one unless a sign follows it.
    if (s.front() == '+') {
        s.remove_prefix(1);
        if (s.empty() || s.front() == '-' || s.front() == '+') return false;
    }
    const char *first = s.data();
    const char *last = s.data() + s.size();
    auto result = std::from_chars(first, last, out, std::chars_format::general);
    if (result.ec == std::errc::result_out_of_range) {
        // Overflow or underflow: fall back to the limiting value, as strtod does.
        bool negative = s.front() == '-';
        // Decide between overflow and underflow by the exponent's sign, if any.
        std::size_t e = s.find_first_of("eE");
        bool underflow = e != std::string_view::npos && e + 1 < s.size() && s[e + 1] == '-';
        if (underflow) {
            out = negative ? -0.0 : 0.0;
        } else {
            out = negative ? -std::numeric_limits<double>::infinity()
                           : std::numeric_limits<double>::infinity();
        }
        return result.ptr == last;
    }
    return result.ec == std::errc() && result.ptr == last;
}

bool parse_int(std::string_view s, int &out) {
    s = trim(s);
    if (!s.empty() && s.front() == '+') s.remove_prefix(1);
    if (s.empty()) return false;
    auto result = std::from_chars(s.data(), s.data() + s.size(), out);
    return result.ec == std::errc() && result.ptr == s.data() + s.size();
}

std::string lower(std::string_view s) {
    std::string r(s);
    for (char &c : r) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return r;
}

std::size_t edit_distance(std::string_view a, std::string_view b) {
    auto folded = [](char c) { return std::tolower(static_cast<unsigned char>(c)); };
    std::vector<std::size_t> row(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
        std::size_t diagonal = row[0];
        row[0] = i;
        for (std::size_t j = 1; j <= b.size(); ++j) {
            const std::size_t substitution = diagonal + (folded(a[i - 1]) != folded(b[j - 1]));
            diagonal = row[j];
            row[j] = std::min({row[j] + 1, row[j - 1] + 1, substitution});
        }
    }
    return row[b.size()];
}

std::vector<std::string> closest_names(std::string_view name,
                                       const std::vector<std::string> &candidates,
                                       std::size_t count) {
    std::vector<std::pair<std::size_t, const std::string *>> near;
    for (const std::string &c : candidates) {
        const std::size_t d = edit_distance(name, c);
        const std::size_t limit = std::max<std::size_t>(2, std::max(name.size(), c.size()) / 3);
        if (d <= limit) near.push_back({d, &c});
    }
    std::stable_sort(near.begin(), near.end(),
                     [](const auto &x, const auto &y) { return x.first < y.first; });
    std::vector<std::string> out;
    for (std::size_t i = 0; i < near.size() && out.size() < count; ++i)
        if (std::find(out.begin(), out.end(), *near[i].second) == out.end())
            out.push_back(*near[i].second);
    return out;
}

std::string did_you_mean(std::string_view name, const std::vector<std::string> &candidates) {
    const std::vector<std::string> best = closest_names(name, candidates, 1);
    return best.empty() ? std::string() : " (did you mean " + best.front() + "?)";
}

std::string format_general(double x, int precision) {
    char buf[64];
    const auto r = std::to_chars(buf, buf + sizeof buf, x, std::chars_format::general,
                                 std::max(1, std::min(precision, 40)));
    return r.ec == std::errc() ? std::string(buf, r.ptr) : std::string("nan");
}

int format_double(char *buf, std::size_t size, double x, int width, int precision) {
    char tmp[512];
    std::to_chars_result r;
    if (precision < 0) {
        r = std::to_chars(tmp, tmp + sizeof(tmp), x);
    } else {
        r = std::to_chars(tmp, tmp + sizeof(tmp), x, std::chars_format::fixed,
                          std::min(precision, 60));
    }
    if (r.ec != std::errc()) {
        // Cannot happen for a 512-character buffer and precision <= 60; write "nan" rather
        // than garbage.
        std::memcpy(tmp, "nan", 3);
        r.ptr = tmp + 3;
    }
    int len = static_cast<int>(r.ptr - tmp);
    int pad = width > len ? width - len : 0;
    if (static_cast<std::size_t>(pad + len) >= size) return 0;
    std::memset(buf, ' ', static_cast<std::size_t>(pad));
    std::memcpy(buf + pad, tmp, static_cast<std::size_t>(len));
    buf[pad + len] = '\0';
    return pad + len;
}

std::string resolve_path(const std::string &base_file, const std::string &value) {
    std::string v(trim(value));
    if (v.empty()) return v;
    std::replace(v.begin(), v.end(), '\\', '/');
    std::filesystem::path p(v);
    if (p.is_relative()) {
        std::filesystem::path base = std::filesystem::path(base_file).parent_path();
        p = base / p;
    }
    std::string s = p.lexically_normal().generic_string();
    return s.empty() ? std::string(".") : s;
}

std::string xml_escape(std::string_view s) {
    std::string out;
    out.reserve(s.size());
    for (char c : s) {
        switch (c) {
            case '&':
                out += "&amp;";
                break;
            case '<':
                out += "&lt;";
                break;
            case '>':
                out += "&gt;";
                break;
            case '"':
                out += "&quot;";
                break;
            case '\'':
                out += "&apos;";
                break;
            default:
                out += c;
        }
    }
    return out;
}

}  // namespace sinew::iotext
