#!/usr/bin/python3
"""Tests of tools/summarize_results.py and tools/junit.py on small synthetic result folders.

  tools/test_summarize_results.py                          text output
  tools/test_summarize_results.py --gtest_output=xml:FILE  JUnit XML (rosunit.unitrun)
"""
import contextlib
import io
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import junit  # noqa: E402
import summarize_results  # noqa: E402

GTEST_PASS = '''<?xml version="1.0" encoding="UTF-8"?>
<testsuites tests="2" failures="0" name="AllTests"><testsuite name="S" tests="2">
<testcase name="a" status="run" result="completed" classname="S"/>
<testcase name="b" status="run" result="completed" classname="S"/>
</testsuite></testsuites>'''
GTEST_ONE_FAIL = '''<testsuites><testsuite name="S" tests="2">
<testcase name="a" status="run" classname="S"/>
<testcase name="b" status="run" classname="S"><failure message="x != y"/></testcase>
</testsuite></testsuites>'''
GTEST_ZERO = '<testsuites tests="0" failures="0" name="AllTests"></testsuites>'
GTEST_SKIP = '''<testsuites><testsuite name="S" tests="2">
<testcase name="a" status="run" classname="S"/>
<testcase name="b" status="run" result="skipped" classname="S"><skipped message="needs netns"/></testcase>
</testsuite></testsuites>'''
GTEST_DISABLED = '''<testsuites><testsuite name="S" tests="1">
<testcase name="DISABLED_c" status="notrun" classname="S"/></testsuite></testsuites>'''
ROSTEST_WRAPPER_OK = '''<testsuite tests="1"><testcase classname="rostest.runner.RosTest"
 name="testnode_a"/></testsuite>'''
ROSTEST_WRAPPER_FAILED = '''<testsuite tests="1"><testcase classname="rostest.runner.RosTest"
 name="testnode_a"><failure message="test [node_a] did not generate test results"/></testcase></testsuite>'''


class SummaryTest(unittest.TestCase):
    def setUp(self):
        self._tmp = tempfile.TemporaryDirectory()
        self.dir = Path(self._tmp.name)

    def tearDown(self):
        self._tmp.cleanup()

    def write(self, name, text):
        path = self.dir / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
        return path

    def run_main(self, *extra):
        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            rc = summarize_results.main([str(self.dir), *extra])
        return rc, out.getvalue().splitlines()

    def test_all_passed(self):
        self.write('pkg/gtest-a.xml', GTEST_PASS)
        rc, lines = self.run_main()
        self.assertEqual(rc, 0)
        self.assertEqual(lines[-1], '2 passed, 0 failed, 0 skipped')

    def test_failed_case_is_named(self):
        self.write('pkg/gtest-a.xml', GTEST_ONE_FAIL)
        rc, lines = self.run_main()
        self.assertEqual(rc, 1)
        self.assertEqual(lines[-1], '1 passed, 1 failed, 0 skipped')
        self.assertIn('FAILED: pkg/gtest-a.xml: S.b: x != y', lines)

    def test_failure_shows_the_error_lines_of_a_quoted_log(self):
        # gtest's XML drops the ESC of a colour code and keeps the rest.
        log = ('src/t.cpp:199&#10;Value of: summary.ok&#10;[0m[ INFO] [1.0]: started[0m&#10;'
               '[31m[FATAL] [2.0, 3.0]: scenario_runner: no odometry within 60 s[0m&#10;[ERROR] [4.0]: x&#10;'
               'process has finished cleanly&#10;process has died [pid 7, exit code -11, cmd a]&#10;done')
        self.write('pkg/gtest-a.xml', GTEST_ONE_FAIL.replace('x != y', log))
        rc, lines = self.run_main()
        self.assertEqual(rc, 1)
        at = lines.index('FAILED: pkg/gtest-a.xml: S.b: src/t.cpp:199')
        self.assertEqual(lines[at + 1:at + 3], ['    | [FATAL] [2.0, 3.0]: scenario_runner: no odometry within 60 s',
                                                '    | [ERROR] [4.0]: x'])
        self.assertEqual(lines[at + 3], '    | process has died [pid 7, exit code -11, cmd a]')
        self.assertEqual(lines[-1], '1 passed, 1 failed, 0 skipped')

    def test_zero_case_suite_fails(self):
        self.write('pkg/gtest-a.xml', GTEST_PASS)
        self.write('pkg/gtest-filtered.xml', GTEST_ZERO)
        rc, lines = self.run_main()
        self.assertEqual(rc, 1)
        self.assertEqual(lines[-1], '2 passed, 1 failed, 0 skipped')
        self.assertTrue(any('gtest-filtered.xml: the suite ran zero cases' in line for line in lines), lines)

    def test_skipped_cases_are_listed_and_counted(self):
        self.write('pkg/gtest-a.xml', GTEST_SKIP)
        self.write('pkg/gtest-b.xml', GTEST_DISABLED)
        rc, lines = self.run_main()
        self.assertEqual(rc, 0)
        self.assertEqual(lines[-1], '1 passed, 0 failed, 2 skipped')
        self.assertIn('SKIPPED: pkg/gtest-a.xml: S.b (needs netns)', lines)
        self.assertTrue(lines.index('SKIPPED: pkg/gtest-a.xml: S.b (needs netns)') < len(lines) - 1)

    def test_malformed_xml_fails(self):
        self.write('pkg/gtest-a.xml', GTEST_PASS)
        self.write('pkg/gtest-broken.xml', '<testsuites><testsuite name="S"><testcase')
        rc, lines = self.run_main()
        self.assertEqual(rc, 1)
        self.assertEqual(lines[-1], '2 passed, 1 failed, 0 skipped')
        self.assertTrue(any('gtest-broken.xml: unreadable result file' in line for line in lines), lines)

    def test_passing_rostest_counts_its_node_cases_not_the_wrapper(self):
        self.write('pkg/rostest-test_a.xml', ROSTEST_WRAPPER_OK)
        self.write('pkg/rosunit-node_a.xml', GTEST_PASS)
        rc, lines = self.run_main()
        self.assertEqual(rc, 0)
        self.assertEqual(lines[-1], '2 passed, 0 failed, 0 skipped')

    def test_crashed_rostest_fails(self):
        self.write('pkg/rostest-test_a.xml', ROSTEST_WRAPPER_FAILED)
        rc, lines = self.run_main()
        self.assertEqual(rc, 1)
        self.assertEqual(lines[-1], '0 passed, 1 failed, 0 skipped')
        self.assertTrue(any('did not complete' in line for line in lines), lines)

    def test_rostest_without_node_results_fails(self):
        self.write('pkg/rostest-test_a.xml', ROSTEST_WRAPPER_OK)
        self.write('pkg/gtest-b.xml', GTEST_PASS)
        rc, lines = self.run_main()
        self.assertEqual(rc, 1)
        self.assertTrue(any('test node "node_a" wrote no results' in line for line in lines), lines)

    def test_rostest_whose_node_ran_zero_cases_fails(self):
        self.write('pkg/rostest-test_a.xml', ROSTEST_WRAPPER_OK)
        self.write('pkg/rosunit-node_a.xml', GTEST_ZERO)
        rc, lines = self.run_main()
        self.assertEqual(rc, 1)
        self.assertEqual(lines[-1], '0 passed, 1 failed, 0 skipped')

    def test_missing_registered_result_fails(self):
        build = self.dir / 'build'
        build.mkdir()
        results = self.dir / 'results'
        ok = results / 'pkg' / 'gtest-test_a.xml'
        missing = results / 'pkg' / 'gtest-test_b.xml'
        (build / 'CTestTestfile.cmake').write_text(
            f'add_test(_ctest_pkg_gtest_test_a "/b/env.sh" "/usr/bin/python3" '
            f'"/usr/share/catkin/cmake/test/run_tests.py" "{ok}" "--return-code" "/x/test_a")\n'
            f'add_test(_ctest_pkg_gtest_test_b "/b/env.sh" "/usr/bin/python3" '
            f'"/usr/share/catkin/cmake/test/run_tests.py" "{missing}" "--return-code" "/x/test_b")\n')
        ok.parent.mkdir(parents=True)
        ok.write_text(GTEST_PASS)
        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            rc = summarize_results.main([str(results), '--ctest', str(build)])
        lines = out.getvalue().splitlines()
        self.assertEqual(rc, 1)
        self.assertEqual(lines[-1], '2 passed, 1 failed, 0 skipped')
        self.assertTrue(any(line.startswith('FAILED: pkg_gtest_test_b: no result') for line in lines), lines)

    def test_list_registered_names_the_run_targets(self):
        (self.dir / 'CTestTestfile.cmake').write_text(
            'add_test(_ctest_pkg_rostest_test_a.test "/b/env.sh" "/usr/bin/python3" '
            '"/usr/share/catkin/cmake/test/run_tests.py" "/r/pkg/rostest-test_a.xml" "--return-code" "rostest a")\n'
            'set_tests_properties(_ctest_pkg_rostest_test_a.test PROPERTIES X "y")\n')
        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            rc = summarize_results.main(['--list-registered', str(self.dir)])
        self.assertEqual(rc, 0)
        self.assertEqual(out.getvalue().splitlines(), ['pkg_rostest_test_a.test'])

    def test_expect_file_with_cases(self):
        self.write('two/two.xml', junit.render('two', [('a', 'passed', '1', '', '', ''),
                                                       ('b', 'skipped', '0', 'no tun', '', '')]))
        expect = self.write('expect.txt', 'two/two.xml#a\ttwo a\ntwo/two.xml#c\ttwo c\nfuzz/f.xml\tfuzz f\n')
        rc, lines = self.run_main('--expect', str(expect))
        self.assertEqual(rc, 1)
        self.assertEqual(lines[-1], '1 passed, 2 failed, 1 skipped')
        self.assertTrue(any(line.startswith('FAILED: two c: no result for case "c"') for line in lines), lines)
        self.assertTrue(any(line.startswith('FAILED: fuzz f: no result') for line in lines), lines)

    def test_empty_folder_fails(self):
        rc, lines = self.run_main()
        self.assertEqual(rc, 1)
        self.assertEqual(lines[-1], '0 passed, 1 failed, 0 skipped')

    def test_junit_states_and_control_characters(self):
        with tempfile.TemporaryDirectory() as tmp:
            log = Path(tmp) / 'log'
            log.write_text('line \x1b[1mbold\x1b[0m\n')
            out = Path(tmp) / 'out.xml'
            script = Path(__file__).resolve().parent / 'junit.py'
            subprocess.run([sys.executable, str(script), str(out), 'suite',
                            'p', 'passed', '1.5', '', '', 'details',
                            'f', 'failed', '2', 'went <wrong>', str(log), '',
                            's', 'skipped', '0', 'no clang', '', ''], check=True)
            summary = summarize_results.summarize(tmp)
            self.assertEqual(summary.passed, 1)
            self.assertEqual(len(summary.failures), 1)
            self.assertEqual(summary.skipped, ['out.xml: suite.s (no clang)'])
            self.assertIn('bold', out.read_text())

    def test_failed_build_case_names_the_file(self):
        self.write('build/tests_build.xml', junit.render('build', [
            ('tests', 'failed', '0', "the tests' build failed in pkg/test/test_a.cpp (targets: test_a)", '', '')]))
        self.write('pkg/gtest-b.xml', GTEST_PASS)
        rc, lines = self.run_main()
        self.assertEqual(rc, 1)
        self.assertIn("FAILED: build/tests_build.xml: build.tests: the tests' build failed in pkg/test/test_a.cpp "
                      "(targets: test_a)", lines)

    def test_junit_refuses_an_incomplete_case(self):
        with tempfile.TemporaryDirectory() as tmp:
            out = Path(tmp) / 'out.xml'
            script = Path(__file__).resolve().parent / 'junit.py'
            done = subprocess.run([sys.executable, str(script), str(out), 'suite', 'p', 'passed', '1', '', ''],
                                  capture_output=True, text=True)
            self.assertEqual(done.returncode, 2)
            self.assertIn('six arguments', done.stderr)
            self.assertFalse(out.exists())

    def test_junit_refuses_a_bad_state(self):
        with self.assertRaises(ValueError):
            junit.render('s', [('a', 'maybe', '0', '', '', '')])


if __name__ == '__main__':
    if any(arg.startswith('--gtest_output') for arg in sys.argv[1:]):
        import rosunit
        rosunit.unitrun('diffbot_tools', 'summarize_results', SummaryTest)
    else:
        unittest.main()
