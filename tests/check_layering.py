#!/usr/bin/env python3
"""The project's layering, checked on every #include "...": each folder may include only the
folders listed for it. The layers, lowest first:

  model <- io <- muscle, path <- plant <- tools, abi <- fmu, hosts, sfunction <- sweep <- cli

(numerics, small-system SUNDIALS operations, includes nothing of Sinew: the tools and the stub
host's solvers share it.)

(options, the command-line parser, sits beside io: every command uses it, it uses io_text.)

Pure-math folders (muscle, path) see no file format except the text layer io/io_text.h. Front
ends (the S-function and host glue, the stub host, the FMI importer, the FMU runtime) reach
Sinew through include/sinew/sinew.h alone. A folder's own files and the system's headers are
always allowed. Usage: check_layering.py SOURCE_DIR; prints each forbidden arrow as
file:line: folder -> included, and exits 1 if there is any."""
import os
import re
import sys

# folder -> allowed include prefixes (besides the folder's own files, included by bare name or
# by "folder/...").
RULES = {
    "src/model": [],
    "src/io": ["model/"],
    "src/muscle": ["model/", "io/io_text.h"],
    "src/path": ["model/", "io/io_text.h"],
    "src/plant": ["model/", "io/", "muscle/", "path/"],
    "src/options": ["io/io_text.h"],
    "src/launcher": [],
    "src/numerics": [],
    "src/tools": ["model/", "io/", "muscle/", "path/", "plant/", "numerics/"],
    "src/abi": ["sinew/", "model/", "io/", "plant/"],
    "src/fmu": ["sinew/", "fmu/", "io/fmu_format.h", "fmi2"],
    "src/sweep": ["sinew/", "model/", "io/", "plant/", "tools/", "sweep/", "options/",
                  "@hosts/stub/src", "@hosts/stub/demo"],
    "src/sweep/mpi": ["sweep/"],
    # The `sinew` command dispatches to the tools, the sweep and the stub host's commands.
    "src/cli": ["sinew/", "model/", "io/", "plant/", "tools/", "cli/", "sweep/", "options/",
                "@hosts/stub/src"],
    # The stub host's source and sink blocks read and write files with io/, as Simulink's own
    # From File and To File blocks do without the model's library; the model itself is reached
    # through the S-function, which is a client of sinew.h.
    "hosts/stub/src": ["sinew/", "io/", "model/error.h", "options/", "numerics/",
                       "sinew_host_controls.h",
                       "simstruc.h", "simulink.c", "cg_sfun.h"],
    # The pole demo and its tuning are commands, as src/cli's are: their controller design
    # (static optimisation at the start pose, moment arms, the muscle-gain matrix) uses the
    # tools, which the C ABI does not offer; the simulated arm is reached through the
    # S-function alone.
    "hosts/stub/demo": ["sinew/", "@hosts/stub/src", "io/", "model/", "plant/", "tools/",
                        "options/"],
    "hosts/stub/tools": ["@hosts/stub/src", "@hosts/stub/demo"],
    "hosts/stub/include": ["sinew/"],
    "hosts/fmi/src": ["fmi2"],
    "hosts/fmi/tools": ["@hosts/fmi/src", "sinew/sinew.h"],
    "sfunction": ["sinew/", "simstruc.h", "simulink.c", "cg_sfun.h", "mex.h", "scicos.h",
                  "scicos_block4.h", "sciprint.h"],
}

INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"')


def own_names(root, folder):
    return set(os.listdir(os.path.join(root, folder)))


def allowed(root, folder, included):
    if included in own_names(root, folder):
        return True
    base = folder.split("/")[-1]
    if folder.startswith("src/") and included.startswith(base + "/"):
        return True
    for rule in RULES[folder]:
        if rule.startswith("@"):
            if included in own_names(root, rule[1:]):
                return True
        elif included.startswith(rule):
            return True
    return False


def folder_of(root, folder, included):
    """The rule folder an include lands in (None: the folder itself or the system)."""
    if included in own_names(root, folder):
        return None
    for other in RULES:
        if other.startswith("src/") and included.startswith(other[4:] + "/") \
                and os.path.isfile(os.path.join(root, other, included[len(other) - 3:])):
            return other
        path = os.path.join(root, other)
        if os.path.isdir(path) and "/" not in included and included in own_names(root, other):
            return other
    return None


def find_cycle(edges):
    """A folder cycle in the include graph, as a list of folders, or None."""
    state = {}

    def visit(node, stack):
        state[node] = 1
        for nxt in sorted(edges.get(node, ())):
            if state.get(nxt) == 1:
                return stack[stack.index(nxt):] + [nxt] if nxt in stack else [node, nxt]
            if state.get(nxt) is None:
                found = visit(nxt, stack + [nxt])
                if found:
                    return found
        state[node] = 2
        return None

    for start in sorted(edges):
        if state.get(start) is None:
            found = visit(start, [start])
            if found:
                return found
    return None


def main():
    root = sys.argv[1] if len(sys.argv) > 1 else "."
    problems, checked = [], 0
    edges = {}
    for folder in sorted(RULES):
        path = os.path.join(root, folder)
        if not os.path.isdir(path):
            continue
        for name in sorted(os.listdir(path)):
            if not name.endswith((".c", ".cpp", ".h", ".hpp")):
                continue
            with open(os.path.join(path, name), encoding="utf-8") as f:
                for number, line in enumerate(f, 1):
                    m = INCLUDE.match(line)
                    if not m:
                        continue
                    checked += 1
                    target = folder_of(root, folder, m.group(1))
                    if target and target != folder:
                        edges.setdefault(folder, set()).add(target)
                    if not allowed(root, folder, m.group(1)):
                        problems.append(f"{folder}/{name}:{number}: {folder} -> {m.group(1)}")
    # Every folder holding sources must have a rule, so a new folder cannot slip past.
    for top in ("src", "hosts", "sfunction"):
        for dirpath, _, files in os.walk(os.path.join(root, top)):
            rel = os.path.relpath(dirpath, root)
            if any(f.endswith((".c", ".cpp", ".h")) for f in files) and rel not in RULES \
                    and "/tests" not in rel:
                problems.append(f"{rel}: a source folder with no layering rule in {__file__}")
    cycle = find_cycle(edges)
    if cycle:
        problems.append("a cycle between folders: " + " -> ".join(cycle))
    for p in problems:
        print(p)
    print(f"{checked} includes checked, {len(problems)} forbidden")
    if checked == 0:
        print("nothing checked: wrong source folder?")
        return 1
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
