"""Checks an FMI 2.0 modelDescription.xml for the rules the schema cannot express (FMI 2.0.5,
sections 2.2.7 and 2.2.8): unique names and value references, legal causality / variability /
initial combinations, start values where required and absent where forbidden, derivative
attributes that point at continuous states, and a ModelStructure that lists every output, every
state derivative and the initial unknowns by valid indices. Prints one line per problem and
exits 1 if there is any."""
import sys
import xml.etree.ElementTree as ET

# Allowed `initial` values per (causality, variability), and the default; None: no initial.
INITIAL = {
    ("parameter", "fixed"): ({"exact"}, "exact"),
    ("parameter", "tunable"): ({"exact"}, "exact"),
    ("calculatedParameter", "fixed"): ({"approx", "calculated"}, "calculated"),
    ("calculatedParameter", "tunable"): ({"approx", "calculated"}, "calculated"),
    ("input", "discrete"): (set(), None),
    ("input", "continuous"): (set(), None),
    ("output", "constant"): ({"exact"}, "exact"),
    ("output", "discrete"): ({"exact", "approx", "calculated"}, "calculated"),
    ("output", "continuous"): ({"exact", "approx", "calculated"}, "calculated"),
    ("local", "constant"): ({"exact"}, "exact"),
    ("local", "fixed"): ({"approx", "calculated"}, "calculated"),
    ("local", "tunable"): ({"approx", "calculated"}, "calculated"),
    ("local", "discrete"): ({"exact", "approx", "calculated"}, "calculated"),
    ("local", "continuous"): ({"exact", "approx", "calculated"}, "calculated"),
    ("independent", "continuous"): (set(), None),
}


def indices(parent, tag):
    node = parent.find(tag) if parent is not None else None
    return [] if node is None else [u for u in node.findall("Unknown")]


def check(path):
    problems = []
    root = ET.parse(path).getroot()
    variables = root.find("ModelVariables").findall("ScalarVariable")
    names, refs = set(), set()
    initial_of = {}
    for i, v in enumerate(variables, start=1):
        name, vr = v.get("name"), v.get("valueReference")
        where = f"variable {i} '{name}'"
        if name in names:
            problems.append(f"{where}: name used twice")
        names.add(name)
        if vr in refs:
            problems.append(f"{where}: valueReference {vr} used twice among Real variables")
        refs.add(vr)
        causality = v.get("causality", "local")
        variability = v.get("variability", "continuous")
        if (causality, variability) not in INITIAL:
            problems.append(f"{where}: causality={causality} with variability={variability}")
            continue
        allowed, default = INITIAL[(causality, variability)]
        initial = v.get("initial")
        if initial is not None and initial not in allowed:
            problems.append(f"{where}: initial={initial} not allowed for {causality}/{variability}")
        initial = initial or default
        initial_of[i] = initial
        real = v.find("Real")
        if real is None:
            problems.append(f"{where}: not a Real")
            continue
        has_start = real.get("start") is not None
        needs_start = causality in ("input", "parameter") or initial in ("exact", "approx")
        if needs_start and not has_start:
            problems.append(f"{where}: no start value (required for {causality}, initial={initial})")
        if initial == "calculated" and has_start:
            problems.append(f"{where}: start value with initial=calculated")
    count = len(variables)

    def variable(index, where):
        if not index.isdigit() or not 1 <= int(index) <= count:
            problems.append(f"{where}: index {index} is not a variable (1..{count})")
            return None
        return variables[int(index) - 1]

    states = []
    for i, v in enumerate(variables, start=1):
        target = v.find("Real").get("derivative") if v.find("Real") is not None else None
        if target is None:
            continue
        state = variable(target, f"variable {i} derivative")
        if state is not None and (state.get("variability", "continuous") != "continuous"
                                  or state.get("causality", "local") not in ("local", "output")):
            problems.append(f"variable {i}: derivative of '{state.get('name')}', which is not a "
                            "continuous local or output variable")
        states.append(int(target))
    structure = root.find("ModelStructure")
    listed_outputs = [u.get("index") for u in indices(structure, "Outputs")]
    outputs = [str(i) for i, v in enumerate(variables, start=1) if v.get("causality") == "output"]
    if sorted(listed_outputs, key=int) != outputs:
        problems.append(f"ModelStructure/Outputs lists {listed_outputs}, the outputs are {outputs}")
    knowns = {str(s) for s in states} | {
        str(i) for i, v in enumerate(variables, start=1) if v.get("causality") in ("input", "independent")}
    for u in indices(structure, "Outputs") + indices(structure, "Derivatives"):
        for d in (u.get("dependencies") or "").split():
            if d not in knowns:
                problems.append(f"ModelStructure: {u.get('index')} depends on {d}, not a state or input")
    derivatives = [u.get("index") for u in indices(structure, "Derivatives")]
    declared = [str(i) for i, v in enumerate(variables, start=1)
                if v.find("Real") is not None and v.find("Real").get("derivative")]
    if sorted(derivatives, key=int) != declared:
        problems.append(f"ModelStructure/Derivatives lists {derivatives}, the derivatives are {declared}")
    # Initial unknowns: outputs, state derivatives and states that are calculated or approx.
    expected = sorted({i for i in initial_of if initial_of[i] in ("approx", "calculated") and (
        variables[i - 1].get("causality") == "output" or str(i) in declared
        or i in states)})
    initial_unknowns = [int(u.get("index")) for u in indices(structure, "InitialUnknowns")]
    if initial_unknowns != expected:
        problems.append(f"ModelStructure/InitialUnknowns lists {initial_unknowns}, expected {expected}")
    n_indicators = int(root.get("numberOfEventIndicators", "0"))
    if n_indicators < 0:
        problems.append("numberOfEventIndicators is negative")
    for p in problems:
        print(f"{path}: {p}")
    print(f"{path}: {count} variables, {len(states)} states, {len(outputs)} outputs checked")
    return 1 if problems or count == 0 else 0


if __name__ == "__main__":
    sys.exit(max(check(p) for p in sys.argv[1:]))
