"""The workbench server: viser on 127.0.0.1, one session (:mod:`.session`) per tab.

viser's traps, handled here: it binds 0.0.0.0 by default (the workbench
binds 127.0.0.1); it moves to the next port when the one asked for is taken
(for an exact port the workbench checks the port first and compares the port
viser got with it: either is a one-line :class:`~pinsusp.errors.InputError`;
with ``next_free`` that move is the search, done by binding, and port 0 is a
port the OS picks: viser 1.1.1's ``get_port()`` says which); ``server.gui`` and
``server.scene`` are shared by every tab (each tab gets its own session, panel
and scene through ``client.gui`` / ``client.scene``); it shows a share button
that would open a tunnel to the internet (hidden; the share request handlers
are never reached from the page).  viser prints a banner on stdout: it is
discarded, so that ``--json`` prints exactly one object.

Assets: viser serves its client (one HTML file from the installed package,
with three.js and uPlot in it); the page requests nothing from any other host
(tests/test_workbench.py fails on any request not to 127.0.0.1).
"""

from __future__ import annotations

import contextlib
import io
import threading
import warnings
from pathlib import Path

from pinsusp.axle.file import read_axle_file
from pinsusp.errors import InputError
from pinsusp.viz.server import port_is_free
from pinsusp.workbench.axle import AxleEngine, is_axle_file, steering_of
from pinsusp.workbench.session import Session
from pinsusp.workbench.state import DesignState

__all__ = ["HOST", "Workbench"]

#: The only address the workbench listens on.
HOST = "127.0.0.1"


class Workbench:
    """The running workbench (call :meth:`close`, or use it as a context manager).

    Args:
        model: ``macpherson``, ``double_wishbone``, a hardpoint file or an axle file
            (its corner file is the design edited: :mod:`pinsusp.workbench.axle`).
        port: the TCP port on 127.0.0.1 (0: a free one the OS picks; :attr:`port`
            and :attr:`url` name the port bound).
        save_dir: a folder where Save also writes the file (``None``: download only).
        next_free: when ``port`` is in use, take the next free one instead of failing.

    Raises:
        UnknownModelError, ModelFileError: the model cannot be loaded.
        InputError: the port is in use (one line), or viser took another one.
    """

    def __init__(self, model: str, *, port: int, save_dir: str | Path | None = None,
                 next_free: bool = False) -> None:  # fmt: skip
        self.axle: str | None = None  # the axle file, when MODEL is one
        if is_axle_file(model):
            self.axle = model
            spec = read_axle_file(model)  # a bad axle file fails before any server starts
            steering_of(model)  # an axle that does not build fails here (built once, kept)
            self.state = DesignState.open(str(spec.corner))
            self.name = spec.name
        else:
            self.state = DesignState.open(model)  # a bad model fails before any server starts
            self.name = self.state.loaded.get("name", self.state.stem)
        self.save_dir = None if save_dir is None else Path(save_dir)
        self.sessions: dict[int, Session] = {}
        self._lock = threading.Lock()
        exact = port != 0 and not next_free
        if exact and not port_is_free(port, HOST):
            raise InputError(f"port {port} on {HOST} is in use; give another with --port")
        import viser

        # a tab closed while its worker still sends: viser warns, the workbench does not care
        warnings.filterwarnings("ignore", message="Queued a .* on a closed connection")
        with contextlib.redirect_stdout(io.StringIO()):  # viser's banner
            self.server = viser.ViserServer(host=HOST, port=port, verbose=False)
        got = self.server.get_port()
        if exact and got != port:  # taken between the check and viser's bind
            self.close()
            raise InputError(f"port {port} on {HOST} is in use; give another with --port")
        if not 0 < got < 65536:  # a viser that reports the 0 it was given: no URL to print
            self.close()
            raise InputError(f"viser did not report the port it bound (got {got!r}); give --port")
        self.port = got
        self.server.gui.configure_theme(
            show_share_button=False, control_width="large", show_logo=False
        )
        self.server.gui.main_panel.dock_right()  # docked panels leave the 3D view uncovered
        self.server.scene.set_up_direction("+z")
        self.server.scene.configure_default_lights(cast_shadow=False)  # software WebGL: faster
        self.server.scene.configure_environment_map(hdri=None)  # halves a software-WebGL frame
        self.server.on_client_connect(self._connect)
        self.server.on_client_disconnect(self._disconnect)

    @property
    def url(self) -> str:
        """The page's address."""
        return f"http://{HOST}:{self.port}/"

    def _connect(self, client) -> None:
        st = self.state
        state = DesignState(path=st.path, text=st.text, loaded=st.loaded, doc=st.loaded)
        engine = None
        if self.axle is not None:
            engine = AxleEngine(self.axle, st.text, st.loaded)
        session = Session(client, state, self.save_dir, engine)
        with self._lock:
            self.sessions[client.client_id] = session
        if session.good is None:
            session.worker.idle(30.0)
        if session.good is not None:
            en = session.engine
            session.scene.place_camera(client, *en.camera(en.model(session.good)))

    def _disconnect(self, client) -> None:
        with self._lock:
            session = self.sessions.pop(client.client_id, None)
        if session is not None:
            session.close()

    def close(self) -> None:
        """Stop every session and the server."""
        with self._lock:
            sessions = list(self.sessions.values())
            self.sessions.clear()
        for s in sessions:
            s.close()
        with contextlib.redirect_stdout(io.StringIO()):  # viser's "server stopped"
            self.server.stop()

    def __enter__(self) -> Workbench:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
