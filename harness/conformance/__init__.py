"""Conformance and portability checks of FMUs: what `abs-cosim validate` runs and CI asserts.

* ``c_host``    - a C importer with no Python in its process, compared with FMPy;
* ``crosscheck``- FMI Cross-Check folders, validated with FMPy's cross-check rules;
* ``checks``    - every check on a list of FMUs, a pass/fail table.

The experiment each check runs (default experiment, example input ramps) is ``abs_cosim.build.exercise``:
the FMU build uses it too (the FMU pages), so it sits below both.
"""
