#!/usr/bin/python3
"""Measures the round-trip time and loss of a link with UDP datagrams (ping needs iputils-ping).

    tools/link_probe.py echo  <address> <port> <seconds>
    tools/link_probe.py probe <address> <port> <count> <interval_ms> [<min_rtt_ms> <max_loss_percent>]

`echo` (on one host) sends every datagram it receives back to its sender, for <seconds>.
`probe` (on the other host) first waits up to 10 s for the echo to answer, then sends <count>
numbered datagrams <interval_ms> apart, collects the echoes until all are back or 0.5 s after
the last one was sent, and prints one line: the round-trip times (min/median/max, ms) and how
many were lost. With the two optional limits it also checks them, so that a delay or a loss
that is not really there fails: exit 1 unless the median RTT is at least <min_rtt_ms> and the
loss is above 0 and below <max_loss_percent>. A limit given as "-" is not checked. Exit 2 when
the echo never answered.
"""
import socket
import statistics
import struct
import sys
import time

HELLO = b'hello'
PROBE = struct.Struct('!4sI')   # b'prob', sequence number
LINGER = 0.5                    # [s] waited for echoes after the last probe


def echo(address, port, seconds):
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.bind((address, port))
    end = time.monotonic() + seconds
    while (left := end - time.monotonic()) > 0:
        sock.settimeout(left)
        try:
            data, peer = sock.recvfrom(2048)
        except socket.timeout:
            break
        sock.sendto(data, peer)
    return 0


def probe(address, port, count, interval, min_rtt_ms, max_loss):
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.connect((address, port))
    # the echo may not be bound yet: an ICMP port unreachable shows as ConnectionRefusedError
    deadline = time.monotonic() + 10.0
    while True:
        try:
            sock.send(HELLO)
            sock.settimeout(0.1)
            if sock.recv(2048) == HELLO:
                break
        except (socket.timeout, ConnectionRefusedError):
            pass
        if time.monotonic() > deadline:
            print(f'no echo from {address}:{port} within 10 s')
            return 2
    sock.setblocking(False)
    sent, rtts = {}, {}
    start = time.monotonic()
    end = start + (count - 1) * interval + LINGER
    seq = 0
    while (now := time.monotonic()) < end and len(rtts) < count:
        if seq < count and now >= start + seq * interval:
            sent[seq] = now
            try:
                sock.send(PROBE.pack(b'prob', seq))
            except (BlockingIOError, ConnectionRefusedError):
                pass
            seq += 1
            continue
        next_send = start + seq * interval if seq < count else end
        sock.settimeout(max(0.0, min(next_send, end) - now))
        try:
            data = sock.recv(2048)
        except (socket.timeout, BlockingIOError, ConnectionRefusedError):
            continue
        if len(data) == PROBE.size:
            tag, n = PROBE.unpack(data)
            if tag == b'prob' and n in sent and n not in rtts:
                rtts[n] = time.monotonic() - sent[n]
    lost = count - len(rtts)
    loss = 100.0 * lost / count
    ms = sorted(1000.0 * r for r in rtts.values())
    line = (f'RTT min/median/max {ms[0]:.2f}/{statistics.median(ms):.2f}/{ms[-1]:.2f} ms'
            if ms else 'no echoes')
    line += f', loss {lost}/{count} ({loss:.1f} %)'
    ok = True
    if min_rtt_ms is not None:
        if not ms or statistics.median(ms) < min_rtt_ms:
            line += f'; median RTT below {min_rtt_ms:g} ms: the delay is not there'
            ok = False
    if max_loss is not None:
        if lost == 0:
            line += '; nothing lost: the loss is not there'
            ok = False
        elif loss >= max_loss:
            line += f'; loss not below {max_loss:g} %'
            ok = False
    print(line)
    return 0 if ok else 1


def main(argv):
    try:
        if len(argv) == 5 and argv[1] == 'echo':
            return echo(argv[2], int(argv[3]), float(argv[4]))
        if len(argv) in (6, 8) and argv[1] == 'probe':
            limits = [None if a == '-' else float(a) for a in argv[6:8]] or [None, None]
            return probe(argv[2], int(argv[3]), int(argv[4]), float(argv[5]) / 1000.0, *limits)
    except ValueError as e:
        sys.stderr.write(f'link_probe: bad argument: {e}\n')
        return 2
    sys.stderr.write(__doc__)
    return 2


if __name__ == '__main__':
    sys.exit(main(sys.argv))
