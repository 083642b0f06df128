"""The workspace's layering: imports run one way, and every import across packages is declared in package.xml.

Reads the source (no imports are executed): every ``import`` and ``from ... import`` in the packages' Python
modules and node scripts, function-level (lazy) imports included, because a lazy import is still a dependency
that breaks at run time when the package is missing. Checks

* the module import graph has no cycle (inside a package as well as across packages);
* the package graph has no cycle, and every uav4pe package a module imports is declared in its package.xml;
* the uav4pe packages a package.xml declares form no cycle either (catkin orders builds by them);
* a launch or rostest file starts nodes only of packages its package declares (or itself);
* the layering of the design: msgs <- environments <- {mission_planner, vision, hardware} <- navigation <-
  experiments (a package may import only packages of lower layers).
"""
import ast
import pathlib
import re
import xml.etree.ElementTree as ET

import pytest

SRC = pathlib.Path(__file__).resolve().parents[1] / "src"   # tests read the source tree itself
LAYERS = {
    "uav4pe_msgs": 0,
    "uav4pe_environments": 1,
    "uav4pe_mission_planner": 2, "uav4pe_vision": 2, "uav4pe_hardware": 2,
    "uav4pe_navigation": 3,
    "uav4pe_experiments": 4,
}


def packages():
    return sorted(p.parent.name for p in SRC.glob("uav4pe_*/package.xml"))


def declared_dependencies(pkg):
    root = ET.parse(SRC / pkg / "package.xml").getroot()
    tags = ("depend", "exec_depend", "build_depend", "build_export_depend", "run_depend")
    return {el.text.strip() for tag in tags for el in root.findall(tag)}


def python_files(pkg):
    """(module name, path) of the package's library modules and its node scripts."""
    base = SRC / pkg / "src"
    for path in sorted(base.rglob("*.py")):
        rel = path.relative_to(base).with_suffix("")
        parts = list(rel.parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        yield ".".join(parts), path, path.name == "__init__.py"
    scripts = SRC / pkg / "scripts"
    if scripts.is_dir():
        for path in sorted(scripts.iterdir()):
            if path.is_file() and path.read_text(errors="replace").startswith("#!/usr/bin/env python"):
                yield "%s.scripts.%s" % (pkg, path.name), path, False


def imported_modules(module, path, is_package):
    """Absolute names of the uav4pe modules that ``path`` imports (relative imports resolved)."""
    tree = ast.parse(path.read_text(), filename=str(path))
    package_parts = module.split(".") if is_package else module.split(".")[:-1]
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package_parts[:len(package_parts) - (node.level - 1)]
                prefix = ".".join(base + ([node.module] if node.module else []))
            else:
                prefix = node.module or ""
            names = [prefix + "." + alias.name for alias in node.names] + [prefix]
        else:
            continue
        for name in names:
            if name.startswith("uav4pe_"):
                found.add(name)
    return found


def module_graph():
    """{module: set of uav4pe modules it imports}, with imported names resolved to the modules that exist."""
    files = {}
    for pkg in packages():
        for module, path, is_package in python_files(pkg):
            files[module] = (path, is_package)
    graph = {}
    for module, (path, is_package) in files.items():
        targets = set()
        for name in imported_modules(module, path, is_package):
            while name and name not in files:   # "pkg.mod.Class" -> "pkg.mod"; a missing module stays by package
                name = name.rpartition(".")[0]
            if name and name != module:
                targets.add(name)
        graph[module] = targets
    return graph


def find_cycle(graph):
    """One cycle of the directed graph as a list of nodes, or None."""
    WHITE, GREY, BLACK = 0, 1, 2
    colour = {node: WHITE for node in graph}
    stack = []

    def visit(node):
        colour[node] = GREY
        stack.append(node)
        for succ in sorted(graph.get(node, ())):
            if colour.get(succ, BLACK) == GREY:
                return stack[stack.index(succ):] + [succ]
            if colour.get(succ) == WHITE:
                cycle = visit(succ)
                if cycle:
                    return cycle
        stack.pop()
        colour[node] = BLACK
        return None

    for node in sorted(graph):
        if colour[node] == WHITE:
            cycle = visit(node)
            if cycle:
                return cycle
    return None


def package_of(module):
    return module.split(".")[0]


def test_the_seven_packages_are_all_layered():
    assert set(packages()) == set(LAYERS)


def test_no_module_import_cycle():
    cycle = find_cycle(module_graph())
    assert cycle is None, "import cycle: " + " -> ".join(cycle)


def test_every_cross_package_import_is_declared_and_runs_down_the_layers():
    problems = []
    for module, targets in sorted(module_graph().items()):
        pkg = package_of(module)
        declared = declared_dependencies(pkg)
        for target in sorted(targets):
            other = package_of(target)
            if other == pkg:
                continue
            if other not in declared:
                problems.append("%s imports %s, but %s/package.xml does not declare %s" % (module, target, pkg, other))
            if LAYERS[other] >= LAYERS[pkg]:
                problems.append("%s (layer %d) imports %s (layer %d): imports must run down the layers"
                                % (module, LAYERS[pkg], target, LAYERS[other]))
    assert not problems, "\n".join(problems)


def test_package_manifests_have_no_cycle_and_run_down_the_layers():
    graph = {pkg: {d for d in declared_dependencies(pkg) if d in LAYERS} for pkg in packages()}
    cycle = find_cycle(graph)
    assert cycle is None, "package.xml dependency cycle: " + " -> ".join(cycle)
    upward = ["%s declares %s" % (pkg, dep) for pkg, deps in graph.items() for dep in deps
              if LAYERS[dep] >= LAYERS[pkg]]
    assert not upward, "package.xml dependencies must run down the layers: " + "; ".join(upward)


LAUNCH_PKG = re.compile(r'\bpkg="([^"]+)"|\$\(find ([a-zA-Z0-9_]+)\)')


@pytest.mark.parametrize("pkg", sorted(LAYERS))
def test_launch_files_start_only_declared_packages(pkg):
    declared = declared_dependencies(pkg) | {pkg, "rostest"}
    problems = []
    for path in sorted((SRC / pkg).rglob("*.launch")) + sorted((SRC / pkg).rglob("*.test")):
        for match in LAUNCH_PKG.finditer(path.read_text()):
            used = match.group(1) or match.group(2)
            if used not in declared:
                problems.append("%s uses package %s, which %s/package.xml does not declare"
                                % (path.relative_to(SRC), used, pkg))
    assert not problems, "\n".join(problems)


def test_the_checker_finds_a_cycle_and_resolves_relative_imports(tmp_path):
    """The checks above can fail: a made-up cycle is found, and relative imports count as imports."""
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b"}, "b": set()}) is None
    source = tmp_path / "config.py"
    source.write_text("import os\nfrom .pomdp import check\nfrom . import policy\n\n"
                      "def late():\n    from uav4pe_navigation.executor import ActionExecutor\n")
    found = imported_modules("uav4pe_mission_planner.config", source, False)
    assert {"uav4pe_mission_planner.pomdp", "uav4pe_mission_planner.policy",
            "uav4pe_navigation.executor.ActionExecutor"} <= found
    assert not any(name.startswith("os") for name in found)
