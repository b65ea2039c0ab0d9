#!/usr/bin/env python3
"""Check that every #include in the tree points down the layers.

    core <- robots, platform <- the controller (platform/controller) <- sim <- programs

A header belongs to the part whose include/ folder holds it (core/include,
platform/can/include, sim/programs/paper/include, ...). A file belongs to the
part it sits in. Allowed, by the including file's layer:

    core        core                      and no OS header (freestanding maths)
    (core, robots, platform and the controller include neither CLI11 nor nlohmann-json:
    the host programs' libraries)
    robots      core, robots
    platform    core, platform            (not the controller, robots, sim or a program)
    controller  core, robots, platform, controller
    sim         everything above but programs
    program     everything (a program is a leaf)

tests/, examples/ and toolchains/ are not checked (they sit on top of what
they test or show). Usage: check_layers.py [ROOT] -- exits 1 and names every
include that runs up the layers, 0 when there is none.
"""
import os
import re
import sys

SOURCE_SUFFIXES = (".hpp", ".h", ".cpp", ".cc")
SKIPPED_TOP = {"tests", "examples", "toolchains", "build", "cmake", "scripts", "docs", ".git", ".ci"}
ALLOWED = {
    "core": {"core"},
    "robots": {"core", "robots"},
    "platform": {"core", "platform"},
    "controller": {"core", "robots", "platform", "controller"},
    "sim": {"core", "robots", "platform", "controller", "sim"},
    "program": {"core", "robots", "platform", "controller", "sim", "program"},
}
# OS and threading headers core may not include (ARCHITECTURE: "never an OS header").
OS_HEADERS = re.compile(r"^(unistd\.h|pthread\.h|fcntl\.h|signal\.h|sys/.*|linux/.*|net/.*|netinet/.*|"
                        r"poll\.h|time\.h|thread|mutex|chrono|fstream|iostream|filesystem)$")
# The host programs' libraries (CLI11, nlohmann-json): programs only, never a library of
# core/, robots/, platform/ or the controller (a sim library is host code and may).
HOST_ONLY_HEADERS = re.compile(r"^(CLI|nlohmann)/")
INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]')


def layer_of(part):
    """The layer of a part: its path relative to the root, e.g. 'platform/can'."""
    top = part.split("/")[0]
    if "/programs/" in part + "/" or part.startswith("programs"):
        return "program"
    if part == "platform/controller" or part.startswith("platform/controller/"):
        return "controller"
    return top if top in ALLOWED else None


def part_of(relpath):
    """The part a file belongs to: the folder holding its include/ or src/ (or the file's folder)."""
    parts = relpath.split("/")
    for marker in ("include", "src"):
        if marker in parts:
            return "/".join(parts[: parts.index(marker)])
    return "/".join(parts[:-1])


def scan(root):
    headers = {}  # "loom/platform/can/bus.hpp" -> "platform/can"
    sources = []
    for dirpath, dirnames, filenames in os.walk(root):
        rel_dir = os.path.relpath(dirpath, root)
        top = rel_dir.split(os.sep)[0]
        if top in SKIPPED_TOP:
            dirnames[:] = []
            continue
        for name in filenames:
            if not name.endswith(SOURCE_SUFFIXES):
                continue
            rel = os.path.normpath(os.path.join(rel_dir, name)).replace(os.sep, "/")
            sources.append(rel)
            parts = rel.split("/")
            if "include" in parts:
                i = parts.index("include")
                headers["/".join(parts[i + 1:])] = "/".join(parts[:i])
    return headers, sources


def check(root):
    headers, sources = scan(root)
    problems = []
    for rel in sorted(sources):
        part = part_of(rel)
        layer = layer_of(part)
        if layer is None:
            continue
        with open(os.path.join(root, rel), encoding="utf-8", errors="replace") as f:
            for number, line in enumerate(f, 1):
                m = INCLUDE.match(line)
                if not m:
                    continue
                target = m.group(2)
                if layer == "core" and m.group(1) == "<" and OS_HEADERS.match(target):
                    problems.append(f"{rel}:{number}: core includes the OS/host header <{target}>")
                    continue
                if layer in ("core", "robots", "platform", "controller") and HOST_ONLY_HEADERS.match(target):
                    problems.append(f"{rel}:{number}: {layer} ({part}) includes <{target}>, a host program's library")
                    continue
                owner = headers.get(target)
                if owner is None:
                    continue  # a standard, Eigen or local header
                owner_layer = layer_of(owner)
                if owner_layer is None or owner == part:
                    continue
                if owner_layer not in ALLOWED[layer]:
                    problems.append(f"{rel}:{number}: {layer} ({part}) includes {target}, "
                                    f"a header of {owner_layer} ({owner})")
                elif owner_layer == "program" and layer != "program":
                    problems.append(f"{rel}:{number}: library {part} includes the program header {target}")
    return problems


def main():
    if len(sys.argv) > 1 and sys.argv[1] in ("-h", "--help"):
        print(__doc__.strip())
        return 0
    root = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "..")
    problems = check(os.path.abspath(root))
    for p in problems:
        print(p)
    if problems:
        print(f"{len(problems)} include(s) run up the layers")
        return 1
    print("every include points down the layers")
    return 0


if __name__ == "__main__":
    sys.exit(main())
