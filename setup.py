"""Build hook for the one compiled module; all metadata lives in pyproject.toml.

``skills.planning._astar`` (pure C99, no numpy C-API) runs the planner's grid searches. It is a
required part of the package: the planner has no other backend (``skills/planning/search.py``).
"""
from setuptools import Extension, setup

setup(ext_modules=[Extension("skills.planning._astar", ["skills/planning/_astar.c"])])
