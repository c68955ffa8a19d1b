#include "io/fmu_format.h"

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <map>

#include "model/error.h"

namespace sinew {

namespace {

// FMI 2.0 wants every ScalarVariable name unique (a state, input and output of one name
// would be one variable to an importer).
void require_unique_names(const FmuLayout &layout) {
    std::map<std::string, size_t> seen;
    for (size_t vr = 0; vr < layout.variables.size(); ++vr) {
        auto [it, fresh] = seen.emplace(layout.variables[vr].name, vr);
        if (!fresh)
            throw Error("export-fmu: two variables are named '" + it->first +
                        "' (value references " + std::to_string(it->second) + " and " +
                        std::to_string(vr) + ")");
    }
}

}  // namespace

FmuLayout fmu_layout(const FmuModelNames &names) {
    FmuLayout l;
    l.num_states = static_cast<int>(names.states.size());
    l.num_inputs = static_cast<int>(names.inputs.size());
    l.num_outputs = static_cast<int>(names.outputs.size());
    l.output_feedthrough = names.output_feedthrough;
    for (int i = 0; i < l.num_states; ++i)
        l.variables.push_back({names.states[i], FmuVariableKind::State, i, false});
    for (int i = 0; i < l.num_states; ++i)
        l.variables.push_back(
            {"der(" + names.states[i] + ")", FmuVariableKind::Derivative, i, false});
    for (int i = 0; i < l.num_inputs; ++i)
        l.variables.push_back({names.inputs[i], FmuVariableKind::Input, i, false});
    for (int k = 0; k < l.num_outputs; ++k) {
        const std::string &name = names.outputs[k];
        if (const int state = names.output_state[k]; state >= 0) {
            l.variables[state].is_output = true;
            l.output_refs.push_back(static_cast<unsigned>(state));
            continue;
        }
        // A name selected twice is one variable.
        unsigned ref = 0;
        bool found = false;
        for (size_t vr = 0; vr < l.variables.size() && !found; ++vr) {
            if (l.variables[vr].name == name) {
                if (l.variables[vr].kind != FmuVariableKind::Output)
                    throw Error("export-fmu: output '" + name +
                                "' has the name of another variable");
                ref = static_cast<unsigned>(vr);
                found = true;
            }
        }
        if (!found) {
            ref = static_cast<unsigned>(l.variables.size());
            l.variables.push_back({name, FmuVariableKind::Output, k, false});
        }
        l.output_refs.push_back(ref);
    }
    require_unique_names(l);
    return l;
}

std::string fmu_guid(const std::string &model_bytes, const std::string &load_options) {
    // Two 64-bit FNV-1a hashes with different offsets make 128 bits.
    uint64_t h1 = 0xcbf29ce484222325ull, h2 = 0x84222325cbf29ce4ull;
    auto feed = [&](const std::string &s) {
        for (unsigned char c : s) {
            h1 = (h1 ^ c) * 0x100000001b3ull;
            h2 = (h2 ^ c) * 0x100000001b3ull;
            h2 ^= h2 >> 29;
        }
        h1 = (h1 ^ 0xff) * 0x100000001b3ull;  // separator between fields
        h2 = (h2 ^ 0xfe) * 0x100000001b3ull;
    };
    feed(model_bytes);
    feed(load_options);
    feed(SINEW_VERSION_STRING);
    char buf[64];
    std::snprintf(buf, sizeof buf, "{%08x-%04x-%04x-%04x-%012llx}", static_cast<unsigned>(h1 >> 32),
                  static_cast<unsigned>((h1 >> 16) & 0xFFFF), static_cast<unsigned>(h1 & 0xFFFF),
                  static_cast<unsigned>(h2 >> 48),
                  static_cast<unsigned long long>(h2 & 0xFFFFFFFFFFFFull));
    return buf;
}

FmuConfig read_fmu_config(const std::string &path) {
    std::ifstream in(path);
    if (!in) throw Error(path + ": cannot open the FMU's configuration file");
    FmuConfig c;
    std::string line;
    int number = 0;
    while (std::getline(in, line)) {
        ++number;
        if (!line.empty() && line.back() == '\r') line.pop_back();
        if (line.empty() || line[0] == '#') continue;
        auto eq = line.find('=');
        if (eq == std::string::npos)
            throw Error(path + ":" + std::to_string(number) + ": expected key=value, got '" + line +
                        "'");
        std::string key = line.substr(0, eq), value = line.substr(eq + 1);
        if (key == "model") {
            c.model_file = value;
        } else if (key == "load_options") {
            c.load_options = value;
        } else {
            throw Error(path + ":" + std::to_string(number) + ": unknown key '" + key + "'");
        }
    }
    if (c.model_file.empty()) throw Error(path + ": no model=<file> line");
    return c;
}

}  // namespace sinew
