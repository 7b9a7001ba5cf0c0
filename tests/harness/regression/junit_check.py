#!/usr/bin/env python3
"""Reads a JUnit XML file as CI servers do (xml.etree) and checks its structure: a <testsuite> (or a
<testsuites> of them) whose tests/failures counts match its <testcase> elements, each with a classname
and a name. Prints "tests=N failures=F" and every failed case as "FAILED classname :: name"; exit 1 when
the file is not such a document."""
import sys
import xml.etree.ElementTree as ET


def check_suite(suite):
    cases = suite.findall("testcase")
    failures = [c for c in cases if c.find("failure") is not None or c.find("error") is not None]
    if int(suite.get("tests", "-1")) != len(cases):
        raise ValueError(f"suite {suite.get('name')}: tests={suite.get('tests')} but {len(cases)} testcases")
    if int(suite.get("failures", "-1")) != len(failures):
        raise ValueError(f"suite {suite.get('name')}: failures={suite.get('failures')} but {len(failures)} failed")
    for c in cases:
        if not c.get("classname") or not c.get("name"):
            raise ValueError("a testcase without classname or name")
    return cases, failures


def main():
    root = ET.parse(sys.argv[1]).getroot()
    suites = [root] if root.tag == "testsuite" else root.findall("testsuite") if root.tag == "testsuites" else None
    if suites is None:
        raise ValueError(f"root element is <{root.tag}>, not <testsuite> or <testsuites>")
    tests = failed = 0
    for suite in suites:
        cases, failures = check_suite(suite)
        tests += len(cases)
        failed += len(failures)
        for c in failures:
            print(f"FAILED {c.get('classname')} :: {c.get('name')}")
    print(f"tests={tests} failures={failed}")


if __name__ == "__main__":
    try:
        main()
    except (ValueError, ET.ParseError, OSError) as e:
        print(f"invalid JUnit: {e}", file=sys.stderr)
        sys.exit(1)
