"""``leaffab serve``: a local web page to design a gripper and download its cut files."""

from __future__ import annotations

import signal
import sys

from leaffab.commands import common

HELP = "design a gripper in the browser: live crease pattern, laser layers, energy landscape and trigger height"

LOOPBACK = ("127.0.0.1", "localhost", "::1")


def register(sub) -> None:
    p = sub.add_parser(
        "serve", help=HELP,
        description=HELP + ". Starts a local web app and prints its URL; Ctrl-C stops it. Needs the web "
        "extra: pip install 'leaffab[web]'.")
    common.add_design_argument(p, optional=True)
    p.add_argument("--port", type=int, default=8014, metavar="N", help="TCP port (default 8014; 0: any free port)")
    p.add_argument("--host", default="127.0.0.1",
                   help="address to listen on (default 127.0.0.1, this computer only; another address lets other "
                   "machines on that network use the page)")
    p.add_argument("--open", action="store_true", help="open the page in the default web browser")
    p.set_defaults(run=run)


def run(args) -> int:
    from leaffab.errors import LeaffabError
    from leaffab.web.server import require_web

    require_web()
    if not 0 <= args.port <= 65535:
        raise LeaffabError(f"--port {args.port}: expected a TCP port in 0..65535")
    from leaffab.web.app import create_app
    from leaffab.web.server import bind, serve_forever, url_of

    loopback = args.host in LOOPBACK
    hosts = ("127.0.0.1", "localhost", "[::1]") if loopback else ("*",)
    app = create_app(common.design_path(args), allowed_hosts=hosts)
    sock = bind(args.host, args.port)
    url = url_of(sock)
    if not loopback:
        print(f"leaffab: warning: --host {args.host}: the page is reachable from other machines on that network, "
              "without a password", file=sys.stderr)
    print(f"leaffab serve: {url}  (Ctrl-C stops it)", flush=True)
    if args.open:
        import webbrowser

        webbrowser.open(url.replace("0.0.0.0", "127.0.0.1"))
    from leaffab.errors import Interrupted

    try:
        serve_forever(app, sock)
    except (KeyboardInterrupt, Interrupted) as exc:  # uvicorn stopped on the signal, then raised it again
        name = "SIGINT" if isinstance(exc, KeyboardInterrupt) else signal.Signals(exc.signum).name
        print(f"leaffab serve: stopped ({name})", file=sys.stderr)
    return 0
