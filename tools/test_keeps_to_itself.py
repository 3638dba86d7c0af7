#!/usr/bin/python3
"""tools/demo.sh keeps to itself: a ROS system already running beside it is left as it was, and
nothing the demo starts can be reached from another host.

A "user" master runs on a random port of 127.0.0.1 with one parameter and one node of its own, a
recorder that subscribes to every topic it sees (and to /clock). tools/demo.sh then runs with
ROS_MASTER_URI pointing at that master. While it runs, every process it started is checked: it
lives in a network namespace whose only interface is loopback, or each TCP socket it listens on is
bound to a loopback address. Afterwards the user's master has exactly the parameters, topics,
services and nodes it had, and the recorder received no message on /clock.

  tools/test_keeps_to_itself.py                          text output
  tools/test_keeps_to_itself.py --gtest_output=xml:FILE  JUnit XML (rosunit.unitrun)
  tools/test_keeps_to_itself.py --watch <command...>      runs a command (make bench, say) and
                                                         prints every process of it that another
                                                         host could reach; exit 1 if there is one
  tools/test_keeps_to_itself.py --recorder <out.json>    (the recorder node itself)
"""
import json
import os
import signal
import socket
import subprocess
import sys
import tempfile
import time
import unittest
import xmlrpc.client
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
CALLER = '/keeps_to_itself_test'
RECORDER = '/user_recorder'
STARTUP_TIMEOUT = 30.0   # [s, wall] for the user's master and recorder to come up
DEMO_TIMEOUT = 300.0     # [s, wall] for tools/demo.sh (four goals, figures)
POLL = 0.05              # [s, wall] between two looks at the demo's processes
LOOPBACK_V4 = '0100007F'  # 127.0.0.1 in /proc/net/tcp
LOOPBACK_V6 = '00000000000000000000000001000000'  # ::1 in /proc/net/tcp6
TCP_LISTEN = '0A'


def free_port():
    with socket.socket() as s:
        s.bind(('127.0.0.1', 0))
        return s.getsockname()[1]


def wait_for(condition, timeout):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            if condition():
                return True
        except (OSError, xmlrpc.client.Error):
            pass
        time.sleep(POLL)
    return False


def stop(process, signum):
    """Sends signum and waits for the process; kills it when it does not end in STARTUP_TIMEOUT."""
    process.send_signal(signum)
    try:
        process.wait(timeout=STARTUP_TIMEOUT)
    except subprocess.TimeoutExpired:
        process.kill()
        process.wait()


def snapshot(master):
    """Everything a master holds: parameter names, publishers, subscribers, services, nodes."""
    _, _, names = master.getParamNames(CALLER)
    _, _, (publishers, subscribers, services) = master.getSystemState(CALLER)
    as_set = lambda entries: {(name, tuple(sorted(nodes))) for name, nodes in entries}  # noqa: E731
    nodes = {n for _, ns in publishers + subscribers + services for n in ns}
    return {'params': sorted(names), 'publishers': as_set(publishers), 'subscribers': as_set(subscribers),
            'services': as_set(services), 'nodes': nodes}


def descendants(pid):
    """The process ids below pid (children, grandchildren, ...)."""
    children = {}
    for entry in Path('/proc').iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / 'stat').read_text()
        except OSError:
            continue
        ppid = int(stat.rsplit(')', 1)[1].split()[1])
        children.setdefault(ppid, []).append(int(entry.name))
    found, todo = [], [pid]
    while todo:
        for child in children.get(todo.pop(), []):
            found.append(child)
            todo.append(child)
    return found


def exposure(pid):
    """None when the process cannot be reached from another host, else what can be reached.
    Raises OSError when the process has gone."""
    proc = Path(f'/proc/{pid}')
    own_ns = os.readlink('/proc/self/ns/net')
    if os.readlink(proc / 'ns' / 'net') != own_ns:
        interfaces = {line.split(':')[0].strip() for line in (proc / 'net' / 'dev').read_text().splitlines()[2:]}
        return None if interfaces <= {'lo'} else f'its network namespace has the interfaces {sorted(interfaces)}'
    inodes = set()
    for fd in (proc / 'fd').iterdir():
        try:
            target = os.readlink(fd)
        except OSError:
            continue
        if target.startswith('socket:['):
            inodes.add(target[len('socket:['):-1])
    exposed = []
    for table, loopback in (('tcp', LOOPBACK_V4), ('tcp6', LOOPBACK_V6)):
        try:
            lines = (proc / 'net' / table).read_text().splitlines()[1:]
        except OSError:
            continue
        for line in lines:
            fields = line.split()
            address, port = fields[1].split(':')
            if fields[3] == TCP_LISTEN and fields[9] in inodes and address != loopback:
                exposed.append(f'{table} {address}:{int(port, 16)}')
    return ', '.join(exposed) or None


def watch(process, timeout):
    """Looks at the processes below a running one until it ends: (pids seen, {pid: problem})."""
    checked, problems = set(), {}
    deadline = time.monotonic() + timeout
    while process.poll() is None and time.monotonic() < deadline:
        for pid in descendants(process.pid):
            try:
                problem = exposure(pid)
                name = (Path(f'/proc/{pid}') / 'cmdline').read_bytes().split(b'\0')[0].decode()
            except OSError:
                continue  # it has just ended
            checked.add(pid)
            if problem:
                problems[pid] = f'{name}: {problem}'
        time.sleep(POLL)
    return checked, problems


class KeepsToItself(unittest.TestCase):
    def test_demo_leaves_a_running_master_as_it_was(self):
        port = free_port()
        env = dict(os.environ, ROS_MASTER_URI=f'http://127.0.0.1:{port}', ROS_IP='127.0.0.1')
        for key in ('DIFFBOT_PRIVATE_ROS', 'DIFFBOT_USE_MASTER', 'ROS_HOSTNAME'):
            env.pop(key, None)
        work = Path(tempfile.mkdtemp(prefix='diffbot_keeps_to_itself_'))
        master_proc = subprocess.Popen(['rosmaster', '--core', '-p', str(port)], env=env,
                                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        recorder = None
        try:
            master = xmlrpc.client.ServerProxy(env['ROS_MASTER_URI'])
            self.assertTrue(wait_for(lambda: master.getSystemState(CALLER)[0] == 1, STARTUP_TIMEOUT), 'no user master')
            master.setParam(CALLER, '/user_param', 42)
            record = work / 'recorder.json'
            recorder = subprocess.Popen([sys.executable, __file__, '--recorder', str(record)], env=env)
            ready = Path(str(record) + '.ready')  # the recorder subscribed to all it saw (its /rosout too)
            self.assertTrue(wait_for(ready.exists, STARTUP_TIMEOUT), 'the recorder did not come up')
            before = snapshot(master)

            log = open(work / 'demo.log', 'w')  # noqa: SIM115 - open while the demo runs
            demo = subprocess.Popen([str(ROOT / 'tools' / 'demo.sh'), str(work / 'results')], env=env,
                                    stdout=log, stderr=subprocess.STDOUT)
            checked, problems = watch(demo, DEMO_TIMEOUT)
            if demo.poll() is None:
                demo.kill()
            rc = demo.wait()
            log.close()
            tail = (work / 'demo.log').read_text(errors='replace')[-3000:]
            self.assertEqual(rc, 0, f'tools/demo.sh failed:\n{tail}')
            self.assertGreater(len(checked), 3, 'saw hardly any process of the demo')
            self.assertEqual(problems, {}, 'processes of the demo reachable from other hosts')

            after = snapshot(master)
            self.assertEqual(after, before, 'the user\'s master changed')
        finally:
            # SIGINT for the recorder (its handler writes what it saw); SIGTERM for the master, since
            # a process started from a background job ignores SIGINT. Killed if either hangs.
            if recorder is not None:
                stop(recorder, signal.SIGINT)
            stop(master_proc, signal.SIGTERM)
        seen = json.loads(record.read_text())
        self.assertNotIn('/clock', seen['counts'], f'the recorder received /clock: {seen}')
        self.assertGreater(seen['polls'], 0, 'the recorder never looked at the master')


def run_recorder(out):
    """A node of the user's: subscribes to /clock and to every topic it sees, counts messages."""
    import rospy
    rospy.init_node(RECORDER.lstrip('/'), disable_signals=True)
    counts, subscribers, polls = {}, {}, 0

    def count(topic):
        return lambda _msg: counts.__setitem__(topic, counts.get(topic, 0) + 1)
    subscribers['/clock'] = rospy.Subscriber('/clock', rospy.AnyMsg, count('/clock'))
    stopping = []
    signal.signal(signal.SIGINT, lambda *_: stopping.append(True))
    while not stopping:
        try:
            for topic, _ in rospy.get_published_topics():
                if topic not in subscribers:
                    subscribers[topic] = rospy.Subscriber(topic, rospy.AnyMsg, count(topic))
            polls += 1
            if polls == 2:  # the first poll's subscriptions are registered by now
                Path(out + '.ready').touch()
        except Exception:  # noqa: BLE001 - the master going away at the end
            pass
        time.sleep(POLL)
    Path(out).write_text(json.dumps({'counts': counts, 'polls': polls, 'topics': sorted(subscribers)}))
    rospy.signal_shutdown('done')


def run_watch(command):
    process = subprocess.Popen(command)
    checked, problems = watch(process, float('inf'))
    rc = process.wait()
    for line in problems.values():
        print(f'reachable from other hosts: {line}')
    print(f'watched {len(checked)} processes of {" ".join(command)} (exit {rc}): '
          f'{len(problems)} reachable from other hosts')
    return 1 if problems or not checked else 0


if __name__ == '__main__':
    if len(sys.argv) == 3 and sys.argv[1] == '--recorder':
        run_recorder(sys.argv[2])
    elif len(sys.argv) > 2 and sys.argv[1] == '--watch':
        sys.exit(run_watch(sys.argv[2:]))
    elif any(arg.startswith('--gtest_output') for arg in sys.argv[1:]):
        import rosunit
        rosunit.unitrun('diffbot_tools', 'keeps_to_itself', KeepsToItself)
    else:
        unittest.main()
