#!/usr/bin/env python3
"""A TCP relay that delays every byte by a fixed time in each direction, and
counts them: the network between two hosts, for the latency bench
(bench/latency/README.md). This machine's kernel has no netem queueing
discipline, so the delay is added in user space.

    delay_relay.py LISTEN_PORT TARGET_HOST TARGET_PORT ONE_WAY_DELAY_MS [--stats FILE]

Listens on 127.0.0.1:LISTEN_PORT; each connection is forwarded to
TARGET_HOST:TARGET_PORT. A chunk read at time t is written at t + delay, in
order (a link of that latency and unbounded bandwidth). Each direction has
a reading and a writing thread, and the writer sleeps with time.sleep
(clock_nanosleep: some 0.1 ms late at most; an event loop's millisecond
timers would add up to 1 ms to every hop). On SIGTERM or SIGINT it writes
{"bytes_up": ..., "bytes_down": ...} to FILE (up: towards the target).
"""
import json
import queue
import signal
import socket
import sys
import threading
import time

totals = {"bytes_up": 0, "bytes_down": 0}
lock = threading.Lock()


def forward(source, target, delay, key):
    pending = queue.Queue()

    def write():
        while True:
            due, data = pending.get()
            if data is None:
                break
            wait = due - time.monotonic()
            if wait > 0:
                time.sleep(wait)
            try:
                target.sendall(data)
            except OSError:
                break
        try:
            target.shutdown(socket.SHUT_WR)
        except OSError:
            pass

    writer = threading.Thread(target=write, daemon=True)
    writer.start()
    while True:
        try:
            data = source.recv(1 << 16)
        except OSError:
            data = b""
        if not data:
            break
        with lock:
            totals[key] += len(data)
        pending.put((time.monotonic() + delay, data))
    pending.put((0.0, None))
    writer.join()


def serve(connection, host, port, delay):
    upstream = socket.create_connection((host, port))
    for s in (connection, upstream):
        s.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
    threading.Thread(target=forward, args=(connection, upstream, delay, "bytes_up"), daemon=True).start()
    threading.Thread(target=forward, args=(upstream, connection, delay, "bytes_down"), daemon=True).start()


def main():
    listen_port, host, port, delay_ms = int(sys.argv[1]), sys.argv[2], int(sys.argv[3]), float(sys.argv[4])
    stats = sys.argv[sys.argv.index("--stats") + 1] if "--stats" in sys.argv else None

    def stop(*_):
        if stats:
            with lock, open(stats, "w") as f:
                json.dump(totals, f)
        sys.exit(0)

    signal.signal(signal.SIGTERM, stop)
    signal.signal(signal.SIGINT, stop)
    listener = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    listener.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    listener.bind(("127.0.0.1", listen_port))
    listener.listen()
    while True:
        connection, _ = listener.accept()
        serve(connection, host, port, delay_ms / 1000.0)


if __name__ == "__main__":
    main()
