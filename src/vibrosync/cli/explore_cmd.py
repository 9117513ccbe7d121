"""The ``explore`` command: the design explorer in the browser.

The command only reads its options; the server, the page and the background worker are
:mod:`vibrosync.explore`'s (:func:`vibrosync.explore.serve`).  Bad options (an unknown
preset, a broken parameter file, a port in use) fail with one line before anything is
served; Ctrl-C stops the server.
"""

from __future__ import annotations

from typing import Annotated

import typer

from vibrosync.cli.app import command
from vibrosync.cli.options import ConfigOpt
from vibrosync.theory.params import preset_names

__all__ = ["explore_cmd"]


@command("explore")
def explore_cmd(
    preset_name: Annotated[
        str | None,
        typer.Option("--preset", "-p", help=f"Set shown first: {', '.join(preset_names())}."),
    ] = None,
    config: ConfigOpt = None,
    port: Annotated[int, typer.Option("--port", help="Port to listen on.")] = 5006,
    host: Annotated[
        str, typer.Option("--host", help="Address to bind (default: loopback only).")
    ] = "127.0.0.1",
    no_browser: Annotated[
        bool, typer.Option("--no-browser", help="Do not open a browser window.")
    ] = False,
) -> None:
    """The design explorer in the browser: live closed forms, simulations on demand."""
    from vibrosync.explore import serve

    serve(preset=preset_name, config=config, port=port, host=host,
          open_browser=not no_browser,
          ready=lambda url: typer.echo(f"vibrosync explore: serving {url} (Ctrl-C stops)"))
