#!/usr/bin/python3
"""Checks that the packages depend on each other only as the layout allows (README.md, issue 25:
one capability, one package; a package depends only on those of its row, test dependencies aside):

    tools/check_package_graph.py [repo root]      prints each violation; exit 1 if there is one
    tools/check_package_graph.py --within <repo root> <package>...
        prints each non-test dependency of those packages on another of ours; exit 1 if there is one

Three rules, over every <package>/ folder of the root that has a package.xml:
1. package.xml: a dependency other than <test_depend> on one of our packages is in ALLOWED.
2. CMakeLists.txt reaches into no other package's source folder: no ${CMAKE_SOURCE_DIR}/<ours>,
   no ../ out of the package (catkin's <pkg>_SOURCE_PREFIX or an exported variable instead).
3. A source file (.h, .hpp, .cpp, .cc) includes a header of one of our other packages only if the
   package.xml declares it: a build dependency for src/ and include/, any dependency (test_depend
   too) for test/ and fuzz/; and no #include "../" leaves the package.
"""
import re
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

# The layout's last column: which of our packages each one may depend on (test dependencies aside).
ALLOWED = {
    'diffbot_msgs': set(),
    'diffbot_description': set(),
    'diffbot_sim': {'diffbot_msgs'},
    'diffbot_control': {'diffbot_msgs'},
    'diffbot_identification': {'diffbot_msgs', 'diffbot_sim', 'diffbot_description'},
    'diffbot_experiments': {'diffbot_msgs', 'diffbot_sim', 'diffbot_control', 'diffbot_description'},
    'diffbot_testing': {'diffbot_msgs'},
    'diffbot_bringup': {'diffbot_msgs', 'diffbot_description', 'diffbot_sim', 'diffbot_control',
                        'diffbot_identification', 'diffbot_experiments', 'diffbot_testing'},
}
DEPEND_TAGS = ('depend', 'build_depend', 'build_export_depend', 'exec_depend', 'run_depend',
               'buildtool_depend', 'doc_depend', 'test_depend')
BUILD_TAGS = ('depend', 'build_depend', 'build_export_depend')
SOURCE_SUFFIXES = ('.h', '.hpp', '.cpp', '.cc')
TEST_FOLDERS = ('test', 'fuzz')
INCLUDE = re.compile(r'^\s*#\s*include\s*[<"]([^">]+)[">]', re.MULTILINE)


def dependencies(package_xml):
    """{tag: set of names} of a package.xml."""
    root = ET.parse(package_xml).getroot()
    return {tag: {e.text.strip() for e in root.findall(tag) if e.text} for tag in DEPEND_TAGS}


def check_manifest(name, deps, ours):
    """Rule 1: the non-test dependencies on our packages are those of the layout."""
    problems = []
    allowed = ALLOWED.get(name)
    if allowed is None:
        return [f'{name}/package.xml: {name} is not a package of the layout (tools/check_package_graph.py ALLOWED)']
    for tag, dep in non_test_dependencies(deps, ours - allowed - {name}):
        problems.append(f'{name}/package.xml: <{tag}>{dep}</{tag}>: {name} may depend only on '
                        f'{", ".join(sorted(allowed)) or "none of ours"} (test dependencies aside)')
    return problems


def non_test_dependencies(deps, among):
    """(tag, name) of each dependency of deps on a package of among, test dependencies aside."""
    return [(tag, dep) for tag, names in deps.items() if tag != 'test_depend'
            for dep in sorted(names & among)]


def outside(root, names):
    """The non-test dependencies of the packages names (folders of root) on our other packages,
    one line each: what a workspace of those packages alone lacks (tools/standalone_build.sh).
    A catkin build does not notice one that no CMakeLists finds."""
    ours = {p.parent.name for p in Path(root).glob('*/package.xml')}
    problems = []
    for name in sorted(names):
        deps = dependencies(Path(root) / name / 'package.xml')
        for tag, dep in non_test_dependencies(deps, ours - set(names)):
            problems.append(f'{name}/package.xml: <{tag}>{dep}</{tag}>: {dep} is not among {", ".join(sorted(names))}')
    return problems


def check_cmake(name, cmake, ours):
    """Rule 2: no path into another package's source folder."""
    problems = []
    for number, line in enumerate(cmake.read_text().splitlines(), 1):
        code = line.split('#', 1)[0]
        for other in sorted(ours - {name}):
            if re.search(r'\$\{CMAKE_SOURCE_DIR\}/' + other + r'\b', code):
                problems.append(f'{name}/CMakeLists.txt:{number}: reads {other}\'s source folder '
                                f'through ${{CMAKE_SOURCE_DIR}}')
        if re.search(r'(^|[/"\s}])\.\./', code):
            problems.append(f'{name}/CMakeLists.txt:{number}: a path out of the package (../)')
    return problems


def check_sources(name, folder, deps, ours):
    """Rule 3: every include of our headers is of a declared dependency, none leaves the package."""
    build = set().union(*(deps[tag] for tag in BUILD_TAGS))
    every = set().union(*deps.values())
    problems = []
    for path in sorted(p for p in folder.rglob('*') if p.suffix in SOURCE_SUFFIXES and p.is_file()):
        relative = path.relative_to(folder)
        is_test = relative.parts[0] in TEST_FOLDERS
        declared = every if is_test else build
        kind = 'a dependency' if is_test else 'a build dependency'
        text = path.read_text(errors='replace')
        for match in INCLUDE.finditer(text):
            header = match.group(1)
            number = text.count('\n', 0, match.start()) + 1
            first = header.split('/', 1)[0]
            if first in ours and first != name and first not in declared:
                problems.append(f'{name}/{relative}:{number}: includes {header}, but {first} is not '
                                f'{kind} of {name} in its package.xml')
            if header.startswith('../'):
                depth = len(relative.parts) - 1
                ups = len(re.match(r'(\.\./)*', header).group(0)) // 3
                if ups > depth:
                    problems.append(f'{name}/{relative}:{number}: includes {header}, outside the package')
    return problems


def check(root):
    """Every violation under root, one line each."""
    packages = {p.parent.name: p.parent for p in sorted(Path(root).glob('*/package.xml'))}
    ours = set(packages)
    problems = []
    for name, folder in sorted(packages.items()):
        deps = dependencies(folder / 'package.xml')
        problems += check_manifest(name, deps, ours)
        if (folder / 'CMakeLists.txt').is_file():
            problems += check_cmake(name, folder / 'CMakeLists.txt', ours)
        problems += check_sources(name, folder, deps, ours)
    return packages, problems


def main(argv):
    if len(argv) > 2 and argv[1] == '--within':
        problems = outside(argv[2], argv[3:])
        for problem in problems:
            print(problem)
        return 1 if problems else 0
    root = Path(argv[1] if len(argv) > 1 else Path(__file__).resolve().parent.parent)
    packages, problems = check(root)
    for problem in problems:
        print(problem)
    if problems:
        print(f'package graph: {len(problems)} violations in {len(packages)} packages')
        return 1
    print(f'package graph: {len(packages)} packages, every dependency, CMake path and include as the layout allows')
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv))
