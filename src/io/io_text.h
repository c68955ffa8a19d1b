// Small text helpers shared by the file-format readers in src/io: locale-independent number
// parsing and formatting, trimming, path resolution. Internal to the io module.
#pragma once
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace sinew::iotext {

// Spaces, tabs, CR and LF removed from both ends.
std::string_view trim(std::string_view s);

// The words of s: the runs between spaces, tabs, CR, LF, VT and FF (the C locale's white space).
std::vector<std::string> split_words(std::string_view s);

// s with each run of spaces, tabs, CR and LF replaced by one space and both ends trimmed.
std::string squeeze(std::string_view s);

// Parses the whole of s (after trimming) as a double, independent of the C locale. Accepts an
// optional leading '+', "nan", "-nan", "inf", "infinity" (any case). False if s is empty or has
// anything else.
bool parse_double(std::string_view s, double &out);

// Parses the whole of s (after trimming) as a decimal int.
bool parse_int(std::string_view s, int &out);

// Text with &, <, >, " and ' replaced by XML entities, for attribute and element values.
std::string xml_escape(std::string_view s);

// Lower-case copy (ASCII).
std::string lower(std::string_view s);

// Levenshtein distance between a and b, ignoring ASCII case.
std::size_t edit_distance(std::string_view a, std::string_view b);

// The candidates closest to `name` by edit_distance, nearest first, at most `count` of them,
// each within a distance of about a third of the longer name (a typo, not another word).
std::vector<std::string> closest_names(std::string_view name,
                                       const std::vector<std::string> &candidates,
                                       std::size_t count = 1);

// " (did you mean X?)" for the closest candidate, or "" when none is close.
std::string did_you_mean(std::string_view name, const std::vector<std::string> &candidates);

// x as printf("%.*g", precision, x) writes it in the C locale, whatever the process locale.
std::string format_general(double x, int precision);

// Writes x as printf("%*.*f", width, precision, x) would in the C locale (right-aligned, padded
// with spaces), or, when precision < 0, in the shortest form that reads back to the same
// double ("%.17g"-like, but shortest), padded to `width`. Returns the number of characters
// written; buf must hold at least 360 + width characters (the longest fixed form of a double).
// Does not allocate.
int format_double(char *buf, std::size_t size, double x, int width, int precision);

// A path from a setup file, resolved against that file's folder unless absolute. Backslashes
// become slashes; the result is lexically normalised. An empty value stays empty.
std::string resolve_path(const std::string &base_file, const std::string &value);

}  // namespace sinew::iotext
