"""setup.sh must stop, naming what is wrong, when apt-packages.txt lists a package that is malformed or unknown, names
an unknown profile section, or when it is given an unknown profile."""
import os
import shutil
import subprocess

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _run_setup_with(tmp_path, package_list, *args):
    shutil.copy(os.path.join(ROOT, "setup.sh"), tmp_path / "setup.sh")
    shutil.copytree(os.path.join(ROOT, "requirements"), tmp_path / "requirements")
    (tmp_path / "apt-packages.txt").write_text(package_list)
    return subprocess.run(["bash", str(tmp_path / "setup.sh")] + list(args), capture_output=True, text=True,
                          timeout=300, stdin=subprocess.DEVNULL)


def test_malformed_package_name_is_named_with_its_line(tmp_path):
    result = _run_setup_with(tmp_path, "# comment\ncatkin\nBad_Name!\n")
    assert result.returncode != 0
    assert "apt-packages.txt line 3" in result.stderr and "Bad_Name!" in result.stderr


@pytest.mark.skipif(os.geteuid() != 0 and shutil.which("sudo") is None, reason="needs root or sudo for apt-get")
def test_unknown_package_is_named_with_its_line(tmp_path):
    result = _run_setup_with(tmp_path, "catkin\n\nno-such-package-uav4pe\n")
    assert result.returncode != 0
    assert "line 3" in result.stderr and "no-such-package-uav4pe" in result.stderr
    assert not (tmp_path / ".venv").exists(), "setup must stop before making the venv"


def test_unknown_profile_is_refused_before_anything_is_done(tmp_path):
    result = _run_setup_with(tmp_path, "catkin\n", "companion")
    assert result.returncode != 0
    assert "unknown profile 'companion' (runtime, experiments or development)" in result.stderr
    assert not (tmp_path / ".venv").exists()


def test_unknown_profile_section_in_the_package_list_is_named_with_its_line(tmp_path):
    result = _run_setup_with(tmp_path, "[runtime]\ncatkin\n[nightly]\nrviz\n", "runtime")
    assert result.returncode != 0
    assert "apt-packages.txt line 3: unknown profile 'nightly'" in result.stderr
    assert not (tmp_path / ".venv").exists()


def test_a_profile_installs_only_its_own_and_smaller_sections(tmp_path):
    # development needs the unknown package of its section and stops there; runtime does not need it, finds its
    # own packages installed and goes on (to stop at the profile lock this copy lacks, before making a venv).
    listing = "[runtime]\ncatkin\n[development]\nno-such-package-uav4pe\n"
    if os.geteuid() == 0 or shutil.which("sudo"):
        (tmp_path / "dev").mkdir()
        development = _run_setup_with(tmp_path / "dev", listing)
        assert development.returncode != 0
        assert "line 4" in development.stderr and "no-such-package-uav4pe" in development.stderr
    (tmp_path / "rt").mkdir()
    shutil.copy(os.path.join(ROOT, "setup.sh"), tmp_path / "rt" / "setup.sh")
    (tmp_path / "rt" / "apt-packages.txt").write_text(listing)
    runtime = subprocess.run(["bash", str(tmp_path / "rt" / "setup.sh"), "runtime"], capture_output=True, text=True,
                             timeout=300, stdin=subprocess.DEVNULL)
    assert "apt: all 1 packages of the profile already installed" in runtime.stdout
    assert runtime.returncode != 0 and "requirements/runtime.txt or requirements/debian.txt is missing" in \
        runtime.stderr
    assert not (tmp_path / "rt" / ".venv").exists()
