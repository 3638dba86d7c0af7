#!/usr/bin/python3
"""Counts the test cases in catkin's JUnit XML results and prints "N passed, N failed".

Every <testcase> of the gtest/rosunit/rostest files counts once. rostest also writes a wrapper case
per launch file ("did the test node run and report"): it is counted only when it failed (a test node
that crashed or never started), since its passing twin is the set of gtest cases it ran.
A case with a <skipped> element (or gtest's status="notrun") is neither passed nor failed: it is
listed with its reason and counted on its own line, "N skipped", before the last line.
Exit code: 0 when at least one test ran and none failed, 1 otherwise.
"""
import sys
import xml.etree.ElementTree as ET
from pathlib import Path


def count(results_dir):
    passed, failed, failures, skipped = 0, 0, [], []
    for path in sorted(Path(results_dir).rglob('*.xml')):
        try:
            root = ET.parse(path).getroot()
        except ET.ParseError as err:
            failed += 1
            failures.append(f'{path.name}: unreadable result file ({err})')
            continue
        for case in root.iter('testcase'):
            bad = case.find('failure') is not None or case.find('error') is not None
            wrapper = case.get('classname') == 'rostest.runner.RosTest'
            if wrapper and not bad:
                continue
            if bad:
                failed += 1
                failures.append(f"{path.name}: {case.get('classname')}.{case.get('name')}")
            elif case.get('status') == 'notrun' or case.find('skipped') is not None:
                reason = case.find('skipped').get('message', '') if case.find('skipped') is not None else ''
                skipped.append(f"{path.name}: {case.get('classname')}.{case.get('name')}" +
                               (f' ({reason})' if reason else ''))
            else:
                passed += 1
    return passed, failed, failures, skipped


def main():
    if len(sys.argv) != 2:
        print('usage: summarize_results.py <test_results_dir>', file=sys.stderr)
        return 2
    passed, failed, failures, skipped = count(sys.argv[1])
    for line in skipped:
        print(f'SKIPPED: {line}')
    for line in failures:
        print(f'FAILED: {line}')
    if skipped:
        print(f'{len(skipped)} skipped')
    print(f'{passed} passed, {failed} failed')
    return 0 if passed > 0 and failed == 0 else 1


if __name__ == '__main__':
    sys.exit(main())
