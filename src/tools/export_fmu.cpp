#include "tools/export_fmu.h"

#include <unistd.h>

#include <array>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

#include "io/io_text.h"
#include "io/model_reader.h"
#include "model/error.h"
#include "plant/instance.h"
#include "plant/load_options.h"
#include "plant/plant.h"

namespace sinew {

namespace {

std::string read_file_bytes(const std::string &path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(path + ": cannot open file");
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

std::string xml_escape(const std::string &text) {
    return iotext::xml_escape(text);
}

std::string number(double v) {
    return iotext::format_general(v, 17);
}

// ---- a minimal zip writer: stored (uncompressed) entries, CRC-32, no extras ----------------

uint32_t crc32(const std::string &data) {
    static const std::array<uint32_t, 256> table = [] {
        std::array<uint32_t, 256> t{};
        for (uint32_t i = 0; i < 256; ++i) {
            uint32_t c = i;
            for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
            t[i] = c;
        }
        return t;
    }();
    uint32_t c = 0xFFFFFFFFu;
    for (unsigned char b : data) c = table[(c ^ b) & 0xFF] ^ (c >> 8);
    return c ^ 0xFFFFFFFFu;
}

void put16(std::string &out, unsigned v) {
    out += static_cast<char>(v & 0xFF);
    out += static_cast<char>((v >> 8) & 0xFF);
}
void put32(std::string &out, uint32_t v) {
    put16(out, v & 0xFFFF);
    put16(out, v >> 16);
}

struct ZipEntry {
    std::string name;
    std::string data;
    bool executable = false;
};

// Writes entries as a zip archive (stored, DOS date 1980-01-01 so archives are reproducible).
std::string zip_archive(const std::vector<ZipEntry> &entries) {
    std::string out, central;
    const unsigned kDosTime = 0, kDosDate = (0 << 9) | (1 << 5) | 1;  // 1980-01-01 00:00
    for (const ZipEntry &e : entries) {
        if (e.data.size() > 0xFFFFFFFEu || out.size() > 0xFFFFFFFEu)
            throw Error("export-fmu: " + e.name + " is too large for a zip without zip64");
        const uint32_t crc = crc32(e.data);
        const uint32_t offset = static_cast<uint32_t>(out.size());
        const uint32_t size = static_cast<uint32_t>(e.data.size());
        put32(out, 0x04034b50u);  // local file header
        put16(out, 20);           // version needed: 2.0
        put16(out, 0);            // flags
        put16(out, 0);            // method: stored
        put16(out, kDosTime);
        put16(out, kDosDate);
        put32(out, crc);
        put32(out, size);
        put32(out, size);
        put16(out, static_cast<unsigned>(e.name.size()));
        put16(out, 0);  // extra length
        out += e.name;
        out += e.data;

        put32(central, 0x02014b50u);    // central directory header
        put16(central, (3 << 8) | 20);  // made by: Unix, 2.0 (so the mode bits below count)
        put16(central, 20);
        put16(central, 0);
        put16(central, 0);
        put16(central, kDosTime);
        put16(central, kDosDate);
        put32(central, crc);
        put32(central, size);
        put32(central, size);
        put16(central, static_cast<unsigned>(e.name.size()));
        put16(central, 0);  // extra
        put16(central, 0);  // comment
        put16(central, 0);  // disk
        put16(central, 0);  // internal attributes
        put32(central, (e.executable ? 0100755u : 0100644u) << 16);
        put32(central, offset);
        central += e.name;
    }
    const uint32_t central_offset = static_cast<uint32_t>(out.size());
    out += central;
    put32(out, 0x06054b50u);  // end of central directory
    put16(out, 0);
    put16(out, 0);
    put16(out, static_cast<unsigned>(entries.size()));
    put16(out, static_cast<unsigned>(entries.size()));
    put32(out, static_cast<uint32_t>(central.size()));
    put32(out, central_offset);
    put16(out, 0);
    return out;
}

// ---- the description ----------------------------------------------------------------------

std::string c_identifier(const std::string &text) {
    std::string id;
    for (char c : text) {
        bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9');
        id += ok ? c : '_';
    }
    if (id.empty() || (id[0] >= '0' && id[0] <= '9')) id = "m_" + id;
    return id;
}

std::string base_name(const std::string &path) {
    auto slash = path.find_last_of('/');
    return slash == std::string::npos ? path : path.substr(slash + 1);
}

std::string directory_of(const std::string &path) {
    auto slash = path.find_last_of('/');
    return slash == std::string::npos ? std::string(".") : path.substr(0, slash);
}

bool file_exists(const std::string &path) {
    return access(path.c_str(), R_OK) == 0;
}

std::string find_fmu_binary(const std::string &given) {
    if (!given.empty()) {
        if (!file_exists(given)) throw Error("export-fmu: FMU binary " + given + " not found");
        return given;
    }
    if (const char *env = std::getenv("SINEW_FMU_BINARY")) {
        if (!file_exists(env))
            throw Error(std::string("export-fmu: SINEW_FMU_BINARY=") + env + " not found");
        return env;
    }
    std::vector<std::string> tried;
    char exe[4096];
    ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (n > 0) {
        exe[n] = '\0';
        std::string dir = directory_of(exe);
        for (const std::string &candidate :
             {dir + "/sinew_fmu.so", dir + "/../lib/sinew/sinew_fmu.so"}) {
            if (file_exists(candidate)) return candidate;
            tried.push_back(candidate);
        }
    }
    std::string list;
    for (const auto &t : tried) list += (list.empty() ? "" : ", ") + t;
    throw Error("export-fmu: the FMU binary sinew_fmu.so was not found (tried " + list +
                "); build the sinew_fmu target or give --fmu-binary");
}

// The root element's opening, the ModelExchange capabilities, log categories and the default
// experiment.
void write_description_header(std::ostringstream &o, const Plant &plant,
                              const std::string &identifier, const std::string &guid) {
    const ModelSpec &spec = plant.spec();
    o << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      << "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"" << xml_escape(spec.name)
      << "\" guid=\"" << guid << "\"\n  description=\"OpenSim model " << xml_escape(spec.name)
      << " as a continuous system (Sinew)\" generationTool=\"Sinew " << SINEW_VERSION_STRING
      << "\"\n  variableNamingConvention=\"flat\" numberOfEventIndicators=\"0\">\n";
    o << "  <ModelExchange modelIdentifier=\"" << identifier
      << "\" canNotUseMemoryManagementFunctions=\"true\" canGetAndSetFMUstate=\"false\""
      << " canSerializeFMUstate=\"false\" providesDirectionalDerivative=\"false\""
      << " completedIntegratorStepNotNeeded=\"" << (plant.num_constraints() == 0 ? "true" : "false")
      << "\"/>\n";  // no SourceFiles: the schema wants one File or more when it is present
    o << "  <LogCategories>\n";
    for (const char *c :
         {"logStatusWarning", "logStatusDiscard", "logStatusError", "logStatusFatal", "logAll"})
        o << "    <Category name=\"" << c << "\"/>\n";
    o << "  </LogCategories>\n";
    o << "  <DefaultExperiment startTime=\"0\" stopTime=\"1\" tolerance=\"1e-6\"/>\n";
}

// One ScalarVariable: its description, causality, variability and Real element.
void write_variable(std::ostringstream &o, const Plant &plant, const FmuVariable &v, size_t vr,
                    const std::vector<double> &x0) {
    const auto &names = plant.state_names();
    o << "    <!-- index " << vr + 1 << " -->\n";
    o << "    <ScalarVariable name=\"" << xml_escape(v.name) << "\" valueReference=\"" << vr
      << "\"";
    switch (v.kind) {
        case FmuVariableKind::State:
            o << " description=\"state " << v.index << "\" causality=\""
              << (v.is_output ? "output" : "local")
              << "\" variability=\"continuous\" initial=\"exact\">\n      <Real start=\""
              << number(x0[v.index]) << "\"/>\n";
            break;
        case FmuVariableKind::Derivative:
            o << " description=\"time derivative of " << xml_escape(names[v.index])
              << "\" causality=\"local\" variability=\"continuous\" "
                 "initial=\"calculated\">\n      <Real derivative=\""
              << v.index + 1 << "\"/>\n";
            break;
        case FmuVariableKind::Input:
            // Muscle excitations are bounded; other actuators' controls and external
            // loads are not.
            if (plant.input_is_excitation(v.index)) {
                o << " description=\"excitation of " << xml_escape(v.name)
                  << " (clamped to [0, 1])\" causality=\"input\" variability=\"continuous\">\n"
                  << "      <Real start=\"0\" min=\"0\" max=\"1\"/>\n";
            } else {
                o << " description=\""
                  << (v.index < plant.num_excitations() ? "control of " : "external load ")
                  << xml_escape(v.name) << "\" causality=\"input\" variability=\"continuous\">\n"
                  << "      <Real start=\"0\"/>\n";
            }
            break;
        case FmuVariableKind::Output:
            o << " description=\"output " << v.index
              << "\" causality=\"output\" variability=\"continuous\" "
                 "initial=\"calculated\">\n      <Real/>\n";
            break;
    }
    o << "    </ScalarVariable>\n";
}

// The Outputs element: a state output depends on itself; other outputs on every state, and on
// every input when some output has direct feedthrough. "" when there are no outputs.
std::string output_unknowns(const Plant &plant, const FmuLayout &layout) {
    std::string all_states, all_inputs;
    for (int i = 0; i < layout.num_states; ++i) all_states += " " + std::to_string(i + 1);
    for (int i = 0; i < layout.num_inputs; ++i)
        all_inputs += " " + std::to_string(2 * layout.num_states + i + 1);
    std::vector<bool> listed(layout.variables.size(), false);
    std::ostringstream outputs;
    for (unsigned vr : layout.output_refs) {
        if (listed[vr]) continue;
        listed[vr] = true;
        const FmuVariable &v = layout.variables[vr];
        std::string deps;
        if (v.kind == FmuVariableKind::State) {
            deps = std::to_string(vr + 1);
        } else {
            const OutputSpec &spec_out = plant.outputs()[v.index];
            deps = all_states.substr(1) + (spec_out.feedthrough ? all_inputs : "");
        }
        outputs << "      <Unknown index=\"" << vr + 1 << "\" dependencies=\"" << deps << "\"/>\n";
    }
    if (layout.output_refs.empty()) return "";
    return "    <Outputs>\n" + outputs.str() + "    </Outputs>\n";
}

void write_model_structure(std::ostringstream &o, const Plant &plant, const FmuLayout &layout) {
    o << "  <ModelStructure>\n";
    o << output_unknowns(plant, layout);
    if (layout.num_states > 0) {
        o << "    <Derivatives>\n";
        for (int i = 0; i < layout.num_states; ++i)
            o << "      <Unknown index=\"" << layout.num_states + i + 1 << "\"/>\n";
        o << "    </Derivatives>\n";
    }
    // Initial unknowns: the derivatives and the calculated outputs, in index order.
    std::ostringstream initial;
    for (size_t vr = 0; vr < layout.variables.size(); ++vr) {
        const FmuVariable &v = layout.variables[vr];
        if (v.kind == FmuVariableKind::Derivative || v.kind == FmuVariableKind::Output)
            initial << "      <Unknown index=\"" << vr + 1 << "\"/>\n";
    }
    if (!initial.str().empty())
        o << "    <InitialUnknowns>\n" << initial.str() << "    </InitialUnknowns>\n";
    o << "  </ModelStructure>\n";
}

std::string model_description(const Plant &plant, const FmuLayout &layout,
                              const std::string &identifier, const std::string &guid,
                              const std::vector<double> &x0) {
    std::ostringstream o;
    write_description_header(o, plant, identifier, guid);
    o << "  <ModelVariables>\n";
    for (size_t vr = 0; vr < layout.variables.size(); ++vr)
        write_variable(o, plant, layout.variables[vr], vr, x0);
    o << "  </ModelVariables>\n";
    write_model_structure(o, plant, layout);
    o << "</fmiModelDescription>\n";
    return o.str();
}

}  // namespace

FmuLayout fmu_layout(const Plant &plant) {
    FmuModelNames names;
    names.states = plant.state_names();
    names.inputs = plant.input_names();
    for (const OutputSpec &o : plant.outputs()) {
        names.outputs.push_back(o.name);
        names.output_state.push_back(o.kind == OutputKind::State ? o.index : -1);
    }
    names.output_feedthrough = plant.output_feedthrough();
    return fmu_layout(names);
}

void export_fmu(const ExportFmuOptions &options) {
    if (options.model_file.empty()) throw Error("export-fmu: no model file");
    if (options.output_file.empty()) throw Error("export-fmu: no output file (-o MODEL.fmu)");
    const std::string binary_path = find_fmu_binary(options.fmu_binary);
    LoadOptions load = parse_load_options(options.load_options);
    auto plant = Plant::build(read_model_file(options.model_file, load.strict), load);
    for (const std::string &w : plant->warnings()) std::fprintf(stderr, "warning: %s\n", w.c_str());
    const std::string model_bytes = read_file_bytes(options.model_file);
    const std::string identifier =
        options.model_identifier.empty()
            ? c_identifier(plant->spec().name.empty() ? base_name(options.model_file)
                                                      : plant->spec().name)
            : options.model_identifier;
    if (identifier != c_identifier(identifier))
        throw Error("export-fmu: model identifier '" + identifier + "' is not a C identifier");

    FmuLayout layout = fmu_layout(*plant);
    std::vector<double> x0(plant->num_states(), 0.0);
    Instance instance(plant);
    if (instance.initial_states(0.0, x0.data()) != Status::Ok)
        throw Error("export-fmu: initial states: " + instance.message());

    const std::string model_name = base_name(options.model_file);
    if (model_name == kFmuConfigFile) throw Error("export-fmu: model file name clashes");
    const std::string guid = fmu_guid(model_bytes, options.load_options);
    std::vector<ZipEntry> entries;
    entries.push_back(
        {"modelDescription.xml", model_description(*plant, layout, identifier, guid, x0), false});
    entries.push_back(
        {"binaries/linux64/" + identifier + ".so", read_file_bytes(binary_path), true});
    entries.push_back({"resources/" + model_name, model_bytes, false});
    entries.push_back({std::string("resources/") + kFmuConfigFile,
                       "# Sinew FMU: the model in this folder and its load options\nmodel=" +
                           model_name + "\nload_options=" + options.load_options + "\n",
                       false});
    const std::string zip = zip_archive(entries);
    std::ofstream out(options.output_file, std::ios::binary | std::ios::trunc);
    if (!out) throw Error(options.output_file + ": cannot write the FMU");
    out.write(zip.data(), static_cast<std::streamsize>(zip.size()));
    if (!out) throw Error(options.output_file + ": write failed");
}

}  // namespace sinew
