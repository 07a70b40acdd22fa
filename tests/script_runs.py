"""A script of scripts/ run as a user runs it, in a fresh Python (tests/project/test_scripts.py,
tests/renders/test_instances.py)."""

import os
import subprocess
import sys

from suite_files import ROOT


def run(*args, timeout=300):
    return subprocess.run([sys.executable, os.path.join(ROOT, "scripts", args[0]), *args[1:]],
                          capture_output=True, text=True, timeout=timeout, cwd=ROOT)
