#!/usr/bin/python3
"""Checks that every relative link of the repository's Markdown files resolves.

    tools/check_links.py [--junit <out.xml>] [file.md ...]

For each Markdown file given (by default the tracked README.md, docs/*.md and */README.md of the
repository this script lives in), every link [text](target) and image ![alt](target) outside
code spans and fenced code blocks must name an existing file or folder, relative to the Markdown
file's own folder (a target starting with / relative to the repository root, as GitHub reads it),
and, for a file of the repository, inside it. Skipped: http://, https://, mailto: and pure #anchor targets; a
#fragment is stripped (anchors are not checked).

Prints each broken link as "file:line: target" (file relative to the repository root) and exits 1 if there is one; otherwise prints
"links: N checked, all resolve" and exits 0. Exit 2: a file given cannot be read, or bad usage.
With --junit, also writes one JUnit case (suite docs, case links) through tools/junit.py.
"""
import argparse
import glob
import os
import re
import subprocess
import sys
import time
from urllib.parse import unquote

TOOLS = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(TOOLS)
DEFAULT_PATTERNS = ('README.md', 'docs/*.md', '*/README.md')
SKIP_PREFIXES = ('http://', 'https://', 'mailto:')
SUITE, CASE = 'docs', 'links'

# [text](target) or ![alt](target); the text may hold one level of brackets ([`a[0]`](b)); the
# target ends at whitespace (an optional "title" follows) or at the closing parenthesis.
_LINK = re.compile(r'!?\[(?:[^\[\]]|\[[^\]]*\])*\]\(\s*(<[^>]*>|[^)\s]+)(?:\s+"[^"]*")?\s*\)')
_CODE_SPAN = re.compile(r'(`+)(?:.+?)\1')
_FENCE = re.compile(r'^\s{0,3}(`{3,}|~{3,})')


def default_files():
    """The default set, relative to ROOT: tracked files only where git can tell, else all."""
    found = sorted({path for pattern in DEFAULT_PATTERNS
                    for path in glob.glob(pattern, root_dir=ROOT)})
    try:
        tracked = subprocess.run(['git', '-C', ROOT, 'ls-files', '-z', '--', *found],
                                 capture_output=True, check=True).stdout.decode().split('\0')
    except (OSError, subprocess.CalledProcessError):
        return [os.path.join(ROOT, path) for path in found]
    return [os.path.join(ROOT, path) for path in found if path in set(tracked)]


def links(text):
    """(line number, target) of every link outside code, in order."""
    fence = None
    for number, line in enumerate(text.splitlines(), 1):
        match = _FENCE.match(line)
        if match:
            marker = match.group(1)
            if fence is None:
                fence = marker
            elif marker[0] == fence[0] and len(marker) >= len(fence):
                fence = None
            continue
        if fence is not None:
            continue
        for link in _LINK.finditer(_CODE_SPAN.sub(lambda m: ' ' * len(m.group(0)), line)):
            yield number, link.group(1).strip('<>')


def _inside_root(path):
    return os.path.commonpath([os.path.abspath(path), ROOT]) == ROOT


def broken(md_file, target):
    """Why target, linked from md_file, does not resolve; None when it does or is skipped."""
    if target.startswith(SKIP_PREFIXES) or target.startswith('#'):
        return None
    path = unquote(target.split('#', 1)[0])
    if not path:
        return None
    base = ROOT if path.startswith('/') else os.path.dirname(os.path.abspath(md_file))
    resolved = os.path.normpath(os.path.join(base, path.lstrip('/')))
    if _inside_root(md_file) and not _inside_root(resolved):
        return 'outside the repository'
    if not os.path.exists(resolved):
        return 'no such file or folder'
    return None


def check(files):
    """(number of links checked, ["file:line: target", ...]); OSError when a file is unreadable."""
    checked, bad = 0, []
    for md_file in files:
        with open(md_file, encoding='utf-8') as f:
            text = f.read()
        shown = os.path.relpath(os.path.abspath(md_file), ROOT) if _inside_root(md_file) else md_file
        for number, target in links(text):
            if target.startswith(SKIP_PREFIXES) or target.startswith('#'):
                continue
            checked += 1
            if broken(md_file, target):
                bad.append(f'{shown}:{number}: {target}')
    return checked, bad


def write_junit(out, state, seconds, message, details):
    sys.path.insert(0, TOOLS)
    import junit  # tools/junit.py, the one writer of our own results
    os.makedirs(os.path.dirname(os.path.abspath(out)), exist_ok=True)
    with open(out, 'w') as f:
        f.write(junit.render(SUITE, [(CASE, state, f'{seconds:.3f}', message, '', details)]))


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--junit', metavar='OUT_XML', help='also write one JUnit case here')
    parser.add_argument('files', nargs='*', help='Markdown files (default: README.md, docs/*.md, */README.md)')
    args = parser.parse_args(argv[1:])
    start = time.monotonic()
    files = args.files or default_files()
    try:
        checked, bad = check(files)
    except (OSError, UnicodeDecodeError) as err:
        message = f'check_links: cannot read {err}'
        print(message, file=sys.stderr)
        if args.junit:
            write_junit(args.junit, 'failed', time.monotonic() - start, message, '')
        return 2
    for line in bad:
        print(line)
    if bad:
        summary = f'links: {len(bad)} of {checked} broken in {len(files)} files'
    else:
        summary = f'links: {checked} checked, all resolve'
    print(summary)
    if args.junit:
        details = '\n'.join(bad + [summary])
        message = summary + (': ' + '; '.join(bad) if bad else '')
        write_junit(args.junit, 'failed' if bad else 'passed', time.monotonic() - start,
                    message if bad else '', details)
    return 1 if bad else 0


if __name__ == '__main__':
    sys.exit(main(sys.argv))
