#!/usr/bin/env python3
"""Reads ctest's JUnit file and prints the failed tests, as a '|'-joined list of regular
expressions, when every failure shows LeakSanitizer's tracer crash at exit and no sanitizer
report; otherwise prints nothing and exits 1. Used by scripts/asan.sh to run those once more.
A real failure that also met the crash fails again on the rerun, so nothing is hidden.
With --passed, only tests whose GoogleTest output says every test passed before the crash."""
import re
import sys
import xml.etree.ElementTree as ET

TRACER = "Tracer caught signal"
FATAL = "LeakSanitizer has encountered a fatal error"
REPORTS = ("ERROR: AddressSanitizer", "ERROR: LeakSanitizer: detected", "runtime error:")


def main(path, passed_only=False):
    failed, retry = 0, []
    for case in ET.parse(path).getroot().iter("testcase"):
        if case.get("status") != "fail" and case.find("failure") is None:
            continue
        failed += 1
        out = "".join(e.text or "" for e in case.iter("system-out"))
        if TRACER in out and FATAL in out and not any(r in out for r in REPORTS):
            # --passed: only a GoogleTest program whose every test passed before the crash
            # (its own checks done; what is lost is the leak check of that one process).
            if not passed_only or ("[  PASSED  ]" in out and "[  FAILED  ]" not in out):
                retry.append(re.escape(case.get("name")))
    if failed == 0 or len(retry) != failed:
        return 1
    print("|".join(retry))
    return 0


if __name__ == "__main__":
    args = [a for a in sys.argv[1:] if a != "--passed"]
    sys.exit(main(args[0], passed_only="--passed" in sys.argv[1:]))
