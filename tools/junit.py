#!/usr/bin/python3
"""Writes a JUnit XML file that the test summary (tools/summarize_results.py) and
catkin_test_results read: the one writer for the results our scripts make themselves
(catkin_lint, the test build, the bench smoke run, the fuzz targets, the two-host cases).

    tools/junit.py <out.xml> <suite> <name> <state> <seconds> <message> <log file> <details> [...]

Each case is six arguments: its name; its state, passed, failed or skipped; its duration [s];
the message of a failure or the reason of a skip; a log file whose text is attached to a
failure ("" for none); details written as the case's system-out ("" for none).
"""
import re
import sys
from xml.sax.saxutils import escape, quoteattr

# XML 1.0 allows no control characters but tab and newlines (roslaunch colours its output).
_CONTROL = re.compile('[\x00-\x08\x0b\x0c\x0e-\x1f]')
_STATES = ('passed', 'failed', 'skipped')
_FIELDS = 6
_LOG_TAIL_CHARS = 20000  # the end of a long log is where its failure is [characters]


def clean(text):
    """text without the characters XML 1.0 forbids."""
    return _CONTROL.sub('', text)


def _read_tail(path):
    try:
        with open(path, errors='replace') as f:
            return f.read()[-_LOG_TAIL_CHARS:]
    except OSError as err:
        return f'(log {path} unreadable: {err})'


def render(suite, cases):
    """The XML text of one suite. cases: (name, state, seconds, message, log, details) tuples."""
    body, failures, skipped = [], 0, 0
    for name, state, seconds, message, log, details in cases:
        if state not in _STATES:
            raise ValueError(f'case {name}: state must be one of {", ".join(_STATES)}, not {state!r}')
        inner = ''
        if state == 'skipped':
            skipped += 1
            inner = f'<skipped message={quoteattr(clean(message))}/>'
        elif state == 'failed':
            failures += 1
            text = message + ('\n' + _read_tail(log) if log else '')
            inner = f'<failure message={quoteattr(clean(message))}>{escape(clean(text))}</failure>'
        if details:
            inner += f'<system-out>{escape(clean(details))}</system-out>'
        body.append(f'<testcase classname={quoteattr(suite)} name={quoteattr(name)} '
                    f'time={quoteattr(str(seconds))}>{inner}</testcase>')
    return (f'<?xml version="1.0" encoding="UTF-8"?>\n<testsuite name={quoteattr(suite)} '
            f'tests="{len(cases)}" failures="{failures}" errors="0" skipped="{skipped}">'
            + ''.join(body) + '</testsuite>\n')


def main(argv):
    if len(argv) < 3 + _FIELDS or (len(argv) - 3) % _FIELDS:
        print(__doc__, file=sys.stderr)
        return 2
    out, suite, rest = argv[1], argv[2], argv[3:]
    cases = [tuple(rest[i:i + _FIELDS]) for i in range(0, len(rest), _FIELDS)]
    try:
        text = render(suite, cases)
    except ValueError as err:
        print(f'junit.py: {err}', file=sys.stderr)
        return 2
    with open(out, 'w') as f:
        f.write(text)
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv))
