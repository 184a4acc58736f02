#!/usr/bin/env python3
"""Tests of proto/python/rods_client.py against a scripted fake rodd (stdlib unittest)."""
import contextlib
import io
import json
import os
import socket
import sys
import tempfile
import threading
import time
import unittest

sys.path.insert(0, os.environ.get("RODS_PROTO_PYTHON_DIR",
                                  os.path.join(os.path.dirname(__file__), "..", "..", "proto",
                                               "python")))
import rods_client  # noqa: E402
from rods_client import ProtocolError, RodsClient, RpcError  # noqa: E402


def reply(request, result):
    return {"jsonrpc": "2.0", "id": request["id"], "result": {**result, "step": 10, "time": 0.5}}


def error(request_id, code, message, data=None):
    body = {"code": code, "message": message}
    if data is not None:
        body["data"] = data
    return {"jsonrpc": "2.0", "id": request_id, "error": body}


def note(step):
    return {"jsonrpc": "2.0", "method": "observables",
            "params": {"step": step, "time": step / 10, "dropped": 0, "Q": 0.9}}


class FakeRodd:
    """A scripted server on 127.0.0.1: one thread per connection, one reply per request line.
    It records every line it receives."""

    def __init__(self, token=None):
        self.token = token
        self.received = []
        self._listener = socket.create_server(("127.0.0.1", 0))
        self.port = self._listener.getsockname()[1]
        self._threads = []
        threading.Thread(target=self._accept, daemon=True).start()

    def close(self):
        self._listener.close()

    def _accept(self):
        while True:
            try:
                conn, _ = self._listener.accept()
            except OSError:
                return
            thread = threading.Thread(target=self._serve, args=(conn,), daemon=True)
            thread.start()

    def _serve(self, conn):
        with conn, conn.makefile("rb") as lines:
            authenticated = self.token is None
            for raw in lines:
                request = json.loads(raw)
                self.received.append(request)
                out = self._answer(request, authenticated)
                if request.get("method") == "auth" and "result" in out[-1]:
                    authenticated = True
                for message in out:
                    if message == "CLOSE":
                        return
                    data = message if isinstance(message, bytes) else (
                        json.dumps(message) + "\n").encode()
                    conn.sendall(data)

    def _answer(self, request, authenticated):
        method = request.get("method")
        params = request.get("params", {})
        if "id" not in request:
            return []  # a notification: never answered
        if not authenticated and method != "auth":
            return [error(request["id"], -32001, "authentication required"), "CLOSE"]
        if method == "auth":
            if params.get("token") == self.token:
                return [reply(request, {"authenticated": True, "required": True})]
            return [error(request["id"], -32001, "wrong token"), "CLOSE"]
        if method == "hello":
            return [reply(request, {"protocol_version": 1, "server": "fake"})]
        if method == "status":  # two notifications arrive before the reply
            return [note(1), note(2), reply(request, {"state": "running"})]
        if method == "subscribe":
            return [reply(request, {"interval": params["interval"]}), note(3), note(4)]
        if method == "slow":
            time.sleep(0.5)
            return [reply(request, {})]
        if method == "set":
            return [error(request["id"], -32005, "mu = -1 is out of range",
                          {"field": "value", "value": -1, "allowed": {"minimum": 0}})]
        if method == "garbage":
            return [b"this is not json\n"]
        if method == "both":
            return [{"jsonrpc": "2.0", "id": request["id"], "result": {}, "error": {}}]
        if method == "nan":
            return [b'{"jsonrpc":"2.0","id":' + str(request["id"]).encode() +
                    b',"result":{"Q":NaN}}\n']
        if method == "too_long":  # what rodd sends before closing: an error with id null
            return [error(None, -32009, "line too long"), "CLOSE"]
        if method == "hangup":
            return ["CLOSE"]
        if method == "echo":
            return [reply(request, {"params": params})]
        return [error(request["id"], -32601, f"unknown method {method!r}")]


class ClientTest(unittest.TestCase):
    def setUp(self):
        self.server = FakeRodd()
        self.addCleanup(self.server.close)

    def connect(self, **kwargs):
        client = RodsClient("127.0.0.1", self.server.port, timeout=5, **kwargs)
        self.addCleanup(client.close)
        return client

    def test_connect_sends_hello_first(self):
        client = self.connect()
        self.assertEqual(client.server["protocol_version"], 1)
        first = self.server.received[0]
        self.assertEqual(first["method"], "hello")
        self.assertEqual(first["params"]["protocol_version"], rods_client.PROTOCOL_VERSION)
        self.assertEqual(first["jsonrpc"], "2.0")

    def test_call_returns_the_result_and_numbers_requests(self):
        client = self.connect()
        result = client.call("echo", name="mu", value=0.35)
        self.assertEqual(result["params"], {"name": "mu", "value": 0.35})
        self.assertEqual(result["step"], 10)
        client.call("echo")
        ids = [r["id"] for r in self.server.received]
        self.assertEqual(ids, sorted(set(ids)))
        self.assertNotIn("params", self.server.received[-1])  # no params: none sent

    def test_error_reply_raises_with_code_message_and_data(self):
        client = self.connect()
        with self.assertRaises(RpcError) as caught:
            client.call("set", name="mu", value=-1)
        self.assertEqual(caught.exception.code, -32005)
        self.assertEqual(caught.exception.name, "out_of_range")
        self.assertEqual(caught.exception.data["field"], "value")
        self.assertIn("out of range", str(caught.exception))
        self.assertIn("-32005", str(caught.exception))
        client.call("echo")  # the session goes on

    def test_notifications_that_arrive_during_a_call_are_kept_in_order(self):
        client = self.connect()
        self.assertEqual(client.call("status")["state"], "running")
        client.call("subscribe", interval=1.0)
        steps = [params["step"] for params in client.notifications(timeout=0.5)]
        self.assertEqual(steps, [1, 2, 3, 4])

    def test_notifications_end_after_the_timeout(self):
        client = self.connect()
        started = time.monotonic()
        self.assertEqual(list(client.notifications(timeout=0.2)), [])
        self.assertLess(time.monotonic() - started, 2.0)
        self.assertIsNone(client.next_notification(timeout=0.05))

    def test_a_slow_reply_times_out_and_is_dropped_when_it_comes(self):
        client = self.connect()
        with self.assertRaises(TimeoutError):
            client.call("slow", _timeout=0.1)
        time.sleep(0.6)
        self.assertEqual(client.call("echo", x=1)["params"], {"x": 1})  # late reply skipped
        self.assertEqual(client.call("slow", _timeout=None)["step"], 10)

    def test_malformed_replies_raise_protocol_error(self):
        for method in ("garbage", "both", "nan"):
            client = self.connect()
            with self.assertRaises(ProtocolError, msg=method):
                client.call(method)

    def test_connection_level_error_with_null_id(self):
        client = self.connect()
        with self.assertRaises(RpcError) as caught:
            client.call("too_long")
        self.assertEqual(caught.exception.code, -32009)
        self.assertIsNone(caught.exception.id)

    def test_a_closed_connection_is_a_protocol_error(self):
        client = self.connect()
        with self.assertRaises(ProtocolError):
            client.call("hangup")
        with self.assertRaises(ProtocolError):
            client.call("echo")

    def test_non_finite_numbers_are_refused_before_sending(self):
        client = self.connect()
        sent = len(self.server.received)
        with self.assertRaises(ValueError):
            client.call("set", name="mu", value=float("nan"))
        with self.assertRaises(ValueError):
            client.call("set", name="mu", value=float("inf"))
        client.call("echo")
        self.assertEqual(len(self.server.received), sent + 1)

    def test_notify_sends_no_id_and_waits_for_nothing(self):
        client = self.connect()
        client.notify("pause")
        client.call("echo")
        paused = [r for r in self.server.received if r.get("method") == "pause"]
        self.assertEqual(len(paused), 1)
        self.assertNotIn("id", paused[0])


class EndpointAndAuthTest(unittest.TestCase):
    def setUp(self):
        self.server = FakeRodd(token="s3cret")
        self.addCleanup(self.server.close)
        self.dir = tempfile.TemporaryDirectory()
        self.addCleanup(self.dir.cleanup)

    def write(self, name, text):
        path = os.path.join(self.dir.name, name)
        with open(path, "w") as f:
            f.write(text)
        return path

    def test_token_file_sends_auth_before_anything_else(self):
        token = self.write("token", "s3cret\n")
        endpoint = self.write("endpoint.json", json.dumps(
            {"host": "127.0.0.1", "port": self.server.port, "pid": 1}))
        with RodsClient.from_endpoint(endpoint, token_file=token, timeout=5) as client:
            self.assertEqual(client.call("echo", a=1)["params"], {"a": 1})
        self.assertEqual([r["method"] for r in self.server.received[:2]], ["auth", "hello"])
        self.assertEqual(self.server.received[0]["params"], {"token": "s3cret"})

    def test_without_auth_the_server_refuses(self):
        endpoint = self.write("endpoint.json", json.dumps(
            {"host": "127.0.0.1", "port": self.server.port, "pid": 1}))
        with self.assertRaises(RpcError) as caught:
            RodsClient.from_endpoint(endpoint, timeout=5)  # loopback: no token file is sent
        self.assertEqual(caught.exception.code, -32001)

    def test_wrong_token(self):
        with self.assertRaises(RpcError) as caught:
            RodsClient("127.0.0.1", self.server.port, token="guess", timeout=5)
        self.assertEqual(caught.exception.code, -32001)

    def test_a_bad_endpoint_file_says_what_it_should_hold(self):
        endpoint = self.write("endpoint.json", json.dumps({"port": 1}))
        with self.assertRaises(rods_client.RodsError) as caught:
            RodsClient.from_endpoint(endpoint)
        self.assertIn("host", str(caught.exception))


class CommandLineTest(unittest.TestCase):
    def setUp(self):
        self.server = FakeRodd()
        self.addCleanup(self.server.close)

    def run_main(self, *args):
        out, err = io.StringIO(), io.StringIO()
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            code = rods_client.main(["--port", str(self.server.port), "--timeout", "5", *args])
        return code, out.getvalue(), err.getvalue()

    def test_prints_the_result_as_json(self):
        code, out, _ = self.run_main("echo", "name=mu", "value=0.35", "flag=true", "label=abc")
        self.assertEqual(code, 0)
        self.assertEqual(json.loads(out)["params"],
                         {"name": "mu", "value": 0.35, "flag": True, "label": "abc"})

    def test_error_reply_exits_1_with_the_message(self):
        code, _, err = self.run_main("set", "name=mu", "value=-1")
        self.assertEqual(code, 1)
        self.assertIn("out of range", err)
        self.assertIn('"field": "value"', err)

    def test_malformed_reply_exits_76(self):
        code, _, err = self.run_main("garbage")
        self.assertEqual(code, rods_client.EXIT_PROTOCOL_ERROR)
        self.assertEqual(code, 76)
        self.assertIn("protocol error", err)


if __name__ == "__main__":
    unittest.main()
