#!/usr/bin/env python3
"""include/sinew/sinew.h documents every load option and output name the library accepts, and
accepts every one it documents. The accepted names are read from the parsers' sources
(src/plant/load_options.cpp: `key == "..."`; the output selection in src/plant: `item == "..."`
and `{"group", ".suffix"}` for groups, `name + ".field"` for the per-muscle and per-coordinate
outputs); the documented
ones from the comment above sinew_model_load_ex. Usage: check_abi_docs.py SOURCE_DIR."""
import glob
import os
import re
import sys


def read(path):
    with open(path, encoding="utf-8") as f:
        return f.read()


def main():
    root = sys.argv[1] if len(sys.argv) > 1 else "."
    header = read(os.path.join(root, "include/sinew/sinew.h"))
    end = header.find("sinew_model_load_ex(")
    start = header.rfind("/*", 0, end)
    doc = header[start:end]
    if start < 0 or end < 0:
        print("sinew.h: no comment above sinew_model_load_ex")
        return 1
    documented_keys = set(re.findall(r"^\s*\*\s+([a-z_]+)=", doc, re.M))

    options = read(os.path.join(root, "src/plant/load_options.cpp"))
    parsed_keys = set(re.findall(r'key == "([a-z_]+)"', options))

    plant = "".join(read(p) for p in glob.glob(os.path.join(root, "src/plant/*.cpp")))
    groups = set(re.findall(r'item == "([a-z_]+)"', plant))
    groups |= set(re.findall(r'\{"([a-z_]+)", "\.[a-z_]+"\}', plant))  # {group, ".suffix"}
    fields = set(re.findall(r'\+ "\.([a-z_]*[a-z])"', plant))

    problems = []
    for k in sorted(parsed_keys - documented_keys):
        problems.append(f"load option '{k}' is accepted but not documented in sinew.h")
    for k in sorted(documented_keys - parsed_keys):
        problems.append(f"load option '{k}' is documented in sinew.h but not accepted")
    for name in sorted(groups | fields):
        if not re.search(r"\b" + re.escape(name) + r"\b", doc):
            problems.append(f"output '{name}' is accepted but not documented in sinew.h")
    for p in problems:
        print(p)
    checked = len(parsed_keys) + len(groups) + len(fields)
    print(f"{len(parsed_keys)} load options, {len(groups)} output groups, {len(fields)} output "
          f"fields checked; {len(problems)} problems")
    if len(parsed_keys) == 0 or len(groups) == 0 or len(fields) == 0:
        print("nothing found to check: have the parsers moved? update this script")
        return 1
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
