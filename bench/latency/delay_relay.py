#!/usr/bin/env python3
"""A TCP relay that adds a fixed one-way delay in each direction, to stand
in for a network between hosts (bench/latency/README.md). This machine's
kernel has no netem queueing discipline, so the delay is added in user space.

    delay_relay.py --listen 127.0.0.1:6001 --to 127.0.0.1:6000 --delay-ms 1

Every connection accepted on --listen is forwarded to --to; each chunk read
from one side is written to the other --delay-ms after it arrived, in
order, so the relay delays the traffic without limiting its rate (a long
fat pipe, not a slow one). Each direction has a reading and a writing
thread, and the writer waits with time.sleep (clock_nanosleep: about 0.1 ms
late at most; an event loop's epoll timeout is rounded up to whole
milliseconds, which would turn a 0.1 ms delay into 1 ms). Prints
"@listening HOST:PORT" once ready; on SIGTERM or SIGINT prints
"@bytes UP DOWN" (client to server, server to client, over all
connections) and exits 0.
"""
import argparse
import queue
import signal
import socket
import sys
import threading
import time

totals = {"up": 0, "down": 0}
lock = threading.Lock()


def address(text):
    host, _, port = text.rpartition(":")
    return host, int(port)


def pump(source, target, delay, direction):
    """Copies source to target, each chunk `delay` s after it was read."""
    pending = queue.Queue()

    def write():
        while True:
            due, chunk = pending.get()
            wait = due - time.monotonic()
            if wait > 0:
                time.sleep(wait)
            if not chunk:
                break
            try:
                target.sendall(chunk)
            except OSError:
                break
            with lock:
                totals[direction] += len(chunk)
        try:
            target.shutdown(socket.SHUT_WR)
        except OSError:
            pass

    writer = threading.Thread(target=write, daemon=True)
    writer.start()
    while True:
        try:
            chunk = source.recv(1 << 16)
        except OSError:
            chunk = b""
        pending.put((time.monotonic() + delay, chunk))
        if not chunk:
            break
    writer.join()


def relay(client, to, delay):
    try:
        server = socket.create_connection(to)
    except OSError:
        client.close()
        return
    for s in (client, server):
        s.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
    threading.Thread(target=pump, args=(client, server, delay, "up"), daemon=True).start()
    threading.Thread(target=pump, args=(server, client, delay, "down"), daemon=True).start()


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--listen", required=True, type=address, help="HOST:PORT to accept connections on")
    parser.add_argument("--to", required=True, type=address, help="HOST:PORT to forward them to")
    parser.add_argument("--delay-ms", required=True, type=float, help="one-way delay added in each direction, ms")
    args = parser.parse_args()

    def stop(*_):
        with lock:
            print("@bytes %d %d" % (totals["up"], totals["down"]), flush=True)
        sys.exit(0)

    signal.signal(signal.SIGTERM, stop)
    signal.signal(signal.SIGINT, stop)
    listener = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    listener.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    listener.bind(args.listen)
    listener.listen()
    host, port = listener.getsockname()[:2]
    print("@listening %s:%d" % (host, port), flush=True)
    while True:
        client, _ = listener.accept()
        relay(client, args.to, args.delay_ms / 1000.0)


if __name__ == "__main__":
    main()
