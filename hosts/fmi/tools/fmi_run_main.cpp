// sinew-fmi-run: integrates an FMI 2.0 Model Exchange FMU and writes its states as a .sto.
//
//   sinew-fmi-run MODEL.fmu|FOLDER [--controls CONTROLS.xml] [--out STATES.sto]
//       [--start T] [--stop T] [--tolerance TOL] [--report-interval DT] [--max-step H]
//       [--workdir DIR] [--resources URI] [--logging] [--info]
//
// An .fmu is unpacked into --workdir (default: a new folder under $TMPDIR); a folder is used as
// already unpacked. Inputs are matched to the ControlSet's controls by name (NAME or
// NAME.excitation); inputs without a control keep their start values. The controls file is read
// by Sinew's C ABI (sinew_controls_*), the importer's one use of Sinew: the FMU itself is
// reached only through the fmi2* functions.
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <system_error>
#include <vector>

#include "fmi2_importer.h"
#include "sinew/sinew.h"

namespace {

const char *kUsage =
    "usage: sinew-fmi-run MODEL.fmu|FOLDER [--controls FILE] [--out FILE.sto] [--start T]\n"
    "       [--stop T] [--tolerance TOL] [--report-interval DT] [--max-step H] [--workdir DIR]\n"
    "       [--resources URI] [--logging] [--info]\n";

bool is_directory(const std::string &p) {
    struct stat st;
    return stat(p.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

double number(const std::string &option, const char *text) {
    double v = 0;  // from_chars: independent of the process locale
    const char *end = text + std::strlen(text);
    const auto [stop, error] = std::from_chars(text, end, v);
    if (error != std::errc() || stop != end || end == text)
        throw fmihost::ImportError("--" + option + ": not a number: " + text);
    return v;
}

using Controls = std::unique_ptr<sinew_controls, void (*)(sinew_controls *)>;

Controls load_controls(const std::string &path) {
    sinew_controls *c = nullptr;
    char err[1024] = "";
    if (sinew_controls_load(path.c_str(), nullptr, &c, err, sizeof err) >= SINEW_ERROR)
        throw fmihost::ImportError(err);
    return Controls(c, sinew_controls_free);
}

// The states as an OpenSim storage (version 1, radians), written beside the target and renamed
// over it, so a failed write leaves no truncated file in its place.
void write_states(const std::string &path, const std::string &name,
                  const std::vector<std::string> &states,
                  const std::vector<std::vector<double>> &rows) {
    const std::string partial = path + ".partial";
    FILE *f = std::fopen(partial.c_str(), "w");
    if (!f) throw fmihost::ImportError(path + ": cannot open for writing: " + std::strerror(errno));
    std::fprintf(f, "%s\nversion=1\nnRows=%zu\nnColumns=%zu\ninDegrees=no\nendheader\ntime",
                 name.c_str(), rows.size(), states.size() + 1);
    for (const std::string &label : states) std::fprintf(f, "\t%s", label.c_str());
    std::fputc('\n', f);
    for (const std::vector<double> &row : rows) {
        for (size_t i = 0; i < row.size(); ++i) std::fprintf(f, i ? "\t%.14g" : "%.14g", row[i]);
        std::fputc('\n', f);
    }
    const bool ok = std::ferror(f) == 0;
    if (std::fclose(f) != 0 || !ok || std::rename(partial.c_str(), path.c_str()) != 0) {
        std::remove(partial.c_str());
        throw fmihost::ImportError(path + ": error while writing the states");
    }
}

// The command line.
struct Arguments {
    std::string fmu, controls, out, workdir;
    bool info = false, help = false;
    fmihost::RunOptions run;
};

Arguments parse_arguments(int argc, char **argv) {
    Arguments args;
    fmihost::RunOptions &o = args.run;
    for (int i = 1; i < argc; ++i) {
        std::string a = argv[i];
        auto value = [&]() -> const char * {
            if (i + 1 >= argc) throw fmihost::ImportError(a + " needs a value");
            return argv[++i];
        };
        if (a == "--controls")
            args.controls = value();
        else if (a == "--out")
            args.out = value();
        else if (a == "--start")
            o.start = number("start", value());
        else if (a == "--stop")
            o.stop = number("stop", value());
        else if (a == "--tolerance")
            o.tolerance = number("tolerance", value());
        else if (a == "--report-interval")
            o.report_interval = number("report-interval", value());
        else if (a == "--max-step")
            o.max_step = number("max-step", value());
        else if (a == "--workdir")
            args.workdir = value();
        else if (a == "--resources")
            o.resource_uri = value();
        else if (a == "--logging")
            o.logging = true;
        else if (a == "--info")
            args.info = true;
        else if (a == "-h" || a == "--help") {
            args.help = true;
            return args;
        } else if (!a.empty() && a[0] == '-') {
            throw fmihost::ImportError("unknown option " + a);
        } else if (args.fmu.empty()) {
            args.fmu = a;
        } else {
            throw fmihost::ImportError("more than one FMU given");
        }
    }
    return args;
}

// The FMU's folder, absolute (the resource URI must be): the one given, or the .fmu unpacked
// into --workdir (default: a new folder under $TMPDIR).
std::string unpacked_folder(const Arguments &args) {
    std::string dir = args.fmu;
    if (!is_directory(args.fmu)) {
        std::string workdir = args.workdir;
        if (workdir.empty()) {
            const char *tmp = std::getenv("TMPDIR");
            std::string pattern = std::string(tmp && *tmp ? tmp : "/tmp") + "/sinew-fmu-XXXXXX";
            if (!mkdtemp(&pattern[0])) throw fmihost::ImportError("mkdtemp failed");
            workdir = pattern;
        }
        fmihost::unzip_stored(args.fmu, workdir);
        dir = workdir;
    }
    if (dir[0] != '/') {
        char cwd[4096];
        if (getcwd(cwd, sizeof cwd)) dir = std::string(cwd) + "/" + dir;
    }
    return dir;
}

void print_info(const fmihost::Description &d) {
    std::printf(
        "%s: FMI %s, model identifier %s, %zu states, %zu inputs, %zu outputs, "
        "%zu variables, guid %s\n",
        d.model_name.c_str(), d.fmi_version.c_str(), d.model_identifier.c_str(), d.states.size(),
        d.inputs.size(), d.outputs.size(), d.variables.size(), d.guid.c_str());
}

// Integrates the FMU with its inputs from the ControlSet and writes its states to args.out.
void run_and_write(const Arguments &args, const std::string &dir, const fmihost::Description &d,
                   const sinew_controls *cs) {
    fmihost::RunOptions o = args.run;
    int matched = 0;
    o.input_source = [&](const std::string &name, std::function<double(double)> &u) {
        if (!cs) return false;
        const int k = sinew_controls_find(cs, name.c_str());
        if (k < 0) return false;
        ++matched;
        u = [cs, k](double t) { return sinew_controls_value(cs, k, t); };
        return true;
    };
    fmihost::RunResult r = fmihost::run(dir, d, o);
    write_states(args.out, d.model_name + "_fmu", r.state_names, r.rows);
    std::printf(
        "%s: %zu rows, %ld steps (%ld rejected, %ld discarded), %ld evaluations, "
        "%ld warnings, %d of %zu inputs from controls\n",
        args.out.c_str(), r.rows.size(), r.steps, r.rejected, r.discarded, r.evaluations,
        r.warnings, matched, d.inputs.size());
}

}  // namespace

int main(int argc, char **argv) {
    try {
        const Arguments args = parse_arguments(argc, argv);
        if (args.help) {
            std::fputs(kUsage, stdout);
            return 0;
        }
        if (args.fmu.empty()) {
            std::fputs(kUsage, stderr);
            return 2;
        }
        const std::string dir = unpacked_folder(args);
        const fmihost::Description d = fmihost::read_description(dir + "/modelDescription.xml");
        if (args.info) print_info(d);
        Controls cs(nullptr, sinew_controls_free);
        if (!args.controls.empty()) cs = load_controls(args.controls);
        if (!args.out.empty()) run_and_write(args, dir, d, cs.get());
        return 0;
    } catch (const std::exception &e) {
        std::fprintf(stderr, "sinew-fmi-run: %s\n", e.what());
        return 1;
    }
}
