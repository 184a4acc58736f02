#!/usr/bin/env python3
"""A client for rodd, the rods simulation daemon, using only the Python 3 standard library.

It speaks the protocol of proto/PROTOCOL.md: JSON-RPC 2.0, one JSON object per line over TCP.

    from rods_client import RodsClient, RpcError
    with RodsClient.from_endpoint("run/endpoint.json") as rods:
        print(rods.call("status")["Q"])
        rods.call("set", name="mu", value=0.35)
        try:
            rods.call("set", name="mu", value=-1)
        except RpcError as error:
            print(error.code, error.message, error.data)     # -32005 ...

Or from a shell:  python3 rods_client.py --endpoint run/endpoint.json set name=mu value=0.35
"""

import argparse
import collections
import ipaddress
import json
import os
import socket
import sys
import time

PROTOCOL_VERSION = 1
# Replies are not bounded by the 65536-byte request limit (a field query can be megabytes);
# PROTOCOL.md asks clients to accept at least 64 MiB.
MAX_REPLY_BYTES = 64 << 20
EXIT_PROTOCOL_ERROR = 76  # EX_PROTOCOL, as rodctl

ERROR_NAMES = {
    -32700: "parse_error", -32600: "invalid_request", -32601: "method_not_found",
    -32602: "invalid_params", -32603: "internal_error", -32000: "shutting_down",
    -32001: "unauthorized", -32002: "incompatible_version", -32003: "not_settable",
    -32004: "unknown_parameter", -32005: "out_of_range", -32006: "schedule_conflict",
    -32007: "checkpoint_failed", -32008: "simulation_stopped", -32009: "line_too_long",
    -32010: "too_many_clients", -32011: "idle_timeout", -32012: "not_available",
}


class RodsError(Exception):
    """Base class of the errors this module raises."""


class RpcError(RodsError):
    """The server refused a request: an error reply, with its code, message and data."""

    def __init__(self, code, message, data=None, id=None):
        super().__init__(f"[{code} {ERROR_NAMES.get(code, 'error')}] {message}")
        self.code = code
        self.message = message
        self.data = data if data is not None else {}
        self.id = id

    @property
    def name(self):
        return ERROR_NAMES.get(self.code, "unknown")


class ProtocolError(RodsError):
    """The server sent something that is not a valid protocol message, or closed the connection
    in the middle of a request. rodctl exits 76 (EX_PROTOCOL) on this."""


def read_endpoint(path):
    """(host, port) from an endpoint file {"host": ..., "port": ..., "pid": ...}."""
    with open(path, encoding="utf-8") as f:
        endpoint = json.load(f)
    try:
        return str(endpoint["host"]), int(endpoint["port"])
    except (KeyError, TypeError, ValueError) as error:
        raise RodsError(f"{path}: an endpoint file holds {{\"host\": ..., \"port\": ...}}; "
                        f"got {endpoint!r}") from error


def _is_loopback(host):
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return host == "localhost"


def _refuse_constant(name):
    raise ProtocolError(f"the server sent {name}, which is not JSON")


class RodsClient:
    """One connection (session) to rodd.

    Requests are answered in order, one at a time (PROTOCOL.md, "Sessions"); notifications that
    arrive while waiting for a reply are kept and handed out by notifications().
    """

    def __init__(self, host="127.0.0.1", port=None, *, token=None, token_file=None,
                 timeout=30.0, hello=True, client_name="rods_client.py"):
        """Connects; authenticates when a token (or token file) is given; sends hello.

        timeout: seconds to wait for each reply (None waits for ever); a call may override it.
        """
        if port is None:
            raise ValueError("port is required (or use RodsClient.from_endpoint)")
        self.timeout = timeout
        self.server = None  # the hello result
        self._buffer = bytearray()
        self._notifications = collections.deque()
        self._next_id = 1
        self._abandoned = set()  # ids of requests whose call timed out
        self._sock = socket.create_connection((host, int(port)), timeout=timeout)
        try:
            if token is None and token_file is not None:
                with open(token_file, encoding="utf-8") as f:
                    token = f.read().strip()
            if token is not None:
                self.call("auth", token=token)
            if hello:
                self.server = self.call("hello", protocol_version=PROTOCOL_VERSION,
                                        client=client_name)
        except BaseException:
            self.close()
            raise

    @classmethod
    def from_endpoint(cls, path, **kwargs):
        """Connects to the server an endpoint file names. For a non-loopback host, the token file
        beside it (<data-dir>/token) is used unless token or token_file is given."""
        host, port = read_endpoint(path)
        beside = os.path.join(os.path.dirname(os.path.abspath(path)), "token")
        if ("token" not in kwargs and "token_file" not in kwargs and not _is_loopback(host)
                and os.path.exists(beside)):
            kwargs["token_file"] = beside
        return cls(host, port, **kwargs)

    # ---- requests --------------------------------------------------------------------------

    def call(self, method, _timeout=..., **params):
        """Sends one request and returns its result (a dict with at least step and time).

        Raises RpcError for an error reply, TimeoutError when no reply came within the timeout
        (_timeout overrides the client's; None waits for ever), ProtocolError for a malformed
        reply or a closed connection, ValueError for params that are not JSON (NaN, Infinity).
        """
        request_id = self._next_id
        self._next_id += 1
        request = {"jsonrpc": "2.0", "id": request_id, "method": method}
        if params:
            request["params"] = params
        self._send(request)
        deadline = self._deadline(self.timeout if _timeout is ... else _timeout)
        while True:
            try:
                message = self._read_message(deadline)
            except TimeoutError:
                self._abandoned.add(request_id)  # its late reply is dropped when it comes
                raise
            if "method" in message:
                self._notifications.append(message)
                continue
            reply_id = message["id"]
            if reply_id in self._abandoned:
                self._abandoned.discard(reply_id)  # the late reply of a call that timed out
                continue
            if "error" in message and reply_id in (request_id, None):
                # id null: a connection-level error (line too long, idle timeout, too many
                # clients) or an error about a request the server could not read.
                error = message["error"]
                raise RpcError(error["code"], error["message"], error.get("data"), reply_id)
            if "result" in message and reply_id == request_id:
                return message["result"]
            raise ProtocolError(f"reply to id {reply_id!r} while waiting for {request_id}")

    def notify(self, method, **params):
        """Sends a JSON-RPC notification: the server acts on it and never replies."""
        message = {"jsonrpc": "2.0", "method": method}
        if params:
            message["params"] = params
        self._send(message)

    # ---- notifications ---------------------------------------------------------------------

    def next_notification(self, timeout=None):
        """The params of the next notification (a dict with step, time, ...), waiting up to
        timeout seconds (None: for ever); None when none came in time."""
        if self._notifications:
            return self._notifications.popleft()["params"]
        try:
            message = self._read_message(self._deadline(timeout))
        except TimeoutError:
            return None
        if "method" not in message:
            raise ProtocolError(f"a reply with id {message.get('id')!r} that nothing asked for")
        return message["params"]

    def notifications(self, timeout=None):
        """Iterates over notification params as they arrive; the iteration ends when none came
        for timeout seconds (None: never) or the server closed the connection."""
        while True:
            try:
                params = self.next_notification(timeout)
            except ProtocolError:
                if self._sock is None:  # the server closed the connection
                    return
                raise
            if params is None:
                return
            yield params

    # ---- connection ------------------------------------------------------------------------

    def close(self):
        if self._sock is not None:
            try:
                self._sock.close()
            finally:
                self._sock = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    # ---- framing ---------------------------------------------------------------------------

    @staticmethod
    def _deadline(timeout):
        return None if timeout is None else time.monotonic() + timeout

    def _send(self, message):
        if self._sock is None:
            raise ProtocolError("the connection is closed")
        try:
            line = json.dumps(message, separators=(",", ":"), ensure_ascii=False,
                              allow_nan=False)
        except ValueError as error:
            raise ValueError("the protocol accepts only finite numbers: "
                             "NaN and Infinity cannot be sent") from error
        self._sock.sendall(line.encode("utf-8") + b"\n")

    def _read_line(self, deadline):
        while True:
            newline = self._buffer.find(b"\n")
            if newline >= 0:
                line = bytes(self._buffer[:newline])
                del self._buffer[:newline + 1]
                return line
            if len(self._buffer) > MAX_REPLY_BYTES:
                raise ProtocolError(f"a line from the server exceeds {MAX_REPLY_BYTES} bytes")
            if self._sock is None:
                raise ProtocolError("the connection is closed")
            if deadline is None:
                self._sock.settimeout(None)
            else:
                remaining = deadline - time.monotonic()
                if remaining <= 0:
                    raise TimeoutError("no reply from the server in time")
                self._sock.settimeout(remaining)
            try:
                chunk = self._sock.recv(1 << 16)
            except socket.timeout as error:
                raise TimeoutError("no reply from the server in time") from error
            if not chunk:
                self.close()
                raise ProtocolError("the server closed the connection")
            self._buffer += chunk

    def _read_message(self, deadline):
        while True:
            line = self._read_line(deadline).rstrip(b"\r")
            if line.strip(b" \t"):
                break
        try:
            message = json.loads(line.decode("utf-8"), parse_constant=_refuse_constant)
        except (UnicodeDecodeError, json.JSONDecodeError) as error:
            raise ProtocolError(f"malformed message from the server: {error}: "
                                f"{line[:200]!r}") from error
        if not isinstance(message, dict) or message.get("jsonrpc") != "2.0":
            raise ProtocolError(f"not a JSON-RPC 2.0 message: {line[:200]!r}")
        if "method" in message:
            if "id" in message or not isinstance(message.get("params", {}), dict):
                raise ProtocolError(f"malformed notification: {line[:200]!r}")
            message.setdefault("params", {})
            return message
        if "id" not in message or (("result" in message) == ("error" in message)):
            raise ProtocolError(f"a reply needs an id and exactly one of result or error: "
                                f"{line[:200]!r}")
        reply_id = message["id"]
        if isinstance(reply_id, bool) or not (reply_id is None or isinstance(reply_id, (int, str))):
            raise ProtocolError(f"a reply id must be an integer, a string or null: {line[:200]!r}")
        if "error" in message:
            error = message["error"]
            if (not isinstance(error, dict) or not isinstance(error.get("code"), int)
                    or not isinstance(error.get("message"), str)):
                raise ProtocolError(f"malformed error object: {line[:200]!r}")
        return message


# ---- command line ------------------------------------------------------------------------------

def _parse_param(text):
    """name=value; value is read as JSON when it parses (0.35, true, [1,2]), else as a string."""
    name, sep, value = text.partition("=")
    if not sep or not name:
        raise argparse.ArgumentTypeError(f"expected name=value, got {text!r}")
    try:
        return name, json.loads(value)
    except json.JSONDecodeError:
        return name, value


def main(argv=None):
    parser = argparse.ArgumentParser(
        description="Send one request to rodd and print its result as JSON.",
        epilog="example: rods_client.py --endpoint run/endpoint.json set name=mu value=0.35")
    where = parser.add_mutually_exclusive_group(required=True)
    where.add_argument("--endpoint", help="endpoint file written by rodd (host, port)")
    where.add_argument("--port", type=int, help="port (with --host)")
    parser.add_argument("--host", default="127.0.0.1")
    parser.add_argument("--token-file", help="token file, for a non-loopback server")
    parser.add_argument("--timeout", type=float, default=30.0,
                        help="seconds to wait for the reply (0: for ever)")
    parser.add_argument("--follow", action="store_true",
                        help="after the reply, print notifications as JSON lines until Ctrl-C")
    parser.add_argument("method")
    parser.add_argument("params", nargs="*", type=_parse_param, metavar="name=value")
    args = parser.parse_args(argv)
    timeout = None if args.timeout == 0 else args.timeout
    options = {"timeout": timeout}
    if args.token_file:
        options["token_file"] = args.token_file
    try:
        if args.endpoint:
            client = RodsClient.from_endpoint(args.endpoint, **options)
        else:
            client = RodsClient(args.host, args.port, **options)
        with client:
            print(json.dumps(client.call(args.method, **dict(args.params)), indent=2))
            if args.follow:
                for params in client.notifications():
                    print(json.dumps(params), flush=True)
    except RpcError as error:
        print(f"rods_client: {error}", file=sys.stderr)
        if error.data:
            print(f"rods_client: data: {json.dumps(error.data)}", file=sys.stderr)
        return 1
    except ProtocolError as error:
        print(f"rods_client: protocol error: {error}", file=sys.stderr)
        return EXIT_PROTOCOL_ERROR
    except (OSError, TimeoutError, RodsError) as error:
        print(f"rods_client: {error}", file=sys.stderr)
        return 69  # EX_UNAVAILABLE
    except KeyboardInterrupt:
        return 130
    return 0


if __name__ == "__main__":
    sys.exit(main())
