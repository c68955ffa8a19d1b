"""Runs every ```python block of the given Markdown files, each in a fresh interpreter in the
current folder; prints one line per block and exits 1 if any block fails (or none was found).

    python3 run_doc_blocks.py docs/python.md README.md
"""
import re
import subprocess
import sys

FENCE = re.compile(r"^```python[ \t]*\n(.*?)^```[ \t]*$", re.M | re.S)


def blocks(path):
    with open(path) as f:
        text = f.read()
    for match in FENCE.finditer(text):
        line = text.count("\n", 0, match.start()) + 1
        yield line, match.group(1)


def main(paths):
    ran = failed = 0
    for path in paths:
        for line, code in blocks(path):
            ran += 1
            run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
            status = "ok" if run.returncode == 0 else "FAILED (exit %d)" % run.returncode
            print("%s:%d: %s" % (path, line, status))
            if run.returncode != 0:
                failed += 1
                sys.stdout.write(run.stdout + run.stderr)
    print("%d block(s) run, %d failed" % (ran, failed))
    return 1 if failed or ran == 0 else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
