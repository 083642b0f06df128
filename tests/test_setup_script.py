"""setup.sh must stop, naming the package, when apt-packages.txt lists a package that is malformed or unknown."""
import os
import shutil
import subprocess

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _run_setup_with(tmp_path, package_list):
    shutil.copy(os.path.join(ROOT, "setup.sh"), tmp_path / "setup.sh")
    (tmp_path / "apt-packages.txt").write_text(package_list)
    return subprocess.run(["bash", str(tmp_path / "setup.sh")], capture_output=True, text=True, timeout=300,
                          stdin=subprocess.DEVNULL)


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
