#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Checks that docs/paper_map.md names only things that exist.

    /usr/bin/python3 tools/check_paper_map.py [REPO]

In every table row of the map, each backticked token that is
- a path (src/, tests/, python/, apps/, scenarios/, tools/, docs/, examples/)
  must exist;
- a C++ name `ns::A::b` must have its module folder src/perimeter/<ns>/ hold
  each of A and b as a word in its sources (declarations stay in headers when
  .cpp files are split);
- a GoogleTest case `Suite.Name` must be a TEST/TEST_F/TEST_P in some *_test.cpp;
- a check finding `group.id` (lower case) must be added by analysis/check*.cpp;
- `test_file.py::test_fn` must be a function of python/tests/test_file.py;
- a ctest name `something_test` must be an add_test(NAME ...) of some CMakeLists.txt.
Exit status 0 when every name is found, 1 otherwise (each missing one is printed).
"""
import glob
import os
import re
import sys

root = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), ".."))


def read(path):
    try:
        with open(path, encoding="utf-8", errors="replace") as f:
            return f.read()
    except OSError:
        return ""


def words_of(folder):
    text = "".join(read(p) for ext in ("hpp", "cpp", "h") for p in glob.glob(os.path.join(folder, f"*.{ext}")))
    return set(re.findall(r"[A-Za-z_][A-Za-z0-9_]*", text))


test_sources = [p for p in glob.glob(os.path.join(root, "**", "*_test.cpp"), recursive=True)
                if "/build" not in p[len(root):]]
tests = set()
for p in test_sources:
    tests.update(f"{a}.{b}" for a, b in re.findall(r"\bTEST(?:_F|_P)?\(\s*(\w+)\s*,\s*(\w+)\s*\)", read(p)))
check_sources = "".join(read(p) for p in glob.glob(os.path.join(root, "src/perimeter/analysis/*.cpp")))
findings = {f"{a}.{b}" for a, b in re.findall(r'add\("([a-z0-9_]+)", "([a-z0-9_]+)"', check_sources)}
cmake = "".join(read(p) for p in glob.glob(os.path.join(root, "**", "CMakeLists.txt"), recursive=True)
                if "/build" not in p[len(root):])
ctests = set(re.findall(r"add_test\(NAME\s+([A-Za-z0-9_]+)", cmake))
ctests.update(f"runtime_{c}" for c in ("converge", "kill_restart", "blackout", "faults", "signals", "quadrotor"))
module_words = {}

text = read(os.path.join(root, "docs", "paper_map.md"))
missing = []
count = 0
for line in text.splitlines():
    if not line.startswith("|") or line.startswith("|---") or line.startswith("| paper"):
        continue
    for tok in re.findall(r"`([^`]+)`", line):
        kind = None
        if re.fullmatch(r"(src|tests|python|apps|scenarios|tools|docs|examples)/[\w./-]+", tok):
            kind, ok = "file", os.path.exists(os.path.join(root, tok))
        elif re.fullmatch(r"[a-z]+(::[A-Za-z_]\w*)+", tok):
            parts = tok.split("::")
            folder = os.path.join(root, "src", "perimeter", parts[0])
            if parts[0] not in module_words:
                module_words[parts[0]] = words_of(folder)
            kind, ok = "name", all(p in module_words[parts[0]] for p in parts[1:])
        elif re.fullmatch(r"[A-Z]\w*\.[A-Z]\w*", tok):
            kind, ok = "test", tok in tests
        elif re.fullmatch(r"(curve|assumption[123]|theorem1|parameters|capacity)\.[a-z0-9_]+", tok):
            kind, ok = "finding", tok in findings
        elif re.fullmatch(r"test_\w+\.py::test_\w+", tok):
            f, fn = tok.split("::")
            kind, ok = "python test", re.search(rf"^def {fn}\(", read(os.path.join(root, "python", "tests", f)), re.M)
        elif re.fullmatch(r"[a-z0-9_]+_test", tok):
            kind, ok = "ctest", tok in ctests
        if kind:
            count += 1
            if not ok:
                missing.append(f"{kind}: {tok}")
for m in missing:
    print("missing", m)
print(f"check_paper_map: {count} names checked, {len(missing)} missing")
sys.exit(1 if missing else 0)
