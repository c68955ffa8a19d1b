#include "io/state_names.h"

#include "io/io_text.h"

namespace sinew {

namespace {

bool ends_with(const std::string &s, const std::string &suffix) {
    return s.size() > suffix.size() &&
           s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

std::string canonical_state_name(const std::string &label) {
    std::string s(iotext::trim(label));
    if (!s.empty() && s.front() == '/') {
        // A 4.x component path: the last segment is the variable, the one before its owner.
        std::size_t last = s.find_last_of('/');
        if (last == 0 || last + 1 >= s.size()) return s;
        std::string variable = s.substr(last + 1);
        std::size_t before = s.find_last_of('/', last - 1);
        std::string owner = s.substr(before + 1, last - before - 1);
        if (owner.empty()) return s;
        if (variable == "value") return owner;
        if (variable == "speed") return owner + "_u";
        return owner + "." + variable;
    }
    // 3.x names.
    if (ends_with(s, "_speed")) return s.substr(0, s.size() - 6) + "_u";
    if (s.find('.') == std::string::npos) {
        if (ends_with(s, "_activation")) return s.substr(0, s.size() - 11) + ".activation";
        if (ends_with(s, "_fiber_length")) return s.substr(0, s.size() - 13) + ".fiber_length";
    }
    return s;
}

}  // namespace sinew
