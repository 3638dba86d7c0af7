#!/usr/bin/python3
"""Tests of tools/check_package_graph.py: the repository as it is passes; a copy with one violation
injected (an include, a package.xml dependency, a CMake path into another package) fails, naming it;
the dependencies a workspace of some packages alone lacks (--within).

  tools/test_check_package_graph.py                          text output
  tools/test_check_package_graph.py --gtest_output=xml:FILE  JUnit XML (rosunit.unitrun)
"""
import shutil
import sys
import tempfile
import unittest
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import check_package_graph  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent


class PackageGraphTest(unittest.TestCase):
    def setUp(self):
        self.work = Path(tempfile.mkdtemp(prefix='diffbot_package_graph_'))
        for manifest in ROOT.glob('*/package.xml'):
            shutil.copytree(manifest.parent, self.work / manifest.parent.name)

    def tearDown(self):
        shutil.rmtree(self.work)

    def problems(self):
        return check_package_graph.check(self.work)[1]

    def append(self, relative, text):
        with open(self.work / relative, 'a') as f:
            f.write(text)

    def test_the_repository_passes(self):
        packages, problems = check_package_graph.check(ROOT)
        self.assertEqual(problems, [])
        self.assertEqual(set(packages), set(check_package_graph.ALLOWED))

    def test_an_include_of_an_undeclared_package_fails(self):
        self.append('diffbot_sim/src/simulator.cpp', '\n#include "diffbot_control/posture_law.h"\n')
        problems = self.problems()
        self.assertEqual(len(problems), 1, problems)
        self.assertIn('diffbot_sim/src/simulator.cpp', problems[0])
        self.assertIn('diffbot_control/posture_law.h', problems[0])

    def test_a_test_dependency_serves_tests_only(self):
        # diffbot_testing is a test dependency of diffbot_sim: its tests may include it, its nodes not.
        self.append('diffbot_sim/test/test_simulator.cpp', '\n#include "diffbot_testing/wait.h"\n')
        self.assertEqual(self.problems(), [])
        self.append('diffbot_sim/src/sim_node.cpp', '\n#include <diffbot_testing/wait.h>\n')
        problems = self.problems()
        self.assertEqual(len(problems), 1, problems)
        self.assertIn('diffbot_sim/src/sim_node.cpp', problems[0])

    def test_an_include_out_of_the_package_fails(self):
        self.append('diffbot_identification/test/test_excitation.cpp', '\n#include "../../diffbot_sim/src/sim_robot.h"\n')
        problems = self.problems()
        self.assertEqual(len(problems), 1, problems)
        self.assertIn('outside the package', problems[0])

    def test_a_dependency_outside_the_layout_fails_unless_for_tests(self):
        manifest = self.work / 'diffbot_sim/package.xml'
        text = manifest.read_text()
        manifest.write_text(text.replace('<depend>diffbot_msgs</depend>',
                                         '<depend>diffbot_msgs</depend>\n  <test_depend>diffbot_control</test_depend>'))
        self.assertEqual(self.problems(), [])
        manifest.write_text(text.replace('<depend>diffbot_msgs</depend>',
                                         '<depend>diffbot_msgs</depend>\n  <exec_depend>diffbot_control</exec_depend>'))
        problems = self.problems()
        self.assertEqual(len(problems), 1, problems)
        self.assertIn('diffbot_sim/package.xml', problems[0])
        self.assertIn('diffbot_control', problems[0])

    def test_a_workspace_lacks_only_what_its_packages_declare_beyond_tests(self):
        sim_alone = ['diffbot_msgs', 'diffbot_description', 'diffbot_testing', 'diffbot_sim']
        self.assertEqual(check_package_graph.outside(ROOT, sim_alone), [])
        self.assertEqual(check_package_graph.outside(ROOT, ['diffbot_msgs', 'diffbot_testing', 'diffbot_control']), [])
        manifest = self.work / 'diffbot_sim/package.xml'
        manifest.write_text(manifest.read_text().replace(
            '<depend>diffbot_msgs</depend>', '<depend>diffbot_msgs</depend>\n  <depend>diffbot_control</depend>'))
        problems = check_package_graph.outside(self.work, sim_alone)
        self.assertEqual(len(problems), 1, problems)
        self.assertIn('<depend>diffbot_control</depend>', problems[0])
        self.assertEqual(len(check_package_graph.outside(self.work, ['diffbot_sim'])), 2)  # and diffbot_msgs

    def test_a_cmake_path_into_another_package_fails(self):
        self.append('diffbot_control/CMakeLists.txt',
                    '\nset(robot "${CMAKE_SOURCE_DIR}/diffbot_description/config/diffbot.yaml")\n'
                    'set(other "${PROJECT_SOURCE_DIR}/../diffbot_sim/test")\n')
        problems = self.problems()
        self.assertEqual(len(problems), 2, problems)
        self.assertIn('diffbot_description', problems[0])
        self.assertIn('../', problems[1])


if __name__ == '__main__':
    if any(arg.startswith('--gtest_output') for arg in sys.argv[1:]):
        import rosunit
        rosunit.unitrun('diffbot_tools', 'check_package_graph', PackageGraphTest)
    else:
        unittest.main()
