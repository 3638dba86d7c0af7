#!/usr/bin/python3
"""Checks that every dependency key of every package.xml resolves on ROS Noetic, as
`rosdep install --from-paths . --ignore-src` needs, against offline copies of rosdep's data
(no network here): a key resolves when it is a package of this repository, a package released in
Noetic (noetic_distribution.yaml), or a key of rosdep's base.yaml / python.yaml with a rule for
Debian or Ubuntu.

    check_rosdep_keys.py <repository root> <rosdistro folder> <out.xml>

Writes one JUnit case per package.xml (tools/junit.py): failed, naming each key that does not
resolve; all skipped, with the reason, when the rosdistro folder is absent (a user's own clone).
Exit code: 0 unless a key does not resolve (or bad usage: 2).
"""
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import yaml

sys.path.insert(0, str(Path(__file__).resolve().parent))
import junit  # noqa: E402

DEPEND_TAGS = ('depend', 'build_depend', 'build_export_depend', 'buildtool_depend', 'buildtool_export_depend',
               'exec_depend', 'run_depend', 'test_depend', 'doc_depend')
PLATFORMS = ('debian', 'ubuntu')
FILES = ('noetic_distribution.yaml', 'rosdep_base.yaml', 'rosdep_python.yaml')


def noetic_packages(path):
    """Every package name released in Noetic."""
    names = set()
    for repo_name, repo in (yaml.safe_load(path.read_text()).get('repositories') or {}).items():
        release = repo.get('release') if isinstance(repo, dict) else None
        if release:
            names.update(release.get('packages') or [repo_name])
    return names


def has_rule(entry):
    """True when a rosdep entry installs something on Debian or Ubuntu."""
    if not isinstance(entry, dict):
        return False
    for platform in PLATFORMS:
        rule = entry.get(platform)
        if isinstance(rule, list) and rule:
            return True
        if isinstance(rule, dict) and any(v is not None for v in rule.values()):
            return True
    return False


def rosdep_keys(*paths):
    keys = set()
    for path in paths:
        for key, entry in (yaml.safe_load(path.read_text()) or {}).items():
            if has_rule(entry):
                keys.add(key)
    return keys


def package_keys(package_xml):
    root = ET.parse(package_xml).getroot()
    return root.findtext('name', '').strip(), {e.text.strip() for tag in DEPEND_TAGS for e in root.iter(tag) if e.text}


def main(argv):
    if len(argv) != 4:
        print(__doc__, file=sys.stderr)
        return 2
    repo, rosdistro, out = Path(argv[1]), Path(argv[2]), argv[3]
    manifests = sorted(repo.glob('*/package.xml'))
    packages = {}
    for manifest in manifests:
        name, keys = package_keys(manifest)
        packages[name] = (manifest, keys)
    missing_files = [f for f in FILES if not (rosdistro / f).is_file()]
    if missing_files:
        reason = f'no rosdep data in {rosdistro} (missing {", ".join(missing_files)}): the keys were not checked'
        print(f'rosdep keys: SKIPPED: {reason}')
        cases = [(name, 'skipped', '0', reason, '', '') for name in sorted(packages)]
        Path(out).write_text(junit.render('rosdep_keys', cases))
        return 0
    known = set(packages) | noetic_packages(rosdistro / FILES[0]) | rosdep_keys(rosdistro / FILES[1],
                                                                                rosdistro / FILES[2])
    cases, status = [], 0
    for name, (manifest, keys) in sorted(packages.items()):
        unresolved = sorted(keys - known)
        if unresolved:
            status = 1
            message = f'{manifest.relative_to(repo)}: keys that resolve on Noetic neither as a package nor in ' \
                      f'rosdep base.yaml/python.yaml for Debian or Ubuntu: {", ".join(unresolved)}'
            print(f'rosdep keys: FAILED: {message}')
            cases.append((name, 'failed', '0', message, '', ''))
        else:
            cases.append((name, 'passed', '0', '', '', f'{len(keys)} keys resolve: {", ".join(sorted(keys))}'))
    if status == 0:
        print(f'rosdep keys: every key of {len(packages)} package.xml files resolves')
    Path(out).write_text(junit.render('rosdep_keys', cases))
    return status


if __name__ == '__main__':
    sys.exit(main(sys.argv))
