#!/usr/bin/env python3
"""A TCP relay that adds a fixed one-way delay in each direction, to stand
in for a network between hosts (bench/latency/README.md).

    delay_relay.py --listen 127.0.0.1:6001 --to 127.0.0.1:6000 --delay-ms 1

Every connection accepted on --listen is forwarded to --to; each chunk read
from one side is written to the other --delay-ms after it arrived, in
order, so the relay delays the traffic without limiting its rate (a long
fat pipe, not a slow one). Prints "@listening HOST:PORT" once ready; on
SIGTERM or SIGINT prints "@bytes UP DOWN" (client to server, server to
client, over all connections) and exits 0.
"""
import argparse
import asyncio
import signal
import socket
import sys
import time

totals = {"up": 0, "down": 0}


def address(text):
    host, _, port = text.rpartition(":")
    return host, int(port)


async def pump(reader, writer, delay, direction):
    """Copies reader to writer, each chunk `delay` s after it was read."""
    queue = asyncio.Queue()

    async def read():
        while True:
            chunk = await reader.read(1 << 16)
            queue.put_nowait((time.monotonic() + delay, chunk))
            if not chunk:
                return

    async def write():
        while True:
            due, chunk = await queue.get()
            wait = due - time.monotonic()
            if wait > 0:
                await asyncio.sleep(wait)
            if not chunk:
                writer.close()
                return
            writer.write(chunk)
            totals[direction] += len(chunk)
            await writer.drain()

    try:
        await asyncio.gather(read(), write())
    except (ConnectionError, OSError):
        writer.close()


def no_delay(writer):
    sock = writer.get_extra_info("socket")
    if sock is not None:
        sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)


async def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--listen", required=True, type=address, help="HOST:PORT to accept connections on")
    parser.add_argument("--to", required=True, type=address, help="HOST:PORT to forward them to")
    parser.add_argument("--delay-ms", required=True, type=float, help="one-way delay added in each direction, ms")
    args = parser.parse_args()
    delay = args.delay_ms / 1000.0

    async def relay(client_reader, client_writer):
        try:
            server_reader, server_writer = await asyncio.open_connection(*args.to)
        except OSError:
            client_writer.close()
            return
        no_delay(client_writer)
        no_delay(server_writer)
        await asyncio.gather(pump(client_reader, server_writer, delay, "up"),
                             pump(server_reader, client_writer, delay, "down"))

    server = await asyncio.start_server(relay, *args.listen)
    host, port = server.sockets[0].getsockname()[:2]
    print("@listening %s:%d" % (host, port), flush=True)
    stop = asyncio.Event()
    loop = asyncio.get_running_loop()
    for sig in (signal.SIGTERM, signal.SIGINT):
        loop.add_signal_handler(sig, stop.set)
    await stop.wait()
    server.close()
    print("@bytes %d %d" % (totals["up"], totals["down"]), flush=True)


if __name__ == "__main__":
    asyncio.run(main())
    sys.exit(0)
