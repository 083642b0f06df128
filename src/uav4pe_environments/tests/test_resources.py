"""The resource lookup: shipped data found in the catkin share folders (devel through ROS_PACKAGE_PATH, an install
space through CMAKE_PREFIX_PATH alone), one-line errors naming package, file and places, and no module that
finds data by climbing from its own source file."""
import pathlib
import re
import xml.etree.ElementTree as ET

import pytest

from uav4pe_environments import resources
from uav4pe_environments.resources import ResourceError

PACKAGES = ("uav4pe_msgs", "uav4pe_environments", "uav4pe_mission_planner", "uav4pe_vision", "uav4pe_hardware",
            "uav4pe_navigation", "uav4pe_experiments")


def _make_package(root: pathlib.Path, name: str, files=()) -> pathlib.Path:
    folder = root / name
    folder.mkdir(parents=True)
    (folder / "package.xml").write_text('<?xml version="1.0"?>\n<package format="3"><name>%s</name>'
                                        '<version>0.0.0</version><description>test</description>'
                                        '<maintainer email="a@b.c">t</maintainer><license>BSD</license>'
                                        '</package>\n' % name)
    for rel in files:
        (folder / rel).parent.mkdir(parents=True, exist_ok=True)
        (folder / rel).write_text("data of %s\n" % rel)
    return folder


@pytest.mark.parametrize("package", PACKAGES)
def test_every_workspace_package_is_found_in_the_devel_environment(package):
    share = resources.share_dir(package)
    assert ET.parse(share / "package.xml").getroot().findtext("name") == package
    import rospkg
    assert share == pathlib.Path(rospkg.RosPack().get_path(package))    # where roslaunch's $(find) looks


def test_shipped_files_are_found_in_the_share_folder():
    share = resources.share_dir("uav4pe_environments")
    assert resources.find("uav4pe_environments", "maps", "map-16A.map") == share / "maps" / "map-16A.map"
    assert resources.find("uav4pe_hardware", "config/px4_params.yaml").is_file()
    assert resources.find("uav4pe_mission_planner", "config").is_dir()


def test_the_source_space_is_known_in_devel_only(tmp_path, monkeypatch):
    share = resources.share_dir("uav4pe_navigation")
    assert resources.source_space("uav4pe_navigation") == share.parent
    prefix = tmp_path / "install"
    _make_package(prefix / "share", "uav4pe_fake_installed")
    (prefix / ".catkin").write_text("")                  # an install space's marker is empty
    monkeypatch.delenv("ROS_PACKAGE_PATH", raising=False)
    monkeypatch.setenv("CMAKE_PREFIX_PATH", str(prefix))
    assert resources.source_space("uav4pe_fake_installed") is None


def test_a_missing_file_is_named_with_its_package_and_full_path():
    with pytest.raises(ResourceError) as err:
        resources.find("uav4pe_hardware", "config", "no_such_file.yaml")
    message = str(err.value)
    expected = resources.share_dir("uav4pe_hardware") / "config" / "no_such_file.yaml"
    assert "config/no_such_file.yaml" in message and "'uav4pe_hardware'" in message and str(expected) in message
    assert "\n" not in message
    assert isinstance(err.value, FileNotFoundError)


def test_a_missing_package_names_every_place_looked_in(tmp_path, monkeypatch):
    source = tmp_path / "src"
    _make_package(source, "uav4pe_other")
    monkeypatch.setenv("ROS_PACKAGE_PATH", str(source))
    monkeypatch.setenv("CMAKE_PREFIX_PATH", str(tmp_path / "install"))
    with pytest.raises(ResourceError) as err:
        resources.find("uav4pe_nowhere", "config", "x.yaml")
    message = str(err.value)
    assert "'uav4pe_nowhere'" in message and "config/x.yaml" in message
    assert "ROS_PACKAGE_PATH=%s" % source in message
    assert str(tmp_path / "install" / "share" / "uav4pe_nowhere") in message
    with pytest.raises(ResourceError, match="cannot find package 'uav4pe_nowhere'"):
        resources.share_dir("uav4pe_nowhere")


def test_without_any_environment_the_error_says_what_to_source(monkeypatch):
    monkeypatch.delenv("ROS_PACKAGE_PATH", raising=False)
    monkeypatch.delenv("CMAKE_PREFIX_PATH", raising=False)
    with pytest.raises(ResourceError, match="neither ROS_PACKAGE_PATH nor CMAKE_PREFIX_PATH is set"):
        resources.find("uav4pe_environments", "maps")


def test_an_install_space_is_found_through_cmake_prefix_path_alone(tmp_path, monkeypatch):
    prefix = tmp_path / "install"
    share = _make_package(prefix / "share", "uav4pe_fake", ["config/settings.yaml"])
    (tmp_path / "devel" / "share" / "uav4pe_fake").mkdir(parents=True)   # a devel prefix: cmake files only
    monkeypatch.delenv("ROS_PACKAGE_PATH", raising=False)
    monkeypatch.setenv("CMAKE_PREFIX_PATH", "%s:%s" % (tmp_path / "devel", prefix))
    assert resources.share_dir("uav4pe_fake") == share
    assert resources.find("uav4pe_fake", "config", "settings.yaml").read_text() == "data of config/settings.yaml\n"
    with pytest.raises(ResourceError, match=r"no .*uav4pe_fake/config/other\.yaml \(the package found through "
                                            r"CMAKE_PREFIX_PATH\)"):
        resources.find("uav4pe_fake", "config", "other.yaml")


def test_a_devel_space_is_found_through_its_catkin_marker_without_ros_package_path(monkeypatch):
    devel_share = resources.share_dir("uav4pe_environments")
    monkeypatch.delenv("ROS_PACKAGE_PATH", raising=False)
    assert resources.share_dir("uav4pe_environments") == devel_share
    assert resources.find("uav4pe_environments", "maps", "map-16B.map").is_file()


def test_ros_package_path_comes_first(tmp_path, monkeypatch):
    overlay = _make_package(tmp_path / "src", "uav4pe_fake", ["maps/a.map"])
    _make_package(tmp_path / "install" / "share", "uav4pe_fake", ["maps/a.map"])
    monkeypatch.setenv("ROS_PACKAGE_PATH", str(tmp_path / "src"))
    monkeypatch.setenv("CMAKE_PREFIX_PATH", str(tmp_path / "install"))
    assert resources.find("uav4pe_fake", "maps", "a.map") == overlay / "maps" / "a.map"


@pytest.mark.parametrize("relative", [("..", "uav4pe_hardware", "config"), ("/etc/passwd",), ()])
def test_paths_outside_the_package_are_refused(relative):
    with pytest.raises(ValueError):
        resources.find("uav4pe_environments", *relative)


CLIMBING = re.compile(r"\b(?:Path|dirname|abspath|realpath)\(\s*__file__")


def test_no_package_module_or_script_locates_files_from_its_own_source_file():
    """Shipped data comes through this module; a path climbed from __file__ breaks in an install space."""
    source_space = resources.source_space("uav4pe_environments")
    assert source_space is not None, "this test reads the source tree: run it from the devel space"
    files = [p for pkg in PACKAGES for p in sorted((source_space / pkg / "src").rglob("*.py"))]
    files += [p for pkg in PACKAGES if (source_space / pkg / "scripts").is_dir()
              for p in sorted((source_space / pkg / "scripts").iterdir()) if p.is_file()]
    assert len(files) > 50
    climbing = ["%s:%d" % (path.relative_to(source_space), number)
                for path in files for number, line in enumerate(path.read_text().splitlines(), 1)
                if CLIMBING.search(line)]
    assert not climbing, "paths climbed from __file__ (use uav4pe_environments.resources): " + ", ".join(climbing)
