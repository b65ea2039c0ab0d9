#!/usr/bin/env python3
"""Analyses for scripts/measure-target.

  trace-count TRACE BEGIN_SYMBOL CALLER_SYMBOL|auto [--objdump OBJDUMP --elf ELF]
      Counts, in a QEMU `-singlestep -d exec,nochain` trace (one "Trace" line per
      executed instruction, ending with the symbol QEMU resolved), the
      instructions of every call of BEGIN_SYMBOL: from its first instruction up
      to the first instruction back in CALLER_SYMBOL ("auto": the function that
      ran just before the first call, whatever the compiler inlined the call
      into). Prints per-call counts and the functions that used most of them.
  stack BUILD_DIR ROOT_SYMBOL OBJDUMP ELF
      Worst-case stack of ROOT_SYMBOL: per-function frames and call edges from
      GCC's -fcallgraph-info=su files (*.ci) in BUILD_DIR; functions without
      such a file (newlib's libm, libgcc) get their frame and calls from the
      disassembly of ELF (push/vpush/sub sp prologue; bl and b.w tail calls).
"""
import collections
import glob
import re
import subprocess
import sys


def trace_count(trace, begin, caller, top=12):
    """Instructions from each entry of `begin` until control is back in `caller`.
    caller "auto": the symbol that ran just before the first entry of `begin`
    (the calling function, whatever the compiler inlined it into)."""
    counts, per_function = [], collections.Counter()
    inside, n, previous = False, 0, None
    with open(trace, errors="replace") as f:
        for line in f:
            if not line.startswith("Trace"):
                continue
            sym = line.rsplit("]", 1)[-1].strip()
            if not inside:
                if sym == begin and previous != begin:
                    if caller == "auto":
                        caller = previous
                    inside, n = True, 0
                else:
                    previous = sym
                    continue
            if sym == caller:
                counts.append(n)
                inside, previous = False, sym
                continue
            n += 1
            per_function[sym or "?"] += 1
    if not counts:
        sys.exit(f"error: no complete call of {begin} (returning to {caller}) in {trace}")
    print("calls", len(counts))
    print("instructions_per_call", " ".join(str(c) for c in counts))
    total = sum(counts)
    print("top_functions (share of all counted instructions):")
    for sym, c in per_function.most_common(top):
        print(f"  {100.0 * c / total:5.1f}%  {c // len(counts):7d}/call  {sym}")


def read_callgraph(build_dir):
    frames, edges, indirect = {}, collections.defaultdict(set), set()
    node_re = re.compile(r'node: \{ title: "([^"]+)" label: "([^"]*)"')
    edge_re = re.compile(r'edge: \{ sourcename: "([^"]+)" targetname: "([^"]+)"')
    for ci in glob.glob(f"{build_dir}/**/*.ci", recursive=True):
        with open(ci, errors="replace") as f:
            for line in f:
                m = node_re.search(line)
                if m:
                    sz = re.search(r"\\n(\d+) bytes \((static|dynamic[^)]*)\)", m.group(2))
                    if sz:
                        frames[m.group(1)] = max(frames.get(m.group(1), 0), int(sz.group(1)))
                        if sz.group(2) != "static":
                            indirect.add(m.group(1) + " (dynamic frame)")
                    continue
                m = edge_re.search(line)
                if m:
                    edges[m.group(1)].add(m.group(2))
    return frames, edges, indirect


def read_disassembly(objdump, elf):
    """Frame size and callees of every function in the ELF, from its code."""
    out = subprocess.run([objdump, "-d", "--no-show-raw-insn", elf], capture_output=True, text=True,
                         check=True).stdout
    frames, calls, current, prologue = {}, collections.defaultdict(set), None, True
    fn_re = re.compile(r"^[0-9a-f]+ <([^>]+)>:")
    for line in out.splitlines():
        m = fn_re.match(line)
        if m:
            current, prologue = m.group(1), True
            frames[current] = 0
            continue
        if current is None or "\t" not in line:
            continue
        parts = line.split("\t")
        if len(parts) < 2:
            continue
        op = parts[1].strip()
        args = parts[2].strip() if len(parts) > 2 else ""
        if prologue:
            if op.startswith("push") or op.startswith("stmdb") and args.startswith("sp!"):
                frames[current] += 4 * count_registers(args)
            elif op.startswith("vpush"):
                frames[current] += 8 * count_registers(args)
            elif re.match(r"subw?(\.w)?$", op) and re.match(r"sp, (sp, )?#\d+", args):
                frames[current] += int(args.rsplit("#", 1)[1].split()[0])
            elif op.startswith("str") and re.search(r"\[sp, #-(\d+)\]!", args):
                frames[current] += int(re.search(r"\[sp, #-(\d+)\]!", args).group(1))
            elif op.startswith("b") or op.startswith("cb"):
                prologue = False  # the prologue ends at the first branch
        if op in ("bl", "b.w", "b") and "<" in args:
            target = args.split("<", 1)[1].split(">", 1)[0]
            if "+" not in target and target != current:
                calls[current].add(target)
        elif op.startswith("blx"):
            calls[current].add("__indirect_call")
    return frames, calls


def count_registers(reglist):
    n = 0
    for part in reglist.strip("{} ").split(","):
        part = part.strip()
        if "-" in part:
            a, b = part.split("-")
            n += int(re.sub(r"\D", "", b)) - int(re.sub(r"\D", "", a)) + 1
        elif part:
            n += 1
    return n


def worst_stack(build_dir, root, objdump, elf):
    ci_frames, ci_edges, notes = read_callgraph(build_dir)
    asm_frames, asm_calls = read_disassembly(objdump, elf)
    demangled = {}
    memo, on_path, unknown, recursive = {}, set(), set(), set()

    def frame(fn):
        if fn in ci_frames:
            return ci_frames[fn], "su"
        if fn in asm_frames:
            return asm_frames[fn], "asm"
        return None, None

    def callees(fn):
        if fn in ci_frames:
            return ci_edges.get(fn, set())
        return asm_calls.get(fn, set())

    def depth(fn):
        if fn in memo:
            return memo[fn]
        if fn == "__indirect_call":
            unknown.add("indirect call")
            return 0, [fn]
        if fn in on_path:
            recursive.add(fn)
            return 0, [fn + " (recursion)"]
        size, _ = frame(fn)
        if size is None:
            if fn in asm_frames or fn.startswith("__builtin"):
                size = 0
            else:
                # Inlined away or resolved to another name: not in the image.
                return 0, []
        on_path.add(fn)
        best, best_path = 0, []
        for c in sorted(callees(fn)):
            d, p = depth(c)
            if d > best:
                best, best_path = d, p
        on_path.discard(fn)
        memo[fn] = (size + best, [fn] + best_path)
        return memo[fn]

    total, path = depth(root)
    names = subprocess.run(["c++filt"], input="\n".join(path), capture_output=True, text=True).stdout.split("\n")
    print("worst_case_stack_bytes", total)
    print("worst_path (frame bytes, source of the size: su = -fstack-usage, asm = disassembly):")
    for mangled, name in zip(path, names):
        size, src = frame(mangled.replace(" (recursion)", ""))
        print(f"  {size if size is not None else 0:6d}  {src or '-':3s}  {name[:110]}")
    if recursive:
        print("recursion (bound not proven):", ", ".join(sorted(recursive)))
    if unknown or notes:
        print("not bounded by the analysis:", ", ".join(sorted(unknown | notes)))


if __name__ == "__main__":
    if len(sys.argv) >= 5 and sys.argv[1] == "trace-count":
        trace_count(sys.argv[2], sys.argv[3], sys.argv[4])
    elif len(sys.argv) == 6 and sys.argv[1] == "stack":
        worst_stack(*sys.argv[2:])
    else:
        print(__doc__)
        sys.exit(0 if len(sys.argv) > 1 and sys.argv[1] in ("-h", "--help") else 2)
