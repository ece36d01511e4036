"""``sphkit view RUN``: replay a run in the browser (viser).

``serve(run, host=..., port=..., block=True)`` opens the run (``sphkit.io.open_run``), starts
a viser server bound to ``host`` (viser moves to the next free port if ``port`` is taken;
the URL actually bound is printed) and replays the run. With ``block=False`` it returns a
``ViewerHandle`` at once; ``handle.stop()`` shuts the viewer down.
"""
from __future__ import annotations

import logging
import time
from dataclasses import dataclass

import viser

from .memory import format_memory
from .source import FrameSource
from .viewer import Viewer

log = logging.getLogger("sphkit_viewer")


@dataclass
class ViewerHandle:
    """A running viewer: ``url``, ``server`` (viser), ``viewer`` (state, ``goto``, ``render``),
    ``controls`` (the GUI handles) and ``stop()``."""

    server: viser.ViserServer
    viewer: Viewer
    url: str

    @property
    def port(self) -> int:
        return self.server.get_port()

    @property
    def controls(self):
        return self.viewer.gui

    def stop(self) -> None:
        self.viewer.stop()
        self.server.stop()
        log.info("sphkit view stopped; %s", format_memory())

    def __enter__(self) -> "ViewerHandle":
        return self

    def __exit__(self, *exc) -> None:
        self.stop()


def serve(run_path, *, host: str = "127.0.0.1", port: int = 8080, block: bool = True) -> ViewerHandle:
    """Serve the replay viewer of ``run_path`` (a run.vtkhdf or its folder); see module doc."""
    source = FrameSource(run_path)
    server = viser.ViserServer(host=host, port=port, label="sphkit view", verbose=False)
    try:
        viewer = Viewer(server, source)
    except BaseException:
        server.stop()
        raise
    viewer.start()
    handle = ViewerHandle(server=server, viewer=viewer, url=f"http://{host}:{server.get_port()}")
    print(f"sphkit view: {source.path} ({source.n_frames} frames"
          f"{', live' if source.live else ''}) at {handle.url}", flush=True)
    if not block:
        return handle
    try:
        while True:
            time.sleep(1.0)
    except KeyboardInterrupt:
        pass
    finally:
        handle.stop()
        print(f"sphkit view: stopped ({format_memory()})", flush=True)
    return handle
