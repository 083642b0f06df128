"""The property tests take their number of examples from a Hypothesis profile chosen by HYPOTHESIS_PROFILE (root
conftest.py): ``quick`` for the test command, ``deep`` with at least 5000 examples per property."""
import os
import pathlib
import re
import subprocess
import sys

from hypothesis import settings

ROOT = pathlib.Path(__file__).resolve().parents[1]


def test_profiles_are_registered_and_selected_by_the_environment():
    assert settings.get_profile("deep").max_examples >= 5000
    quick = settings.get_profile("quick")
    assert quick.max_examples < settings.get_profile("deep").max_examples and quick.derandomize
    chosen = os.environ.get("HYPOTHESIS_PROFILE", "quick")
    assert settings.default.max_examples == settings.get_profile(chosen).max_examples


def test_no_property_test_pins_its_number_of_examples():
    pinned = []
    for path in list((ROOT / "src").rglob("test_*.py")) + list((ROOT / "tests").rglob("test_*.py")):
        text = path.read_text(encoding="utf-8")
        if "hypothesis" in text and re.search(r"max_examples\s*=", text) and path.name != pathlib.Path(__file__).name:
            pinned.append(str(path.relative_to(ROOT)))
    assert pinned == []


def test_the_environment_variable_selects_the_profile():
    code = "import conftest; from hypothesis import settings; print(settings.default.max_examples)"
    for profile, low in (("deep", 5000), ("quick", 1)):
        result = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=60,
                                env=dict(os.environ, HYPOTHESIS_PROFILE=profile))
        assert result.returncode == 0 and int(result.stdout) >= low, result.stderr
    wrong = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=60,
                           env=dict(os.environ, HYPOTHESIS_PROFILE="thorough"))
    assert wrong.returncode != 0 and "HYPOTHESIS_PROFILE=thorough is not a profile" in wrong.stderr
