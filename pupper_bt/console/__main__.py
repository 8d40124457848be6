"""``python -m pupper_bt.console``: serve the web console and print the URL to open.

    python -m pupper_bt.console --backend sim           # http://127.0.0.1:8080/
    python -m pupper_bt.console --host 0.0.0.0          # for a phone: prints a URL with ?token=

Exit codes: 0 stopped with Ctrl+C (the robot was stopped first); 2 bad usage or environment.
"""

from __future__ import annotations

import argparse
import logging
import secrets
import socket
import sys
from pathlib import Path
from typing import Any

from ..backends import BACKENDS, make_backend
from ..clock import MonotonicClock
from ..commands import load_config
from ..errors import PupperError
from ..karel import KarelPupper
from ..parsers import PARSERS, make_parser
from ..pipeline import Pipeline
from .robot import LockedBackend
from .session import ConsoleSession

__all__ = ["main", "build_arg_parser", "needs_token", "server_config"]

log = logging.getLogger("pupper_bt")

#: Hosts that only this machine can reach, and that need no token. Anything else, including
#: other 127.x addresses, is treated as reachable from outside: asking too often is the safe error.
LOCAL_HOSTS = ("127.0.0.1", "localhost", "::1")


def needs_token(host: str) -> bool:
    """True when serving on ``host`` must require the printed token."""
    return host.strip().lower() not in LOCAL_HOSTS


def build_arg_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="python -m pupper_bt.console",
        description="A web page to command Pupper by text or voice, watch it move, and stop it.",
        epilog="example: python -m pupper_bt.console --backend sim, then open the printed URL",
    )
    p.add_argument("--backend", choices=BACKENDS, default="sim",
                   help="sim (default) simulates in-process; ros2 publishes to a robot or the ROS 2 simulator; mock prints")
    p.add_argument("--parser", choices=PARSERS, default="auto",
                   help="auto (default): the offline rule parser; only a request it cannot verify "
                        "goes to Ollama at OLLAMA_URL, if reachable")
    p.add_argument("--host", default="127.0.0.1",
                   help="address to listen on (default 127.0.0.1; any other needs the printed token)")
    p.add_argument("--port", type=int, default=8080, help="port (default 8080; 0 picks a free one)")
    p.add_argument("--token", help="the token to require (default: a random one when --host is not 127.0.0.1)")
    p.add_argument("--config", metavar="FILE", type=Path, help="a commands_config.json to use instead of the packaged one")
    p.add_argument("--model", help="language model name (default: $OLLAMA_MODEL or $OPENAI_MODEL)")
    p.add_argument("--llm-url", dest="url", help="language model server URL")
    p.add_argument("--whisper-model", metavar="PATH_OR_NAME", help="faster-whisper model (default: bundled tiny.en)")
    p.add_argument("--no-voice", action="store_true", help="no push-to-talk (no speech recognition)")
    p.add_argument("--namespace", default="", help="ROS 2 namespace of the robot (ros2 backend)")
    p.add_argument("--history", metavar="FILE", type=Path, help="utterance log (default: $PUPPER_BT_HISTORY or ~/.local/state/pupper_bt/history.jsonl)")
    p.add_argument("--no-history", action="store_true", help="do not append to the utterance log")
    p.add_argument("-v", "--verbose", action="count", default=0, help="log more (-vv for debug)")
    return p


def _parser(args: argparse.Namespace, config) -> tuple[Any, str]:
    options = {k: v for k, v in (("model", args.model), ("url", args.url)) if v is not None}
    parser = make_parser(args.parser, config=config, **options)
    if args.parser == "auto":  # the cascade: rules first, a model only for unverified requests
        return parser, "parser: auto (the rule parser first; Ollama only for a request it cannot verify)"
    return parser, f"parser: {parser.name}"


def build_session(args: argparse.Namespace) -> tuple[ConsoleSession, dict]:
    """The session the CLI serves: a real-time clock, so the person sees the robot move."""
    config = load_config(args.config)
    clock = MonotonicClock()
    options: dict[str, Any] = {"namespace": args.namespace} if args.backend == "ros2" else {"echo": None}
    backend = LockedBackend(make_backend(args.backend, clock=clock, config=config, **options))
    robot = KarelPupper(backend=backend, clock=clock, config=config)
    parser, note = _parser(args, config)
    transcriber = None
    if not args.no_voice:
        from ..speech import Transcriber  # builds nothing: the model loads on the first clip

        transcriber = Transcriber(model=args.whisper_model, config=config)
    pipeline = Pipeline(parser=parser, robot=robot, transcriber=transcriber,
                        history=False if args.no_history else args.history)
    session = ConsoleSession(pipeline=pipeline, clock=clock)  # it answers the pipeline's confirm
    info = {"backend": args.backend, "parser": getattr(parser, "name", str(parser)), "note": note}
    return session, info


def _bind(host: str, port: int) -> socket.socket:
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    sock = socket.socket(family, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    try:
        sock.bind((host, port))
    except OSError as exc:
        sock.close()
        raise PupperError(f"cannot listen on {host}:{port} ({exc.strerror}): "
                          f"pass another --port (or --port 0 for a free one)") from exc
    sock.listen(64)
    sock.setblocking(False)
    return sock


def server_config(app: Any, *, limits: Any, verbose: bool = False) -> Any:
    """uvicorn's configuration for the console's ``app`` (the CLI's, and the benchmark's).

    ``limit_concurrency`` bounds the sockets uvicorn holds (idle keep-alives too), beyond the
    per-client and total caps the app enforces on what reaches it; the token is redacted from
    uvicorn's request lines, which carry the query string (``-v`` turns its access log on)."""
    import uvicorn

    from .access import RedactTokens

    config = uvicorn.Config(app, log_level="info" if verbose else "warning",
                            ws_max_size=limits.max_ws_message_bytes, lifespan="on",
                            limit_concurrency=2 * limits.max_connections)
    for name in ("uvicorn.access", "uvicorn.error"):   # configured by Config() just now
        logging.getLogger(name).addFilter(RedactTokens())
    return config


def main(argv: list[str] | None = None) -> int:
    args = build_arg_parser().parse_args(argv)
    logging.basicConfig(
        level=[logging.WARNING, logging.INFO, logging.DEBUG][min(args.verbose, 2)],
        format="%(levelname)s %(name)s: %(message)s", stream=sys.stderr,
    )
    try:
        import uvicorn

        from .app import ConsoleLimits, create_app
    except ImportError as exc:
        print(f"error: the console needs its web libraries ({exc.name} is missing): "
              "pip install 'pupper_bt[console]'", file=sys.stderr)
        return 2
    token = args.token or (secrets.token_urlsafe(16) if needs_token(args.host) else None)
    session = None
    try:
        session, info = build_session(args)
        print(info["note"], file=sys.stderr, flush=True)
        if args.backend == "ros2":
            print("connecting to ROS 2 (waiting for a subscriber on /cmd_vel) ...", file=sys.stderr, flush=True)
            session.robot.connect()
        sock = _bind(args.host, args.port)
    except PupperError as exc:
        print(f"error: {exc}", file=sys.stderr, flush=True)
        if session is not None:
            session.robot.close()
        return 2
    limits = ConsoleLimits()
    app = create_app(session, token=token, limits=limits, info=info)
    server = uvicorn.Server(server_config(app, limits=limits, verbose=args.verbose > 0))
    port = sock.getsockname()[1]
    shown = f"[{args.host}]" if ":" in args.host else args.host
    if shown in ("0.0.0.0", "[::]"):
        shown = socket.gethostname()
    url = f"http://{shown}:{port}/" + (f"?token={token}" if token else "")
    print(f"pupper_bt console ({info['backend']} backend): open {url}", flush=True)
    if token:
        print("anyone with this URL can command the robot: share it only with the people beside it",
              flush=True)
    try:
        server.run(sockets=[sock])   # uvicorn turns SIGINT/SIGTERM into a graceful shutdown
    finally:
        session.request_stop("the console is shutting down")
        session.robot.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
