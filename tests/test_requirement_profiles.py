"""The dependency profiles (requirements/*.txt): fully pinned, nested, and NumPy left to Debian.

Each lock file is compiled from its .in file (requirements/compile.sh); the tests check what a compile guarantees and
a hand edit could break: every line pins one version, the direct requirements are pinned as the .in file says, each
profile holds the smaller one unchanged, every requirement of every pinned package (read from the metadata of the
installed distribution, when the installed version is the pinned one) is itself pinned at a version that satisfies
it, the Debian-provided distributions are pinned at Debian's versions, and the runtime profile holds none of the
experiments', benchmarks' or tests' packages.
"""
import importlib.metadata
import pathlib
import re

import pytest
from packaging.requirements import Requirement
from packaging.utils import canonicalize_name

REQUIREMENTS = pathlib.Path(__file__).resolve().parents[1] / "requirements"
PROFILES = ("runtime", "experiments", "development")
PIN = re.compile(r"^([A-Za-z0-9][A-Za-z0-9._-]*)==([A-Za-z0-9.+!-]+)$")
NOT_ON_A_COMPANION = {"pandas", "matplotlib", "optuna", "distributed", "dask", "tqdm", "pytest", "pytest-xdist", "nbclient",
                      "hypothesis", "pomdp-py", "scipy", "catkin-lint", "mavsdk", "mavproxy"}


def pins(path):
    """{canonical name: version} of a pip-compile output; AssertionError on any line that is not a pin."""
    found = {}
    for number, raw in enumerate(path.read_text().splitlines(), 1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        match = PIN.match(line)
        assert match, "%s line %d: %r is not NAME==VERSION" % (path.name, number, raw)
        found[canonicalize_name(match.group(1))] = match.group(2)
    return found


def direct(profile):
    """The requirements the profile's .in file names itself or through -r, as {name: Requirement}."""
    out = {}
    for raw in (REQUIREMENTS / ("%s.in" % profile)).read_text().splitlines():
        line = raw.split("#", 1)[0].strip()
        if line.startswith("-r "):
            out.update(direct(line[3:].strip()[:-3]))
        elif line and not line.startswith("-"):
            requirement = Requirement(line)
            out[canonicalize_name(requirement.name)] = requirement
    return out


@pytest.mark.parametrize("profile", PROFILES)
def test_the_lock_pins_every_direct_requirement_as_its_in_file_says(profile):
    locked = pins(REQUIREMENTS / ("%s.txt" % profile))
    for name, requirement in direct(profile).items():
        assert name in locked, "%s.txt does not pin %s (rerun requirements/compile.sh)" % (profile, name)
        assert requirement.specifier.contains(locked[name], prereleases=True), (profile, name, locked[name])


def test_each_profile_holds_the_smaller_one_unchanged():
    locks = [pins(REQUIREMENTS / ("%s.txt" % p)) for p in PROFILES]
    for smaller, larger, names in zip(locks, locks[1:], zip(PROFILES, PROFILES[1:])):
        changed = {n: (v, larger.get(n)) for n, v in smaller.items() if larger.get(n) != v}
        assert not changed, "%s.txt and %s.txt disagree: %s" % (names + (changed,))


@pytest.mark.parametrize("profile", PROFILES)
def test_every_requirement_of_every_pinned_package_is_pinned_too(profile):
    locked = pins(REQUIREMENTS / ("%s.txt" % profile))
    problems, checked = [], 0
    for name, version in sorted(locked.items()):
        try:
            distribution = importlib.metadata.distribution(name)
        except importlib.metadata.PackageNotFoundError:
            continue
        if distribution.version != version:
            continue                                # another version installed here: its metadata says nothing
        checked += 1
        for text in distribution.requires or []:
            requirement = Requirement(text)
            if requirement.marker is not None and not requirement.marker.evaluate({"extra": ""}):
                continue
            other = canonicalize_name(requirement.name)
            if other not in locked:
                problems.append("%s %s needs %s, which %s.txt does not pin" % (name, version, text, profile))
            elif not requirement.specifier.contains(locked[other], prereleases=True):
                problems.append("%s %s needs %s, %s.txt pins %s" % (name, version, text, profile, locked[other]))
    assert not problems, "\n".join(problems)
    assert checked >= len(locked) // 2, "too few of %s.txt's packages are installed to check it" % profile


def test_debian_provided_packages_are_pinned_at_debians_versions():
    debian = pins(REQUIREMENTS / "debian.txt")
    for profile in PROFILES:
        locked = pins(REQUIREMENTS / ("%s.txt" % profile))
        for name, version in debian.items():
            assert locked.get(name, version) == version, (profile, name, locked[name], version)
    assert debian["numpy"] == "1.24.2"  # Debian 12's python3-numpy, which rospy, tf2 and the messages are built for
    for profile in PROFILES:
        assert pins(REQUIREMENTS / ("%s.txt" % profile))["numpy"] == "1.24.2"


def test_the_runtime_profile_is_the_nodes_only():
    locked = pins(REQUIREMENTS / "runtime.txt")
    assert not NOT_ON_A_COMPANION & set(locked), NOT_ON_A_COMPANION & set(locked)
    assert {"numba", "opencv-python-headless", "pymavlink"} <= set(locked)


def test_numpy_in_this_environment_is_debians():
    import numpy

    assert numpy.__version__ == "1.24.2" and numpy.__file__.startswith("/usr/lib/python3/dist-packages/"), (
        "NumPy %s from %s shadows Debian's: run ./setup.sh" % (numpy.__version__, numpy.__file__))


def test_the_pin_reader_rejects_a_floating_requirement(tmp_path):
    lock = tmp_path / "x.txt"
    lock.write_text("numpy==1.24.2\n    # via numba\nscipy>=1.10\n")
    with pytest.raises(AssertionError, match="line 3: 'scipy>=1.10' is not NAME==VERSION"):
        pins(lock)
