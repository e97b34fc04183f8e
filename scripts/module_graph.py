#!/usr/bin/env python3
"""The module graph of fulcrum, read from the headers' #include lines.

Every header include/fulcrum/<module>/*.hpp (and the umbrella include/fulcrum/<module>.hpp) names
the modules and outside libraries it includes. From them:

  scripts/module_graph.py            prints the graph block that docs/index.md holds
  scripts/module_graph.py --check    fails (exit 1) when the include graph has a cycle, when a module
                                     includes a module or library its CMake target (fulcrum_deps_<m>
                                     in CMakeLists.txt) does not link, directly or through the modules
                                     it links, when a target links a module no header of it includes,
                                     when a library module includes `sim` (simulations and test
                                     doubles are a leaf: nothing that ships to a robot includes them),
                                     or when docs/index.md's block is not the one printed
  scripts/module_graph.py --write    rewrites docs/index.md's block

Standard library only; run by CTest (docs.module_graph).
"""
import pathlib
import re
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent
BEGIN, END = "<!-- module-graph:begin (scripts/module_graph.py --write) -->", "<!-- module-graph:end -->"
# Outside libraries: include prefix -> the CMake target that provides it.
LIBRARIES = {
    "Eigen/": "Eigen3::Eigen",
    "cholmod": "SuiteSparse::CHOLMOD",
    "nlohmann/": "nlohmann_json::nlohmann_json",
    "sodium": "PkgConfig::SODIUM",
    "yaml-cpp/": "yaml-cpp",
    "thread": "Threads::Threads",
}
INCLUDE = re.compile(r'^\s*#\s*include\s*[<"]([^>"]+)[>"]', re.M)


def modules_in_cmake():
    text = (ROOT / "CMakeLists.txt").read_text()
    order = re.search(r"set\(FULCRUM_MODULES ([^)]*)\)", text).group(1).split()
    deps = {}
    for m in order:
        found = re.search(r"set\(fulcrum_deps_%s ([^)]*)\)" % m, text)
        deps[m] = found.group(1).split() if found else []
    return order, deps


def includes(order):
    """module -> (modules it includes, outside libraries it includes)"""
    out = {}
    for m in order:
        files = sorted((ROOT / "include/fulcrum" / m).glob("*.hpp"))
        umbrella = ROOT / "include/fulcrum" / (m + ".hpp")
        if umbrella.exists():
            files.append(umbrella)
        mods, libs = set(), set()
        for f in files:
            for inc in INCLUDE.findall(f.read_text()):
                if inc.startswith("fulcrum/"):
                    other = inc.split("/")[1].removesuffix(".hpp")
                    if other != m and other in order:
                        mods.add(other)
                    continue
                for prefix, target in LIBRARIES.items():
                    if inc.startswith(prefix) or (prefix == "thread" and inc == "thread"):
                        libs.add(target)
        out[m] = (mods, libs)
    return out


def closure(m, deps, seen=None):
    """Everything module m's target links, directly or through its module dependencies."""
    seen = set() if seen is None else seen
    for d in deps[m]:
        if d in seen:
            continue
        seen.add(d)
        if d.startswith("fulcrum_"):
            closure(d.removeprefix("fulcrum_"), deps, seen)
    return seen


def cycle(order, inc):
    state = {}

    def visit(m, path):
        state[m] = 1
        for d in sorted(inc[m][0]):
            if state.get(d) == 1:
                return path + [m, d]
            if d not in state:
                found = visit(d, path + [m])
                if found:
                    return found
        state[m] = 2
        return None

    for m in order:
        if m not in state:
            found = visit(m, [])
            if found:
                return found
    return None


def block(order, inc):
    lines = [BEGIN, "", "```mermaid", "graph BT"]
    for m in order:
        for d in sorted(inc[m][0], key=order.index):
            lines.append(f"  {m} --> {d}")
    lines += ["```", "", "| module | includes (fulcrum) | includes (outside) |", "|---|---|---|"]
    for m in order:
        mods = ", ".join(sorted(inc[m][0], key=order.index)) or "—"
        libs = ", ".join(sorted(inc[m][1])) or "—"
        lines.append(f"| `{m}` | {mods} | {libs} |")
    lines += ["", END]
    return "\n".join(lines)


def main(argv):
    order, deps = modules_in_cmake()
    inc = includes(order)
    text = block(order, inc)
    if "--check" not in argv and "--write" not in argv:
        print(text)
        return 0
    index = ROOT / "docs/index.md"
    doc = index.read_text()
    if "--write" in argv:
        if BEGIN in doc:
            doc = doc[: doc.index(BEGIN)] + text + doc[doc.index(END) + len(END):]
        else:
            doc += "\n" + text + "\n"
        index.write_text(doc)
        return 0
    problems = []
    c = cycle(order, inc)
    if c:
        problems.append("include cycle: " + " -> ".join(c))
    for m in order:
        linked = closure(m, deps)
        for d in sorted(inc[m][0]):
            if "fulcrum_" + d not in linked:
                problems.append(f"{m} includes fulcrum/{d}/ but fulcrum_{m} does not link fulcrum_{d}")
        for lib in sorted(inc[m][1]):
            if lib not in linked:
                problems.append(f"{m} includes {lib}'s headers but fulcrum_{m} does not link {lib}")
        if m != "sim" and "sim" in inc[m][0]:
            problems.append(f"{m} includes fulcrum/sim/: simulations never enter a library module")
        for d in deps[m]:
            if d.startswith("fulcrum_") and d.removeprefix("fulcrum_") not in inc[m][0]:
                problems.append(f"fulcrum_{m} links {d}, which no header of {m} includes")
    if BEGIN not in doc or doc[doc.index(BEGIN): doc.index(END) + len(END)] != text:
        problems.append("docs/index.md's module graph is not current: run scripts/module_graph.py --write")
    for p in problems:
        print("module graph:", p, file=sys.stderr)
    if not problems:
        print(f"module graph: {len(order)} modules, acyclic, CMake links what the headers include, docs/index.md current")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
