"""Python packaging of uav4pe_hardware for catkin (used by catkin_python_setup, not for pip)."""
from setuptools import setup

from catkin_pkg.python_setup import generate_distutils_setup

setup(**generate_distutils_setup(packages=['uav4pe_hardware', 'uav4pe_hardware.px4_emulator'],
                                 package_dir={'': 'src'}))
