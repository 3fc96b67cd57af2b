#!/usr/bin/python3
"""The repository is all a user gets: no source, test, benchmark, CMake or launcher file may refer to a path
outside it (a development machine's sibling folders, a home directory, an environment variable that points at
one).

Checked in every file under the given root that is not build output or version-control data, by suffix
(.cpp .hpp .h .c .C .H .py .sh .in .cmake .txt CMakeLists.txt .yaml .md and the scripts in .ci/):
  * names that only exist beside a development checkout: `../shared`, `shared/reference`, `shared/paper`,
    `TFSI_SHARED_DIR`;
  * absolute paths into user or workspace folders: /work/, /home/, /root/;
  * relative paths made of `../` steps that leave the repository both from the file's own folder and from the
    repository root (e.g. `${CMAKE_SOURCE_DIR}/../data`).

usage: check_self_contained.py [--root DIR]      exit 0 if clean, 1 with one line per finding
       check_self_contained.py --self-test       the checker finds planted references (and no false ones)
"""
import argparse
import os
import re
import sys

SUFFIXES = (".cpp", ".hpp", ".h", ".c", ".C", ".H", ".py", ".sh", ".in", ".cmake", ".txt", ".yaml", ".yml",
            ".md", ".json")
SKIP_DIRS = {".git", "__pycache__"}
FORBIDDEN = [
    (re.compile(r"\.\./shared\b"), "a sibling folder 'shared' of the checkout"),
    (re.compile(r"\bshared/(reference|paper)\b"), "the development machine's shared/ folder"),
    (re.compile(r"TFSI_SHARED_DIR"), "an environment variable pointing outside the repository"),
    (re.compile(r"(?<![\w.])/(work|home|root)/"), "an absolute path into a user or workspace folder"),
]
RELATIVE = re.compile(r"(?<![\w.])((?:\.\./)+)([\w.-]*)")


def is_build_dir(name):
    return name.startswith("build") or name in ("demo-run", "out") or name.startswith("output")


def leaves(root, base, ups):
    """Does going up `ups` folders from `base` leave `root`?"""
    target = os.path.normpath(os.path.join(base, *([".."] * ups)))
    return os.path.relpath(target, root).startswith("..")


def scan(root, this_file):
    findings = []
    for d, dirs, files in os.walk(root):
        dirs[:] = sorted(x for x in dirs if x not in SKIP_DIRS and not (d == root and is_build_dir(x)))
        for f in sorted(files):
            if not (f.endswith(SUFFIXES) or f == "CMakeLists.txt" or os.path.basename(d) == ".ci"):
                continue
            path = os.path.join(d, f)
            if os.path.abspath(path) == this_file:
                continue  # the patterns themselves
            try:
                text = open(path, encoding="utf-8", errors="replace").read()
            except OSError:
                continue
            rel = os.path.relpath(path, root)
            for n, line in enumerate(text.splitlines(), 1):
                for pattern, why in FORBIDDEN:
                    if pattern.search(line):
                        findings.append(f"{rel}:{n}: {why}: {line.strip()[:120]}")
                for m in RELATIVE.finditer(line):
                    ups = m.group(1).count("../")
                    if leaves(root, d, ups) and leaves(root, root, ups):
                        findings.append(f"{rel}:{n}: relative path '{m.group(0)}' leaves the repository: "
                                        f"{line.strip()[:120]}")
    return findings


def self_test(this_file):
    """Plants one reference of each kind in a scratch tree, plus paths that stay inside it."""
    import tempfile
    with tempfile.TemporaryDirectory() as tmp:
        root = os.path.join(tmp, "repo")
        planted = {
            "CMakeLists.txt": 'set(D "${CMAKE_SOURCE_DIR}/../data")\n',
            "tests/CMakeLists.txt": 'set(S "${CMAKE_SOURCE_DIR}/../shared")\n',
            "benchmarks/a/a.py": 'open("/home/me/ref.csv")\nENV = "TFSI_SHARED_DIR"\n',
            "pd/src/k.cpp": '#include "../../../outside.hpp"\n',
        }
        clean = {
            "benchmarks/b/b.py": 'sys.path.insert(0, os.path.join(HERE, "..", "common"))\nx = "../common/f.py"\n',
            "engine/src/x.cpp": '#include "../include/y.hpp"\n// /usr/share/openfoam is a system path\n',
        }
        for rel, text in {**planted, **clean}.items():
            os.makedirs(os.path.dirname(os.path.join(root, rel)), exist_ok=True)
            open(os.path.join(root, rel), "w").write(text)
        found = scan(root, this_file)
        hit = {f.split(":")[0] for f in found}
        missed = sorted(set(planted) - hit)
        false = sorted(hit & set(clean))
        for f in found:
            print("  found:", f)
        if missed or false or len(found) != 5:
            print(f"self-test FAILED: missed {missed}, false findings {false}, {len(found)} findings (expected 5)")
            return 1
        print("self-test: every planted reference found, none in the clean files")
        return 0


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    here = os.path.dirname(os.path.abspath(__file__))
    ap.add_argument("--root", default=os.path.dirname(os.path.dirname(here)), help="repository root")
    ap.add_argument("--self-test", action="store_true", help="check the checker on planted references")
    a = ap.parse_args()
    if a.self_test:
        sys.exit(self_test(os.path.abspath(__file__)))
    root = os.path.abspath(a.root)
    findings = scan(root, os.path.abspath(__file__))
    for line in findings:
        print(line)
    print(f"{len(findings)} reference(s) to paths outside {root}" if findings else f"self-contained: {root}")
    sys.exit(1 if findings else 0)


if __name__ == "__main__":
    main()
