"""scripts/report's machinery: runs each page's commands, renders, writes or checks docs/results.

A page (scripts/lib/report_pages/<name>.py) defines
  TITLE     the page's title
  ABOUT     Markdown: what the numbers are, what they are compared with, how to read them
  LONG      True: only with scripts/report --all (never by --check or ctest)
  COMMANDS  {key: Command(...)}: what to run
  render(r) Markdown of the results; r[key] is a command's output (parsed JSON, text,
            or an instruction count), r.measured(key, fn) wraps what depends on the
            wall clock (or on this machine's load) so that --check leaves it out
  summary(r) (optional) the page's row in README.md's table of results: (what, result,
            reference); the row is the line of README.md that holds <!-- report:NAME -->
  SUMMARY_MEASURED  True if the summary row depends on the wall clock (--check skips it)
Helpers for render: table(), fmt_int(), fmt(), measured blocks.
"""
import difflib
import importlib.util
import json
import os
import re
import shlex
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
README = os.path.join(ROOT, "README.md")
PAGES_DIR = os.path.join(ROOT, "scripts", "lib", "report_pages")
RESULTS_DIR = os.path.join(ROOT, "docs", "results")
MEASURED_BEGIN = "<!-- measured: varies from run to run, not compared by scripts/report --check -->"
MEASURED_END = "<!-- /measured -->"


class Command:
    """One program run.

    argv: list, "{bin}" is the build's bin folder, "{build}" the build folder, "{root}" the tree.
    kind: "json" (the last line of stdout that starts with '{', parsed), "json-doc" (all of
          stdout is one JSON document, e.g. Google Benchmark's), "text" (stdout),
          "callgrind" (instructions counted between the program's callgrind markers),
          "vcan" (argv under scripts/vcan; None if no vcan can be had here).
    deterministic: the output is the same on every run of one build (lockstep runs,
          instruction counts); only these run under --check.
    targets: CMake targets the command needs.
    shown: how a reader reproduces it (default: argv with build/bin).
    exit_ok: exit statuses that are results, not failures.
    """

    def __init__(self, argv, kind="json", deterministic=True, targets=(), shown=None, exit_ok=(0,), env=None):
        self.argv, self.kind, self.deterministic = list(argv), kind, deterministic
        self.targets, self.shown, self.exit_ok, self.env = list(targets), shown, tuple(exit_ok), env or {}

    def expand(self, build):
        subst = {"bin": os.path.join(build, "bin"), "build": build, "root": ROOT}
        return [a.format(**subst) for a in self.argv]

    def shown_line(self, build):
        if self.shown:
            return self.shown
        rel = os.path.relpath(build, ROOT)
        subst = {"bin": os.path.join(rel, "bin"), "build": rel, "root": "."}
        return " ".join(shlex.quote(a.format(**subst)) for a in self.argv)


class Results:
    def __init__(self, values, check):
        self.values, self.check = values, check

    def __getitem__(self, key):
        return self.values[key]

    def get(self, key, default=None):
        return self.values.get(key, default)

    def measured(self, key_or_keys, fn):
        keys = [key_or_keys] if isinstance(key_or_keys, str) else list(key_or_keys)
        if any(self.values.get(k) is None for k in keys):
            body = "(not measured in this run)"
        else:
            body = fn(*[self.values[k] for k in keys]).rstrip("\n")
        return f"\n{MEASURED_BEGIN}\n{body}\n{MEASURED_END}\n"


def table(headers, rows, align=None):
    """A Markdown table; align: string of 'l'/'r' per column."""
    align = align or "l" + "r" * (len(headers) - 1)
    out = ["| " + " | ".join(headers) + " |",
           "|" + "|".join("---:" if a == "r" else "---" for a in align) + "|"]
    for r in rows:
        out.append("| " + " | ".join(str(c) for c in r) + " |")
    return "\n".join(out) + "\n"


def fmt_int(n):
    return f"{int(round(n)):,}"


def fmt(x, digits=2):
    return "-" if x is None else f"{x:.{digits}f}"


def benchmark_medians(doc):
    """Google Benchmark JSON (--benchmark_format=json, repetitions): median CPU time in ns by name."""
    scale = {"ns": 1.0, "us": 1e3, "ms": 1e6, "s": 1e9}
    return {b["run_name"]: b["cpu_time"] * scale[b["time_unit"]] for b in doc["benchmarks"]
            if b.get("aggregate_name") == "median"}


def google_benchmark(binary, target, repetitions=5):
    """A Google Benchmark run of the CMake target `target`: CPU-time medians of `repetitions`
    (measured, not deterministic)."""
    return Command([binary, f"--benchmark_repetitions={repetitions}", "--benchmark_report_aggregates_only=true",
                    "--benchmark_format=json"], kind="json-doc", deterministic=False, targets=[target])


def expected_line(expected):
    """'Expected outcomes met: a b: yes, ...' from a program's {"expected": {name: bool}}."""
    return "\nExpected outcomes met: " + ", ".join(
        f"{k.replace('_', ' ')}: {'yes' if v else '**no**'}" for k, v in expected.items()) + ".\n"


def callgrind(argv, **kw):
    """Instructions between the program's CALLGRIND_START/STOP markers (deterministic)."""
    kw.setdefault("shown", "valgrind --tool=callgrind --instr-atstart=no " + " ".join(
        a.replace("{bin}", "build/bin") for a in argv))
    return Command(argv, kind="callgrind", **kw)


def discover():
    pages = {}
    for f in sorted(os.listdir(PAGES_DIR)):
        if not f.endswith(".py") or f.startswith("_"):
            continue
        name = f[:-3].replace("_", "-")
        spec = importlib.util.spec_from_file_location(f"loom_report_page_{f[:-3]}", os.path.join(PAGES_DIR, f))
        mod = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)
        mod.NAME = name
        mod.LONG = getattr(mod, "LONG", False)
        pages[name] = mod
    return pages


def checked(page):
    return not page.LONG and any(c.deterministic for c in page.COMMANDS.values())


def say(msg):
    print(f"[report] {msg}", file=sys.stderr, flush=True)


def run_command(cmd, build, page, key):
    argv = cmd.expand(build)
    env = dict(os.environ, LC_ALL="C", **cmd.env)
    start = time.time()
    say(f"{page}: {cmd.shown_line(build)}")
    if cmd.kind == "callgrind":
        with tempfile.TemporaryDirectory() as tmp:
            out = os.path.join(tmp, "callgrind.out")
            p = subprocess.run(["valgrind", "--tool=callgrind", "--instr-atstart=no", f"--callgrind-out-file={out}"]
                               + argv, capture_output=True, text=True, env=env)
            if p.returncode != 0:
                raise RuntimeError(f"{page}/{key}: callgrind run failed ({p.returncode}):\n{p.stderr[-2000:]}")
            with open(out) as f:
                for line in f:
                    if line.startswith("totals:"):  # with --instr-atstart=no "summary:" is 0
                        value = int(line.split()[1])
                        break
                else:
                    raise RuntimeError(f"{page}/{key}: no totals in the callgrind output")
    else:
        if cmd.kind == "vcan":
            argv = [os.path.join(ROOT, "scripts", "vcan"), "--"] + argv
        p = subprocess.run(argv, capture_output=True, text=True, env=env, cwd=ROOT)
        if cmd.kind == "vcan" and p.returncode == 77:
            say(f"{page}/{key}: skipped, no vcan here")
            return None
        if p.returncode not in cmd.exit_ok:
            raise RuntimeError(f"{page}/{key}: `{' '.join(argv)}` exited {p.returncode}:\n"
                               f"{p.stdout[-1500:]}\n{p.stderr[-1500:]}")
        if cmd.kind == "json-doc":
            value = json.loads(p.stdout)
        elif cmd.kind == "json":
            lines = [l for l in p.stdout.splitlines() if l.startswith("{")]
            if not lines:
                raise RuntimeError(f"{page}/{key}: no JSON line in the output of `{' '.join(argv)}`")
            value = json.loads(lines[-1])
            if isinstance(value, dict):
                value.setdefault("_exit", p.returncode)
                value.setdefault("_stdout", p.stdout)
        else:
            value = p.stdout
    say(f"{page}/{key}: {time.time() - start:.0f} s")
    return value


def render_page(page, values, build, check):
    r = Results(values, check)
    body = page.render(r).rstrip("\n")
    shown = []
    for c in page.COMMANDS.values():
        line = c.shown_line(build)
        if line not in shown:
            shown.append(line)
    about = page.ABOUT.strip()
    return (f"# {page.TITLE}\n\n"
            f"<!-- Generated by scripts/report {page.NAME} from the commands below; edit "
            f"scripts/lib/report_pages/{page.NAME.replace('-', '_')}.py, not this file. -->\n\n"
            f"{about}\n\n```sh\n" + "\n".join(shown) + "\n```\n\n" + body + "\n")


def index_text(pages):
    rows = []
    for name, p in pages.items():
        first = " ".join((p.__doc__ or p.TITLE).strip().split())
        cost = "long: `scripts/report --all`" if p.LONG else ("checked by ctest" if checked(p) else "measured")
        rows.append(f"| [{p.TITLE}]({name}.md) | {first} | `scripts/report {name}` | {cost} |")
    return ("# Results\n\n"
            "<!-- Generated by scripts/report from scripts/lib/report_pages/; do not edit. -->\n\n"
            "Every number on these pages is printed by the command shown at the top of its page and is\n"
            "regenerated by `scripts/report` (all the pages that are not long; `--all` for every page).\n"
            "Pages \"checked by ctest\" are compared with what their commands print now by\n"
            "`test_docs_results_<page>` in the release build; parts measured on the wall clock are marked\n"
            "and left out of the comparison. Machine: the shared 2-core development VM (Debian 12, x86-64),\n"
            "where timing is noisy: compare ratios and instruction counts, not microseconds. Instruction\n"
            "counts and lockstep results are exact for one build on one kind of CPU: they include glibc's\n"
            "libm (sin, cos, exp), which picks its variant by the CPU's features (FMA), so a machine of\n"
            "another kind may print slightly different counts and last digits.\n\n"
            "| page | what | regenerate | |\n|---|---|---|---|\n" + "\n".join(rows) + "\n\n"
            "To add a page: scripts/lib/report_pages/README.md.\n")


def summary_row(page, values, check):
    if not hasattr(page, "summary"):
        return None
    what, result, reference = page.summary(Results(values, check))
    return (f"| {what} | {result} | {reference} | [{page.NAME}](docs/results/{page.NAME}.md) "
            f"<!-- report:{page.NAME} --> |")


def readme_row(name):
    marker = f"<!-- report:{name} -->"
    try:
        for line in open(README):
            if marker in line:
                return line.rstrip("\n")
    except OSError:
        pass
    return None


def set_readme_row(name, row):
    marker = f"<!-- report:{name} -->"
    lines = open(README).read().split("\n")
    hit = [i for i, l in enumerate(lines) if marker in l]
    if not hit:
        say(f"README.md has no row for {name} (a line with {marker}); not updated")
        return
    lines[hit[0]] = row
    open(README, "w").write("\n".join(lines))


def strip_measured(text):
    out, skipping = [], False
    for line in text.splitlines():
        if line.strip() == MEASURED_BEGIN:
            skipping = True
            out.append(MEASURED_BEGIN)
            continue
        if line.strip() == MEASURED_END:
            skipping = False
        if not skipping:
            out.append(line.rstrip())
    return out


def ensure_built(build, targets):
    if not os.path.exists(os.path.join(build, "build.ninja")):
        if os.path.abspath(build) == os.path.join(ROOT, "build"):
            cmd = ["cmake", "--preset", "release"]
        else:
            cmd = ["cmake", "-S", ROOT, "-B", build, "-G", "Ninja", "-DCMAKE_BUILD_TYPE=Release"]
        say("configure: " + " ".join(cmd))
        os.makedirs(os.path.dirname(os.path.abspath(build)), exist_ok=True)
        with open(build + ".report-configure.log", "w") as log:
            if subprocess.run(cmd, cwd=ROOT, stdout=log, stderr=subprocess.STDOUT).returncode != 0:
                sys.exit(f"[report] configure failed (log: {build}.report-configure.log)")
    if targets:
        jobs = str(os.cpu_count() or 2)
        say("build: " + " ".join(sorted(targets)))
        p = subprocess.run(["cmake", "--build", build, "-j", jobs, "--target"] + sorted(targets),
                           cwd=ROOT, capture_output=True, text=True)
        if p.returncode != 0:
            sys.exit(f"[report] build failed:\n{p.stdout[-3000:]}\n{p.stderr[-2000:]}")


def main(args, doc):
    wanted, everything, check, listing, no_build = [], False, False, False, False
    build = os.path.join(ROOT, "build")
    i = 0
    while i < len(args):
        a = args[i]
        if a in ("-h", "--help"):
            print(doc.strip())
            return 0
        elif a == "--all":
            everything = True
        elif a == "--check":
            check = True
        elif a == "--list":
            listing = True
        elif a == "--no-build":
            no_build = True
        elif a in ("--index", "--check-index"):
            pass
        elif a == "--build-dir" and i + 1 < len(args):
            i += 1
            build = os.path.abspath(args[i])
        elif a.startswith("-"):
            print(f"[report] error: unknown option '{a}' (see --help)", file=sys.stderr)
            return 2
        else:
            wanted.append(a)
        i += 1
    pages = discover()
    if "--check-index" in args:
        path = os.path.join(RESULTS_DIR, "README.md")
        try:
            ok = open(path).read() == index_text(pages)
        except OSError:
            ok = False
        print(f"[report] docs/results/README.md {'matches' if ok else 'differs from'} the pages "
              f"in scripts/lib/report_pages" + ("" if ok else ": regenerate it with `scripts/report --index`"))
        return 0 if ok else 1
    if "--index" in args:
        os.makedirs(RESULTS_DIR, exist_ok=True)
        open(os.path.join(RESULTS_DIR, "README.md"), "w").write(index_text(pages))
        return 0
    if listing:
        for name, p in pages.items():
            cost = "long (--all)" if p.LONG else "default"
            print(f"{name:<20} {cost:<13} {'checked' if checked(p) else 'not checked'}  {p.TITLE}")
        return 0
    for w in wanted:
        if w not in pages:
            print(f"[report] error: no page '{w}' (scripts/report --list)", file=sys.stderr)
            return 2
    selected = [pages[w] for w in wanted] if wanted else [p for p in pages.values() if everything or not p.LONG]
    if check:
        selected = [p for p in selected if checked(p)]

    if not no_build:
        deps = subprocess.run(["bash", "-c", f"source {shlex.quote(os.path.join(ROOT, 'scripts/lib/common.sh'))}"
                               " && loom_install_deps"])
        if deps.returncode != 0:
            return 1
        targets = set()
        for p in selected:
            for c in p.COMMANDS.values():
                if c.deterministic or not check:
                    targets.update(c.targets)
        ensure_built(build, targets)

    failures = 0
    os.makedirs(RESULTS_DIR, exist_ok=True)
    if not check:
        open(os.path.join(RESULTS_DIR, "README.md"), "w").write(index_text(pages))
    for p in selected:
        values = {}
        try:
            for key, c in p.COMMANDS.items():
                values[key] = run_command(c, build, p.NAME, key) if (c.deterministic or not check) else None
            text = render_page(p, values, build, check)
        except (RuntimeError, OSError) as e:
            print(f"[report] {p.NAME}: FAILED: {e}", file=sys.stderr)
            failures += 1
            continue
        path = os.path.join(RESULTS_DIR, p.NAME + ".md")
        rel = os.path.relpath(path, ROOT)
        if check:
            try:
                committed = open(path).read()
            except OSError:
                print(f"[report] {p.NAME}: {rel} does not exist: generate it with scripts/report {p.NAME}")
                failures += 1
                continue
            a, b = strip_measured(committed), strip_measured(text)
            row = summary_row(p, values, check)
            if row is not None and not getattr(p, "SUMMARY_MEASURED", False) and readme_row(p.NAME) != row:
                print(f"[report] {p.NAME}: its row in README.md differs from what its commands print now:\n"
                      f"  committed: {readme_row(p.NAME)}\n  now:       {row}\n"
                      f"Regenerate it with `scripts/report {p.NAME}` and commit README.md.")
                failures += 1
            if a != b:
                print(f"[report] {p.NAME}: {rel} differs from what its commands print now "
                      f"(- committed, + now). Regenerate it with `scripts/report {p.NAME}` and commit it "
                      f"(after a merge conflict in it, too):")
                sys.stdout.writelines(difflib.unified_diff([l + "\n" for l in a], [l + "\n" for l in b],
                                                           rel, "now", n=1))
                failures += 1
            else:
                print(f"[report] {p.NAME}: {rel} matches its commands "
                      f"({sum(1 for c in p.COMMANDS.values() if c.deterministic)} deterministic)")
        else:
            with open(path, "w") as f:
                f.write(text)
            say(f"wrote {rel}")
            row = summary_row(p, values, check)
            if row is not None:
                set_readme_row(p.NAME, row)
    return 1 if failures else 0
