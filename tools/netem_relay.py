#!/usr/bin/python3
"""A user-space stand-in for `tc qdisc ... netem delay D loss L` where the kernel has no sch_netem.

    tools/netem_relay.py <tun_a> <tun_b> <delay_ms> <loss_percent> <seed>

Creates the two TUN devices <tun_a> and <tun_b> (IP packets, no packet-info header) in the
network namespace it runs in, writes "netem_relay: ready ..." on stdout, and from then on copies
every packet read from one device to the other: each packet is held for <delay_ms> (measured on
the monotonic clock) and dropped with probability <loss_percent>/100, independently in each
direction, as netem on both ends of a link would do. Each direction draws its losses from its own
random.Random seeded from <seed>, so the n-th packet of a direction is dropped or not the same way
in every run.

The caller moves the devices into the namespaces that are to be joined
(`ip link set <tun_a> netns <ns>`) and gives them their addresses; an open TUN descriptor keeps
working across the move. The devices are not persistent: they disappear when the relay ends.
SIGUSR1 prints the counters so far; SIGTERM or SIGINT prints them and ends the relay (status 0),
and so does the end of the process that started it (checked once a second), so a relay is not
left behind by a caller killed with SIGKILL.
A delay is a lower bound: a relay short of CPU forwards later, never earlier.
"""
import collections
import fcntl
import os
import random
import select
import signal
import struct
import sys
import time

TUNSETIFF = 0x400454CA   # _IOW('T', 202, int), linux/if_tun.h
IFF_TUN = 0x0001
IFF_NO_PI = 0x1000
MAX_PACKET = 65536
BURST = 64   # packets read from one device before the queues are served again


class Stopped(Exception):
    """Raised by the SIGTERM/SIGINT handler to leave the loop."""


def open_tun(name):
    """Creates (or attaches to) the TUN device `name`; returns its non-blocking descriptor."""
    fd = os.open('/dev/net/tun', os.O_RDWR)
    try:
        fcntl.ioctl(fd, TUNSETIFF, struct.pack('16sH', name.encode(), IFF_TUN | IFF_NO_PI))
    except OSError:
        os.close(fd)
        raise
    os.set_blocking(fd, False)
    return fd


class Direction:
    """One way of the link: packets read from `src`, held `delay` seconds, written to `dst`."""

    def __init__(self, label, src, dst, delay, loss, rng):
        self.label, self.src, self.dst = label, src, dst
        self.delay, self.loss, self.rng = delay, loss, rng
        self.queue = collections.deque()   # (due time, packet); constant delay keeps it sorted
        self.received = self.dropped = self.sent = self.write_errors = 0

    def read_some(self):
        for _ in range(BURST):
            try:
                packet = os.read(self.src, MAX_PACKET)
            except BlockingIOError:
                return
            self.received += 1
            if self.rng.random() < self.loss:
                self.dropped += 1
            else:
                # the clock read after the packet: never due before its delay has passed
                self.queue.append((time.monotonic() + self.delay, packet))

    def write_due(self, now):
        while self.queue and self.queue[0][0] <= now:
            _, packet = self.queue.popleft()
            try:
                os.write(self.dst, packet)
                self.sent += 1
            except OSError:   # device down or its queue full: lost, as on a real link
                self.write_errors += 1

    def next_due(self):
        return self.queue[0][0] if self.queue else None

    def counters(self):
        lost = f'{100.0 * self.dropped / self.received:.2f} %' if self.received else '-'
        return (f'{self.label} received {self.received} dropped {self.dropped} ({lost}) '
                f'sent {self.sent} write_errors {self.write_errors} queued {len(self.queue)}')


def main(argv):
    if len(argv) != 6:
        sys.stderr.write(__doc__)
        return 2
    tun_a, tun_b = argv[1], argv[2]
    try:
        delay_ms, loss_percent, seed = float(argv[3]), float(argv[4]), int(argv[5])
    except ValueError as e:
        sys.stderr.write(f'netem_relay: bad argument: {e}\n')
        return 2
    if not (delay_ms >= 0 and 0 <= loss_percent <= 100):
        sys.stderr.write('netem_relay: need delay_ms >= 0 and 0 <= loss_percent <= 100\n')
        return 2
    try:
        fd_a = open_tun(tun_a)
        fd_b = open_tun(tun_b)
    except OSError as e:
        sys.stderr.write(f'netem_relay: cannot create the TUN devices: {e}\n')
        return 1
    delay, loss = delay_ms / 1000.0, loss_percent / 100.0
    # the seeds do not depend on the device names, which callers make unique per run
    ways = [Direction(f'{tun_a}>{tun_b}', fd_a, fd_b, delay, loss, random.Random(f'{seed}/a>b')),
            Direction(f'{tun_b}>{tun_a}', fd_b, fd_a, delay, loss, random.Random(f'{seed}/b>a'))]
    by_src = {w.src: w for w in ways}

    def report(_signum=None, _frame=None):
        print('netem_relay: ' + '; '.join(w.counters() for w in ways), flush=True)

    def stop(_signum, _frame):
        raise Stopped

    signal.signal(signal.SIGUSR1, report)
    signal.signal(signal.SIGTERM, stop)
    signal.signal(signal.SIGINT, stop)
    print(f'netem_relay: ready: {tun_a} <-> {tun_b}, delay {delay_ms:g} ms, loss {loss_percent:g} %'
          f' each way, seed {seed}', flush=True)
    parent = os.getppid()
    next_parent_check = time.monotonic() + 1.0
    try:
        while True:
            if time.monotonic() >= next_parent_check:
                if os.getppid() != parent:
                    break
                next_parent_check = time.monotonic() + 1.0
            dues = [d for d in (w.next_due() for w in ways) if d is not None]
            timeout = max(0.0, min(dues) - time.monotonic()) if dues else 1.0
            readable, _, _ = select.select(list(by_src), [], [], timeout)
            for fd in readable:
                by_src[fd].read_some()
            for w in ways:
                w.write_due(time.monotonic())
    except Stopped:
        pass
    report()
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv))
