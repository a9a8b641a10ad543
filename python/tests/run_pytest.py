"""ctest entry point: runs pytest on the given test file(s). pytest exits 5 when it collected no tests;
that is a failure here (a test file that silently collects nothing must not pass)."""

import sys

import pytest

rc = pytest.main(["-q", "-p", "no:cacheprovider", *sys.argv[1:]])
if rc == pytest.ExitCode.NO_TESTS_COLLECTED:
    print("run_pytest: no tests collected (pytest exit 5) -- counted as a failure", file=sys.stderr)
    rc = 1
sys.exit(int(rc))
