#!/usr/bin/python3
"""Counts the test cases of a results folder and prints "N passed, N failed, N skipped".

    summarize_results.py <results_dir> [--ctest <catkin build dir>] [--expect <file>]
    summarize_results.py --list-registered <catkin build dir>   the registered tests, a line each
                                                                 (run_tests_<line> runs one)

What counts:
- every <testcase> of every XML file under results_dir once: failed when it holds <failure> or
  <error>, skipped when it holds <skipped> (or gtest's status="notrun" / result="skipped"), passed
  otherwise. Skipped cases are listed with their reasons before the last line.
- rostest's wrapper case per <test> of a launch file (classname rostest.runner.RosTest, "did the
  test node run and report") only when it failed: its passing twin is the set of cases that node
  wrote into rosunit-<test-name>.xml beside it.
What fails, besides failed cases:
- a result file that cannot be parsed;
- a suite that ran zero cases (a gtest filter that matches nothing, a test node that reported
  nothing: rostest's wrapper passes then, but its rosunit file holds no case or is missing);
- an expected result that is missing. The expected results are derived from what is registered:
  with --ctest, every test catkin registered (the result file named in each add_test() of the
  build's CTestTestfile.cmake files: gtests, rostests, custom run_tests targets); with --expect,
  the lines of a file "<path relative to results_dir>[#<case name>]<TAB><label>", which the
  test runner writes from the scripts' own lists (fuzz targets, two-host cases, ...).
Exit code: 0 when at least one case passed and nothing failed, 1 otherwise, 2 on bad usage.
"""
import argparse
import os
import re
import shlex
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

ROSTEST_WRAPPER = 'rostest.runner.RosTest'
ROSTEST_PREFIX = 'test'  # rostest names its wrapper case "test<test-name>"
RUN_TESTS_SCRIPT = 'run_tests.py'  # catkin's runner; its first argument is the result file


class Summary:
    """Passed count, failure lines, skip lines."""

    def __init__(self):
        self.passed = 0
        self.failures = []
        self.skipped = []

    def fail(self, line):
        self.failures.append(line)


def _case_state(case):
    """'failed', 'skipped' or 'passed', and the reason of a skip."""
    if case.find('failure') is not None or case.find('error') is not None:
        return 'failed', ''
    skip = case.find('skipped')
    if skip is not None:
        return 'skipped', skip.get('message', '') or (skip.text or '').strip()
    if case.get('status') == 'notrun':
        return 'skipped', 'disabled (status notrun)'
    if case.get('result') == 'skipped':
        return 'skipped', 'skipped'
    return 'passed', ''


FAILURE_TEXT_CHARS = 200  # of a failure's message shown on its FAILED line [characters]


FAILURE_LOG_LINES = 5  # ERROR/FATAL lines of a failure's message (a node's log in it) shown below it [-]
# Colour codes of a quoted ROS log; gtest's XML keeps them without the ESC, which XML cannot hold.
_ANSI = re.compile(r'\x1b?\[[0-9;]*m')
# ROS log lines of level ERROR or FATAL, and roslaunch's report of a node that exited non-zero.
_LOG_PROBLEM = re.compile(r'\[ *(ERROR|FATAL)\]|process has died \[')


def _failure_text(case):
    """': <first line of the failure message>' (the file a build error names, say), or '', and below
    it, indented, the first ERROR and FATAL log lines and node deaths the message quotes (why a
    launch it ran failed: CI shows this output, not the test log)."""
    element = case.find('failure')
    if element is None:
        element = case.find('error')
    text = (element.get('message') or element.text or '').strip() if element is not None else ''
    lines = _ANSI.sub('', text).splitlines()
    first = lines[0] if lines else ''
    problems = [line.strip() for line in lines[1:] if _LOG_PROBLEM.search(line)][:FAILURE_LOG_LINES]
    return (f': {first[:FAILURE_TEXT_CHARS]}' if first else '') + ''.join(
        f'\n    | {line[:FAILURE_TEXT_CHARS]}' for line in problems)


def _parse(path):
    """The root element of an XML file, or the error text."""
    try:
        return ET.parse(path).getroot(), ''
    except (ET.ParseError, OSError) as err:
        return None, str(err)


def _count_file(path, results_dir, summary):
    root, error = _parse(path)
    rel = path.relative_to(results_dir)
    if root is None:
        summary.fail(f'{rel}: unreadable result file ({error})')
        return
    cases = list(root.iter('testcase'))
    wrappers = [c for c in cases if c.get('classname') == ROSTEST_WRAPPER]
    if not cases:
        summary.fail(f'{rel}: the suite ran zero cases')
        return
    for case in cases:
        state, reason = _case_state(case)
        label = f"{rel}: {case.get('classname')}.{case.get('name')}"
        if case in wrappers:
            if state == 'failed':
                summary.fail(label + ' (the rostest did not complete: its test node crashed, hung or never started)')
            else:
                _check_rostest_node(case, path, results_dir, summary)
            continue
        if state == 'failed':
            summary.fail(label + _failure_text(case))
        elif state == 'skipped':
            summary.skipped.append(label + (f' ({reason})' if reason else ''))
        else:
            summary.passed += 1


def _check_rostest_node(wrapper, path, results_dir, summary):
    """A passing rostest wrapper must have its test node's own results beside it, with cases."""
    name = wrapper.get('name', '')
    if name.startswith(ROSTEST_PREFIX):
        name = name[len(ROSTEST_PREFIX):]
    node_file = path.parent / f'rosunit-{name}.xml'
    rel = path.relative_to(results_dir)
    if not node_file.exists():
        summary.fail(f'{rel}: test node "{name}" wrote no results ({node_file.name} is missing)')
    # An empty node_file is reported where it is counted itself (_count_file: zero cases).


def expected_from_ctest(build_dir):
    """(result file, label) of every test catkin registered under build_dir."""
    expected = []
    for ctest in sorted(Path(build_dir).rglob('CTestTestfile.cmake')):
        for line in ctest.read_text(errors='replace').splitlines():
            line = line.strip()
            if not line.startswith('add_test(') or not line.endswith(')'):
                continue
            args = shlex.split(line[len('add_test('):-1])
            name = args[0] if args else '?'
            for i, arg in enumerate(args[:-1]):
                if os.path.basename(arg) == RUN_TESTS_SCRIPT:
                    label = re.sub(r'^_ctest_', '', name)
                    expected.append((Path(args[i + 1]), label))
                    break
    return expected


def expected_from_file(path, results_dir):
    """(result file, case name or None, label) from an --expect file."""
    expected = []
    for number, line in enumerate(Path(path).read_text().splitlines(), 1):
        if not line.strip() or line.startswith('#'):
            continue
        target, _, label = line.partition('\t')
        file_part, _, case = target.partition('#')
        expected.append((Path(results_dir) / file_part, case or None, label or target))
    return expected


def check_expected(results_dir, expected, summary):
    for result, case, label in expected:
        if not result.exists():
            summary.fail(f'{label}: no result ({result} is missing: its build or its script failed before it ran)')
            continue
        if case is None:
            continue
        root, _ = _parse(result)
        if root is not None and not any(c.get('name') == case for c in root.iter('testcase')):
            summary.fail(f'{label}: no result for case "{case}" in {result.relative_to(results_dir)}')


def summarize(results_dir, ctest_dir=None, expect_file=None):
    results_dir = Path(results_dir)
    summary = Summary()
    if not results_dir.is_dir():
        summary.fail(f'{results_dir}: no results folder')
        return summary
    for path in sorted(results_dir.rglob('*.xml')):
        _count_file(path, results_dir, summary)
    expected = []
    if ctest_dir is not None:
        registered = expected_from_ctest(ctest_dir)
        if not registered:
            summary.fail(f'{ctest_dir}: no registered test found (no add_test in any CTestTestfile.cmake)')
        expected += [(path, None, label) for path, label in registered]
    if expect_file is not None:
        expected += expected_from_file(expect_file, results_dir)
    check_expected(results_dir, expected, summary)
    return summary


def main(argv=None):
    if argv is None:
        argv = sys.argv[1:]
    if len(argv) == 2 and argv[0] == '--list-registered':
        for _, label in expected_from_ctest(argv[1]):
            print(label)
        return 0
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('results_dir')
    parser.add_argument('--ctest', help='catkin build folder: every registered test must have a result')
    parser.add_argument('--expect', help='file of further expected results')
    args = parser.parse_args(argv)
    summary = summarize(args.results_dir, args.ctest, args.expect)
    for line in summary.skipped:
        print(f'SKIPPED: {line}')
    for line in summary.failures:
        print(f'FAILED: {line}')
    passed, failed, skipped = summary.passed, len(summary.failures), len(summary.skipped)
    if passed == 0 and failed == 0:
        print('FAILED: no test case ran')
        failed = 1
    print(f'{passed} passed, {failed} failed, {skipped} skipped')
    return 0 if passed > 0 and failed == 0 else 1


if __name__ == '__main__':
    sys.exit(main())
