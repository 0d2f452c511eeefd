from setuptools import setup
from catkin_pkg.python_setup import generate_distutils_setup

setup(**generate_distutils_setup(packages=["rovi_vision", "rovi_vision.depth", "rovi_vision.rgb"], package_dir={"": "src"}))
