"""The Studio's gate for serving beyond this machine: a secret token in the address.

viser 1.1 has no hook to check a request before it serves its page and its websocket, so beyond
loopback the Studio's viser server listens on loopback only, and this gate listens on the
public address in front of it. The gate passes on a request (the page, or the websocket the page
opens) only when its path starts with the token, ``http://host:port/<token>/``; anything else
gets ``403 Forbidden`` and never reaches viser. The page's websocket address is the page's own
address, so a browser that has the link needs nothing more.
"""

from __future__ import annotations

import asyncio
import hmac
import http
import secrets
import threading
import urllib.error
import urllib.request
from typing import Any

REFUSED = b"handloom Studio: this address needs the link printed when the Studio started.\n"
MAX_MESSAGE = 50 * 1024 * 1024  # as viser allows: a large scene is one message


def new_token() -> str:
    return secrets.token_urlsafe(24)


def is_loopback(host: str) -> bool:
    """Whether an address to serve on reaches only this machine."""
    import ipaddress

    if host in ("localhost", "localhost."):
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


class TokenGate:
    """Serve ``host:port`` in front of a loopback viser server on ``inner_port``, for requests
    whose path starts with ``/<token>``."""

    def __init__(self, host: str, port: int, inner_port: int, token: str) -> None:
        self.host, self.inner_port, self.token = host, inner_port, token
        self.port = port
        self._loop = asyncio.new_event_loop()
        self._stop: asyncio.Event | None = None
        ready = threading.Event()
        self._failed: BaseException | None = None
        self._thread = threading.Thread(target=self._run, args=(port, ready), daemon=True)
        self._thread.start()
        ready.wait()
        if self._failed is not None:
            raise self._failed

    # -- the request check --------------------------------------------------------------------

    def inner_path(self, path: str) -> str | None:
        """The path to ask viser for, or None if ``path`` does not carry the token."""
        path = path.partition("?")[0]
        first, _, rest = path.lstrip("/").partition("/")
        if not hmac.compare_digest(first.encode(), self.token.encode()):
            return None
        return "/" + rest

    async def _check(self, connection: Any, request: Any) -> Any:
        from websockets.datastructures import Headers
        from websockets.http11 import Response

        inner = self.inner_path(request.path)
        if inner is None:
            return Response(http.HTTPStatus.FORBIDDEN, "Forbidden",
                            Headers({"Content-Type": "text/plain; charset=utf-8",
                                     "Content-Length": str(len(REFUSED))}), REFUSED)  # fmt: skip
        if request.headers.get("Upgrade", "").lower() == "websocket":
            return None  # the handshake goes on: the websocket is passed through
        status, headers, body = await asyncio.to_thread(
            self._fetch, inner, request.headers.get("Accept-Encoding", "")
        )
        return Response(status, http.HTTPStatus(status).phrase, Headers(headers), body)

    def _fetch(self, path: str, encoding: str) -> tuple[int, dict[str, str], bytes]:
        """The page (or file) as viser serves it on loopback."""
        url = f"http://127.0.0.1:{self.inner_port}{path}"
        ask = urllib.request.Request(url, headers={"Accept-Encoding": encoding})
        try:
            with urllib.request.urlopen(ask, timeout=30) as answer:
                body = answer.read()
                status = answer.status
                kept = ("Content-Type", "Content-Encoding")
                headers = {k: answer.headers[k] for k in kept if answer.headers[k]}
        except urllib.error.HTTPError as error:
            body, status, headers = error.read(), error.code, {}
        headers["Content-Length"] = str(len(body))
        return status, headers, body

    # -- passing the websocket through ----------------------------------------------------------

    async def _relay(self, outer: Any) -> None:
        from websockets.asyncio.client import connect
        from websockets.exceptions import ConnectionClosed
        from websockets.typing import Subprotocol

        protocols = [Subprotocol(outer.subprotocol)] if outer.subprotocol else None
        async with connect(f"ws://127.0.0.1:{self.inner_port}/", subprotocols=protocols,
                           max_size=MAX_MESSAGE, compression=None) as inner:  # fmt: skip

            async def pump(source: Any, sink: Any) -> None:
                try:
                    async for message in source:
                        await sink.send(message)
                except ConnectionClosed:
                    pass
                finally:
                    await sink.close()

            await asyncio.gather(pump(outer, inner), pump(inner, outer))

    def _run(self, port: int, ready: threading.Event) -> None:
        from websockets.asyncio.server import serve

        asyncio.set_event_loop(self._loop)

        async def main() -> None:
            self._stop = asyncio.Event()
            for attempt in range(port, port + 100):  # a taken port: the next one, as viser does
                try:
                    server = await serve(
                        self._relay, self.host, attempt, process_request=self._check,
                        max_size=MAX_MESSAGE, compression=None,
                        select_subprotocol=lambda _c, offered: next(iter(offered), None),
                    )  # fmt: skip
                    break
                except OSError as error:
                    self._failed = error
            else:
                ready.set()
                return
            self._failed = None
            self.port = int(server.sockets[0].getsockname()[1])
            ready.set()
            async with server:
                await self._stop.wait()

        self._loop.run_until_complete(main())

    def stop(self) -> None:
        stop = self._stop
        if stop is not None and self._loop.is_running():
            self._loop.call_soon_threadsafe(stop.set)
        self._thread.join(timeout=5)
