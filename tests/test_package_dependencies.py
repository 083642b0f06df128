"""Every package.xml declares exactly the third-party dependencies its package uses.

tests/test_layering.py checks the uav4pe_* dependencies; this test checks the rest, read from the source (nothing is
imported): the modules that the package's library modules and node scripts import, the ROS commands they start
(a list such as ``["roslaunch", ...]``) and the packages of the programs it runs (``["rosrun", "tf2_tools", ...]``),
the packages its launch files start or find, the packages its
CMakeLists.txt finds (inside ``if(CATKIN_ENABLE_TESTING)``: for its tests), and, for a message package, the packages
of the field types in its .msg and .srv files. Imports in tests/ and test/ must be declared too
(test_depend is enough). Then

* each used dependency is declared (a run-time use as depend or exec_depend);
* each declared dependency is used, so that one no longer needed is removed.

Optional imports are exempt from the first rule: an import inside ``try: ... except ImportError`` and a module
given to ``pytest.importorskip``. Python libraries are named by their rosdep keys (PYTHON_KEYS: Debian's
python3-* name where Debian has the library, whatever version the pip profiles pin); a ROS package by its name.
"""
import ast
import pathlib
import re
import sys
import xml.etree.ElementTree as ET

import pytest

SRC = pathlib.Path(__file__).resolve().parents[1] / "src"   # tests read the source tree itself

#: import name -> rosdep key of the Python libraries the workspace uses (a new library must be added here)
PYTHON_KEYS = {
    "catkin_pkg": "python3-catkin-pkg",
    "diagnostic_updater": "diagnostic_updater",   # a ROS package, though Debian ships no package.xml of it
    "cv2": "python3-opencv",            # >= 4.7: opencv-python-headless of requirements/runtime.txt
    "distributed": "python3-distributed",
    "hypothesis": "python3-hypothesis",
    "matplotlib": "python3-matplotlib",
    "mavsdk": "python3-mavsdk-pip",
    "nbclient": "python3-nbclient",
    "nbformat": "python3-nbformat",
    "numba": "python3-numba",
    "numpy": "python3-numpy",
    "optuna": "python3-optuna",
    "pandas": "python3-pandas",
    "pomdp_py": "python3-pomdp-py-pip",
    "psutil": "python3-psutil",
    "pymavlink": "python3-pymavlink",
    "pytest": "python3-pytest",
    "rospkg": "python3-rospkg",
    "scipy": "python3-scipy",
    "tqdm": "python3-tqdm",
    "yaml": "python3-yaml",
}
#: ROS command-line tools the code starts, and the package that provides each
ROS_COMMANDS = {"roslaunch": "roslaunch", "roscore": "roslaunch", "rosrun": "rosbash", "rviz": "rviz",
                "rosbag": "rosbag", "rostest": "rostest", "rosnode": "rosnode", "rostopic": "rostopic"}
BUILD_TOOLS = {"catkin", "message_generation", "message_runtime"}
RUN_TAGS = ("depend", "exec_depend", "run_depend", "build_export_depend")
TAGS = RUN_TAGS + ("build_depend", "test_depend")


def packages():
    return sorted(p.parent.name for p in SRC.glob("uav4pe_*/package.xml"))


def declared(pkg):
    """{key: set of tags it is declared under}, uav4pe packages and build tools left out."""
    root = ET.parse(SRC / pkg / "package.xml").getroot()
    out = {}
    for tag in TAGS:
        for element in root.findall(tag):
            key = element.text.strip()
            if not key.startswith("uav4pe_") and key not in BUILD_TOOLS:
                out.setdefault(key, set()).add(tag)
    return out


def is_ros_package(name):
    """A catkin package installed here (Debian's are in /usr/share/<name>/package.xml) or in the workspace."""
    import rospkg

    try:
        rospkg.RosPack().get_path(name)
        return True
    except rospkg.ResourceNotFound:
        return False


class Uses:
    """What a set of Python files uses: {top-level module: optional?} and the ROS commands they start."""

    def __init__(self):
        self.modules = {}
        self.commands = set()
        self.packages = set()   # ROS packages whose programs are run (rosrun / roslaunch PACKAGE)

    def add_module(self, name, optional):
        self.modules[name] = self.modules.get(name, True) and optional


def _catches_import_error(handler):
    names = []
    if handler.type is None:
        return True
    for node in ast.walk(handler.type):
        if isinstance(node, ast.Name):
            names.append(node.id)
    return any(n in ("ImportError", "ModuleNotFoundError", "Exception") for n in names)


def scan(paths):
    uses = Uses()
    for path in paths:
        tree = ast.parse(path.read_text(errors="replace"), filename=str(path))
        optional_nodes = set()
        skipped = {str(node.args[0].value).split(".")[0] for node in ast.walk(tree)
                   if isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute)
                   and node.func.attr == "importorskip" and node.args and isinstance(node.args[0], ast.Constant)}
        for name in skipped:   # a module the file importorskips is optional everywhere in that file
            uses.add_module(name, True)
        for node in ast.walk(tree):
            if isinstance(node, ast.Try) and any(_catches_import_error(h) for h in node.handlers):
                for statement in node.body + node.orelse:   # the else: runs only when the try's imports worked
                    optional_nodes.update(id(n) for n in ast.walk(statement))
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                for alias in node.names:
                    name = alias.name.split(".")[0]
                    uses.add_module(name, id(node) in optional_nodes or name in skipped)
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                name = node.module.split(".")[0]
                uses.add_module(name, id(node) in optional_nodes or name in skipped)
            elif (isinstance(node, (ast.List, ast.Tuple)) and node.elts and isinstance(node.elts[0], ast.Constant)
                  and node.elts[0].value in ROS_COMMANDS):
                uses.commands.add(node.elts[0].value)
                if node.elts[0].value in ("rosrun", "roslaunch") and len(node.elts) > 1 and \
                        isinstance(node.elts[1], ast.Constant) and isinstance(node.elts[1].value, str) and \
                        not node.elts[1].value.startswith("-"):
                    uses.packages.add(node.elts[1].value)   # rosrun PACKAGE ..., roslaunch PACKAGE FILE
    return uses


def is_python_script(path):
    return path.is_file() and path.read_text(errors="replace").startswith("#!/usr/bin/env python")


def run_files(pkg):
    """The package's library modules and node scripts (setup.py is catkin's build step, not the package's)."""
    files = sorted((SRC / pkg / "src").rglob("*.py"))
    scripts = SRC / pkg / "scripts"
    return files + (sorted(p for p in scripts.iterdir() if is_python_script(p)) if scripts.is_dir() else [])


def files_of_tests(pkg):
    files = []
    for folder in ("tests", "test"):
        base = SRC / pkg / folder
        if base.is_dir():
            files += sorted(base.rglob("*.py")) + sorted(p for p in base.iterdir() if p.suffix == ""
                                                         and is_python_script(p))
    return files


LAUNCH_PKG = re.compile(r'\bpkg="([^"]+)"|\$\(find ([a-zA-Z0-9_]+)\)')
MSG_TYPE = re.compile(r"^\s*([a-zA-Z][a-zA-Z0-9_]*)/[A-Z][A-Za-z0-9_]*(?:\[\d*\])?\s+\w+", re.M)


def launch_packages(pkg, folder):
    found = set()
    base = SRC / pkg / folder
    for path in sorted(base.rglob("*.launch")) + sorted(base.rglob("*.test")) if base.is_dir() else []:
        for match in LAUNCH_PKG.finditer(path.read_text()):
            found.add(match.group(1) or match.group(2))
    return found


CMAKE_FIND = re.compile(r"find_package\(\s*(\w+)([^)]*)\)")
CMAKE_TESTING = re.compile(r"if\s*\(\s*CATKIN_ENABLE_TESTING\s*\)(.*?)endif\s*\(", re.S)


def cmake_packages(pkg):
    """(build, test): the packages CMakeLists.txt finds, outside and inside its if(CATKIN_ENABLE_TESTING) block."""
    text = re.sub(r"#.*", "", (SRC / pkg / "CMakeLists.txt").read_text())
    testing = " ".join(CMAKE_TESTING.findall(text))

    def found(part):
        names = set()
        for name, rest in CMAKE_FIND.findall(part):
            names.add(name)
            if "COMPONENTS" in rest:
                names.update(rest.split("COMPONENTS", 1)[1].split())
        return names - {"REQUIRED"}

    return found(CMAKE_TESTING.sub("", text)), found(testing)


def message_packages(pkg):
    found = set()
    for path in sorted((SRC / pkg).glob("msg/*.msg")) + sorted((SRC / pkg).glob("srv/*.srv")):
        text = path.read_text()
        found.update(MSG_TYPE.findall(text))
        if re.search(r"^\s*Header\s", text, re.M):
            found.add("std_msgs")
    return found


def keys_of(uses, local_modules):
    """{rosdep key: optional?} of the modules and commands in `uses`; unknown libraries raise with a hint."""
    keys = {}
    for module, optional in sorted(uses.modules.items()):
        if module in sys.stdlib_module_names or module.startswith("uav4pe_") or module in local_modules:
            continue
        if module in PYTHON_KEYS:
            key = PYTHON_KEYS[module]
        elif is_ros_package(module):
            key = module
        else:
            raise AssertionError("import %s is neither a ROS package nor in PYTHON_KEYS of %s: add its rosdep key"
                                 % (module, __file__))
        keys[key] = keys.get(key, True) and optional
    for command in uses.commands:
        keys[ROS_COMMANDS[command]] = False
    for package in uses.packages:
        if not package.startswith("uav4pe_"):
            keys[package] = False
    return keys


def used(pkg):
    """(run-time keys, test-only keys), each {key: optional?}."""
    local = {p.stem for p in files_of_tests(pkg)} | {"conftest"}   # the tests' helpers and the workspace's fixtures
    build, testing = cmake_packages(pkg)
    run = keys_of(scan(run_files(pkg)), local)
    for name in launch_packages(pkg, "launch") | message_packages(pkg) | build:
        if not name.startswith("uav4pe_") and name not in BUILD_TOOLS:
            run[name] = False
    test = keys_of(scan(files_of_tests(pkg)), local)
    for name in launch_packages(pkg, "test") | testing:
        if not name.startswith("uav4pe_"):
            test[name] = False
    return run, {k: v for k, v in test.items() if k not in run or run[k]}


@pytest.mark.parametrize("pkg", packages())
def test_package_xml_declares_every_third_party_dependency_it_uses(pkg):
    manifest = declared(pkg)
    run, test = used(pkg)
    problems = ["%s/package.xml: add <exec_depend>%s</exec_depend> (used at run time)" % (pkg, key)
                for key, optional in sorted(run.items())
                if not optional and not manifest.get(key, set()) & set(RUN_TAGS)]
    problems += ["%s/package.xml: add <test_depend>%s</test_depend> (used by its tests)" % (pkg, key)
                 for key, optional in sorted(test.items()) if not optional and key not in manifest]
    assert not problems, "\n".join(problems)


@pytest.mark.parametrize("pkg", packages())
def test_package_xml_declares_nothing_its_package_does_not_use(pkg):
    run, test = used(pkg)
    unused = sorted(key for key in declared(pkg) if key not in run and key not in test)
    assert not unused, "%s/package.xml declares %s, which nothing in %s uses: remove it" % (
        pkg, ", ".join(unused), pkg)


def test_the_scan_sees_imports_commands_and_optional_imports(tmp_path):
    """The checks above can fail: a made-up module is read the way the packages are."""
    module = tmp_path / "node.py"
    module.write_text("import os\nimport numpy as np\nfrom pymavlink import mavutil\n"
                      "try:\n    import pomdp_py\nexcept ImportError:\n    pomdp_py = None\n"
                      "def run():\n    import pytest\n    pytest.importorskip('optuna')\n"
                      "    return ['roslaunch', 'uav4pe_navigation', 'simulation.launch'], ['rosrun', 'tf2_tools', 'x']\n")
    uses = scan([module])
    assert uses.modules == {"os": False, "numpy": False, "pymavlink": False, "pomdp_py": True, "pytest": False,
                            "optuna": True}
    assert uses.commands == {"roslaunch", "rosrun"} and uses.packages == {"uav4pe_navigation", "tf2_tools"}
    keys = keys_of(uses, set())
    assert keys == {"python3-numpy": False, "python3-pymavlink": False, "python3-pomdp-py-pip": True,
                    "python3-pytest": False, "python3-optuna": True, "roslaunch": False, "rosbash": False,
                    "tf2_tools": False}
    module.write_text("import left_pad_library\n")
    with pytest.raises(AssertionError, match="left_pad_library is neither a ROS package nor in PYTHON_KEYS"):
        keys_of(scan([module]), set())
