// The command-line parser every `sinew` command uses: a command declares its options (name,
// value kind, default, allowed range, help line); the parser checks the arguments against them
// and generates the usage text, so help and validation cannot drift apart.
#pragma once
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace sinew::cli {

// A mistake in how the command was called: the caller prints it with the usage and exits 2.
class UsageError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

enum class Kind { Flag, Text, Number, Integer, Choice };

struct Option {
    std::string name;  // without the leading "--"
    Kind kind = Kind::Text;
    std::string placeholder;   // FILE, T, N ... (Choice: the choices joined by '|')
    std::string default_text;  // shown as "(default: ...)"; empty: none shown
    std::string help;
    // Number and Integer: the allowed range; a bound is exclusive when its flag is set.
    double min = -std::numeric_limits<double>::infinity();
    double max = std::numeric_limits<double>::infinity();
    bool min_exclusive = false;
    std::vector<std::string> choices;  // Choice only
    char short_name = 0;               // 'o': "-o VALUE" is "--name VALUE"; 0: none
};

struct Command {
    std::string name;      // "forward"
    std::string synopsis;  // positional part, e.g. "[SETUP.xml]"
    std::string summary;   // one line
    int min_positional = 0;
    int max_positional = 0;
    std::vector<Option> options;
    std::string notes;  // extra text after the option list (may be empty)
};

// An option of the given kind; min/max bound a Number or Integer (min exclusive when asked).
Option option(const char *name, Kind kind, const char *placeholder, const char *help,
              const char *default_text = "", double min = -std::numeric_limits<double>::infinity(),
              bool min_exclusive = false, double max = std::numeric_limits<double>::infinity());
// A Choice option among `choices`.
Option choice(const char *name, std::vector<std::string> choices, const char *help,
              const char *default_text);

class Args {
  public:
    std::vector<std::string> positional;
    bool help = false;  // -h or --help was given

    bool has(const std::string &name) const;
    // The last value given for the option; nullptr when absent.
    const std::string *text(const std::string &name) const;
    // Already checked against the option's kind and range by parse().
    double number(const std::string &name, double fallback) const;
    int integer(const std::string &name, int fallback) const;

    std::vector<std::pair<std::string, std::string>> values;  // in command-line order
};

// Parses argv[first..argc): "--name value", "--name=value", "-x value" for an option whose
// short_name is 'x', flags, positionals, "-h"/"--help".
// Throws UsageError naming the option and its allowed values or range.
Args parse(const Command &command, int argc, char **argv, int first);

// "usage: sinew NAME SYNOPSIS [options]\n  summary\noptions:\n  --name PLACEHOLDER  help (default)"
std::string usage(const Command &command);

// The allowed range of a numeric option as text, e.g. "> 0", ">= 1", "between 0 and 1".
std::string range_text(const Option &option);

// The candidate closest to `word` by edit distance, or "" when none is close.
std::string closest(const std::string &word, const std::vector<std::string> &candidates);

}  // namespace sinew::cli
