"""Where the uav4pe packages' shipped data is: each package's catkin share folder, never a path from a source file.

Shipped data (mission configurations, maps, navigation presets, the hardware manifest and PX4 parameters, the rviz
view, the 2022 reference data) lives in the package's folder next to its ``package.xml``; ``catkin_make install``
copies it to ``<prefix>/share/<package>``. This module finds that folder the way ``roslaunch``'s ``$(find pkg)``
does, so the code, the launch files and the tests agree on one copy:

1. ``ROS_PACKAGE_PATH`` (through rospkg): catkin's setup script points it at the source space ``src/`` for a devel
   space and at ``<prefix>/share`` for an install space;
2. when no ROS environment is sourced, or the package is not on that path: every ``CMAKE_PREFIX_PATH`` entry's
   ``share/<package>`` (an install space), then the source spaces a devel space's ``.catkin`` marker names.

A folder counts as the package's only if it holds a ``package.xml``. ::

    share_dir("uav4pe_environments")              # Path of the package's share folder
    find("uav4pe_environments", "maps")           # an existing file or folder inside it
    find("uav4pe_hardware", "config/px4_params.yaml")

Every failure is a :class:`ResourceError` whose one-line message names the package, the file and where it looked.
"""
from __future__ import annotations

import functools
import os
import pathlib
from typing import List, Optional, Tuple, Union

PACKAGE_PATH_ENV = "ROS_PACKAGE_PATH"
PREFIX_PATH_ENV = "CMAKE_PREFIX_PATH"
_MANIFEST = "package.xml"


class ResourceError(FileNotFoundError):
    """A package or one of its shipped files cannot be found; the message says which and where it was looked for."""


def _env_paths(name: str) -> List[str]:
    return [p for p in os.environ.get(name, "").split(os.pathsep) if p]


@functools.lru_cache(maxsize=16)
def _rospack(ros_paths: Tuple[str, ...]):
    import rospkg      # a file-system lookup library (no ROS master, no rospy)
    return rospkg.RosPack(ros_paths=list(ros_paths))


def _ros_paths() -> Tuple[str, ...]:
    """The folders rospkg crawls, as for roslaunch: ROS_PACKAGE_PATH (and ROS_ROOT, and on Debian /usr/share)."""
    import rospkg
    return tuple(rospkg.get_ros_paths())


def _source_spaces(prefix: pathlib.Path) -> List[pathlib.Path]:
    """The source spaces a devel space's ``.catkin`` marker lists (an install space's marker is empty)."""
    try:
        text = (prefix / ".catkin").read_text().strip()
    except OSError:
        return []
    return [pathlib.Path(p) for p in text.split(";") if p]


def _is_package(folder: pathlib.Path, package: str) -> bool:
    return (folder / _MANIFEST).is_file() and folder.name == package


def _search(package: str) -> Tuple[Optional[pathlib.Path], str, List[str]]:
    """(share folder or None, how it was found, the places looked in)."""
    looked = []
    if _env_paths(PACKAGE_PATH_ENV):
        import rospkg
        ros_paths = _ros_paths()
        looked.append("%s=%s" % (PACKAGE_PATH_ENV, os.pathsep.join(ros_paths)))
        try:
            return pathlib.Path(_rospack(ros_paths).get_path(package)), PACKAGE_PATH_ENV, looked
        except rospkg.ResourceNotFound:
            pass
    prefixes = [pathlib.Path(p) for p in _env_paths(PREFIX_PATH_ENV)]
    for prefix in prefixes:
        candidate = prefix / "share" / package
        looked.append(str(candidate))
        if _is_package(candidate, package):
            return candidate, PREFIX_PATH_ENV, looked
    for prefix in prefixes:
        for source_space in _source_spaces(prefix):
            candidate = source_space / package
            looked.append(str(candidate))
            if _is_package(candidate, package):
                return candidate, "%s (%s/.catkin)" % (PREFIX_PATH_ENV, prefix), looked
    if not looked:
        looked.append("nowhere: neither %s nor %s is set (source the workspace's setup.bash)"
                      % (PACKAGE_PATH_ENV, PREFIX_PATH_ENV))
    return None, "", looked


def share_dir(package: str) -> pathlib.Path:
    """The package's share folder: ``src/<package>`` in a devel space, ``<prefix>/share/<package>`` installed."""
    found, _how, looked = _search(package)
    if found is None:
        raise ResourceError("cannot find package '%s'; looked in %s" % (package, "; ".join(looked)))
    return found


def find(package: str, *relative: Union[str, os.PathLike]) -> pathlib.Path:
    """The existing file or folder ``relative`` (one or more path parts) inside the package's share folder."""
    if not relative:
        raise ValueError("find(%r): name a file or folder inside the package" % package)
    rel = pathlib.Path(*relative)
    if rel.is_absolute() or ".." in rel.parts:
        raise ValueError("find(%r, %r): the path must stay inside the package" % (package, str(rel)))
    found, how, looked = _search(package)
    if found is None:
        raise ResourceError("cannot find %s of package '%s': no such package; looked in %s"
                            % (rel, package, "; ".join(looked)))
    path = found / rel
    if not path.exists():
        raise ResourceError("cannot find %s of package '%s': no %s (the package found through %s)"
                            % (rel, package, path, how))
    return path


def source_space(package: str) -> Optional[pathlib.Path]:
    """The catkin source space (``<workspace>/src``) the package is used from, or None for an install space.

    Known only from the devel spaces on ``CMAKE_PREFIX_PATH`` (their ``.catkin`` marker names their source spaces);
    an installed package has no source space."""
    share = share_dir(package)
    for prefix in _env_paths(PREFIX_PATH_ENV):
        for space in _source_spaces(pathlib.Path(prefix)):
            if share.parent == space:
                return space
    return None
