"""Runs the add-on tests inside a Blender binary (Debian's 3.4 sees Debian's python3-pytest).

    blender -b --factory-startup --python-exit-code 1 --python tests/blender/run_in_blender.py -- [pytest args]

Without pytest arguments it runs this folder. The same tests run under the PyPI `bpy` module
with plain `python -m pytest tests/blender` (conftest.py serves both hosts).
"""
import os
import sys

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))


def main() -> int:
    args = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    if not any(os.path.exists(arg.split("::")[0]) for arg in args):  # no test path given: this folder
        args.append(HERE)
    return int(pytest.main(args))


if __name__ == "__main__":
    sys.exit(main())
