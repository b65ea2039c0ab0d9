#!/usr/bin/env python3
"""Heap, exception and RTTI audit of firmware libraries, over their real code.

usage: heap_audit.py [--objdump TOOL] [--min-functions N] [--expect-allocation] NAME FILE...

FILE: the library's static archive and its audit object (every public header
of the library compiled with -fkeep-inline-functions, so each inline function
is emitted, and its templates explicitly instantiated with the parameters the
firmware uses: tests/audit/CMakeLists.txt).

From the symbol tables and relocations (objdump -t -r) it builds the graph of
which symbol refers to which, starts at every symbol of loom's own code (its
name demangles to loom::...), and follows the references to everything they
reach, in any of the files. The audit fails if anything reachable is

  - an allocation or release: malloc, calloc, realloc, free, aligned_alloc,
    posix_memalign, memalign, operator new / new[] / delete / delete[] (every form),
  - an exception: __cxa_allocate_exception, __cxa_throw, __cxa_rethrow,
  - RTTI: __dynamic_cast or a typeinfo object,

printing the chain from loom's function to the symbol. Functions of the
standard library or Eigen that the headers emit but loom's code never calls
are not reachable and not reported. It also fails if the files hold fewer
than N of loom's functions (an audit of almost nothing proves nothing).

--expect-allocation: the files hold a planted allocation; succeed only if the
audit finds one (and the files exist and hold N functions).
"""
import argparse
import re
import subprocess
import sys
from collections import deque

FORBIDDEN_PLAIN = {"malloc", "calloc", "realloc", "free", "aligned_alloc", "posix_memalign", "memalign",
                   "_malloc_r", "_calloc_r", "_realloc_r", "_free_r", "__cxa_allocate_exception",
                   "__cxa_throw", "__cxa_rethrow", "__dynamic_cast"}
# operator new/delete in every form (_Znwm, _Znam, _ZdlPv, _ZdaPv, ... with nothrow/align_val_t/size).
FORBIDDEN_MANGLED = re.compile(r"^_Z(nw|na|dl|da)[a-zA-Z]")
TYPEINFO = re.compile(r"^_ZTI")


def demangle(names):
    names = list(names)
    if not names:
        return {}
    out = subprocess.run(["c++filt"], input="\n".join(names), capture_output=True, text=True, check=True).stdout
    return dict(zip(names, out.splitlines()))


def forbidden(name):
    return name in FORBIDDEN_PLAIN or bool(FORBIDDEN_MANGLED.match(name)) or bool(TYPEINFO.match(name))


class Graph:
    def __init__(self):
        self.defined_global = {}  # name -> node
        self.edges = {}  # node -> set of (kind, target) kind: 'node' or 'name'
        self.node_name = {}
        self.is_code = {}

    def parse(self, objdump, path):
        text = subprocess.run([objdump, "-t", "-r", "-w", path], capture_output=True, text=True)
        if text.returncode != 0:
            sys.exit(f"heap audit: {objdump} failed on {path}: {text.stderr.strip()}")
        member = None
        symbols = {}  # member -> list of (section, value, size, name, global)
        relocs = {}  # member -> list of (section, offset, target, addend)
        section = None
        mode = None
        for line in text.stdout.splitlines():
            m = re.match(r"^(\S.*):\s+file format", line)
            if m:
                member = m.group(1)
                symbols[member] = []
                relocs[member] = []
                mode = None
                continue
            if line.startswith("SYMBOL TABLE:"):
                mode = "sym"
                continue
            m = re.match(r"^RELOCATION RECORDS FOR \[(.*)\]:", line)
            if m:
                mode = "rel"
                section = m.group(1)
                continue
            if member is None or not line.strip():
                continue
            if mode == "sym":
                # value flags section size name   (flags: 7 columns of characters)
                m = re.match(r"^([0-9a-f]+) (.{7}) (\S+)\s+([0-9a-f]+)\s+(.*)$", line)
                if not m:
                    continue
                value, flags, sec, size, name = m.groups()
                name = name.split()[-1] if name else name
                if "d" in flags[5:7] or "f" in flags[5:7] or sec == "*ABS*":
                    continue  # section and file symbols
                symbols[member].append((sec, int(value, 16), int(size, 16), name, flags[0] in "gu!" or "w" in flags[1]))
            elif mode == "rel":
                m = re.match(r"^([0-9a-f]+)\s+(\S+)\s+(\S+)$", line)
                if not m:
                    continue
                offset, rtype, value = m.groups()
                mm = re.match(r"^(.*?)([+-]0x[0-9a-f]+)?$", value)
                target, addend = mm.group(1), int(mm.group(2).replace("0x", ""), 16) if mm.group(2) else 0
                # A PC-relative reference's addend is the target minus 4 (the rest of the instruction).
                if "PC32" in rtype or "PLT32" in rtype or "PCREL" in rtype:
                    addend += 4
                relocs[member].append((section, int(offset, 16), target, addend))
        for mem in symbols:
            self._add_member(path, mem, symbols[mem], relocs[mem])

    def _add_member(self, path, mem, syms, rels):
        by_section = {}
        local = {}
        for sec, value, size, name, is_global in syms:
            if sec == "*UND*":
                continue
            node = (path, mem, name)
            self.node_name[node] = name
            self.is_code[node] = sec.startswith(".text")
            self.edges.setdefault(node, set())
            by_section.setdefault(sec, []).append((value, size, node))
            local[name] = node
            if is_global:
                self.defined_global.setdefault(name, node)

        def containing(sec, offset):
            for value, size, node in by_section.get(sec, []):
                if value <= offset < value + max(size, 1):
                    return node
            return None

        for sec, offset, target, addend in rels:
            src = containing(sec, offset)
            if src is None:
                continue
            if target in by_section:  # a section-relative reference (a local function or constant)
                dst = containing(target, addend)
                if dst is not None:
                    self.edges[src].add(("node", dst))
                continue
            if target in local:
                self.edges[src].add(("node", local[target]))
            else:
                self.edges[src].add(("name", target))

    def resolve(self, edge):
        kind, t = edge
        if kind == "node":
            return t
        return self.defined_global.get(t, t)  # a name if defined nowhere (undefined symbol)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--objdump", default="objdump")
    ap.add_argument("--min-functions", type=int, default=1)
    ap.add_argument("--expect-allocation", action="store_true")
    ap.add_argument("name")
    ap.add_argument("files", nargs="+")
    a = ap.parse_args()

    g = Graph()
    a.files = [x for f in a.files for x in f.split(";") if x]  # CMake passes object lists ;-joined
    for f in a.files:
        try:
            open(f, "rb").close()
        except OSError as e:
            print(f"heap audit {a.name}: {f}: {e} (build it first)")
            return 2
        g.parse(a.objdump, f)

    names = {n: g.node_name[n] for n in g.node_name}
    dem = demangle(set(names.values()))
    roots = [n for n, name in names.items() if dem.get(name, name).startswith(("loom::", "void loom::"))
             or re.match(r"^(\S+ )?loom::", dem.get(name, name))]
    loom_functions = [n for n in roots if g.is_code.get(n)]

    # Breadth-first from loom's code; remember the parent for the chain.
    parent = {r: None for r in roots}
    queue = deque(roots)
    hits = []
    while queue:
        n = queue.popleft()
        for e in g.edges.get(n, ()):
            t = g.resolve(e)
            tname = g.node_name.get(t, t) if isinstance(t, tuple) else t
            if forbidden(tname):
                hits.append((n, tname))
                continue
            if isinstance(t, tuple) and t not in parent:
                parent[t] = n
                queue.append(t)

    def chain(n):
        out = []
        while n is not None:
            out.append(dem.get(g.node_name[n], g.node_name[n]))
            n = parent[n]
        return list(reversed(out))

    print(f"heap audit {a.name}: {len(loom_functions)} of loom's functions in {len(a.files)} files, "
          f"{len(parent)} symbols reachable from loom's code")
    status = 0
    if hits:
        shown = {}
        for n, tname in hits:
            shown.setdefault(tname, n)
        tdem = demangle(shown.keys())
        print(f"heap audit {a.name}: loom's code reaches {len(shown)} heap, exception or RTTI symbols:")
        for tname, n in sorted(shown.items()):
            print(f"  {tdem.get(tname, tname)}")
            print("      via " + " -> ".join(chain(n)[-4:]))
        status = 1
    if len(loom_functions) < a.min_functions:
        print(f"heap audit {a.name}: FAIL: only {len(loom_functions)} of loom's functions "
              f"(< {a.min_functions}): nothing to audit")
        return 1
    if a.expect_allocation:
        if status == 1:
            print(f"heap audit {a.name}: OK: the planted allocation is found")
            return 0
        print(f"heap audit {a.name}: FAIL: the planted allocation was not found")
        return 1
    if status == 0:
        print(f"heap audit {a.name}: OK: no heap, exception or RTTI symbol reachable")
    return status


if __name__ == "__main__":
    sys.exit(main())
