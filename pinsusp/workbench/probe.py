"""Drive the workbench page in headless Chromium (Playwright): the tests' and scripts' helpers.

Playwright is not a dependency of the workbench (the ``test`` extra has it);
it is imported by the caller.  The browser is Debian's Chromium
(``executable_path``; never ``playwright install``, which downloads a browser)
with the flags of :func:`pinsusp.viz.browser.browser_screenshot` (software
WebGL, no background networking).  :func:`local_only` routes every request
and aborts (and records) any that does not go to 127.0.0.1.

:func:`drag` moves a tab's gizmo through viser's own server-side handlers of
the messages a browser sends while a handle is dragged (drag start, pose
updates, drag end): a pointer drag on a WebGL gizmo cannot be aimed reliably in
software rendering.  It reaches into viser's private handlers (viser is pinned).

The page holds the curves in the Plotly figure's traces (``gd.data``: x in mm,
y in display units; ``meta.role``, ``meta.metric``, ``meta.sweep``) and the
update's number in ``gd.layout.meta.revision``.
"""

from __future__ import annotations

from pinsusp.viz.browser import CHROMIUM_FLAGS

__all__ = [
    "count_redraws",
    "drag",
    "figure",
    "launch",
    "local_only",
    "redraws",
    "set_text",
    "timed_number_edit",
    "trace",
    "wait_revision",
]


_LOCAL = ("http://127.0.0.1:", "ws://127.0.0.1:", "data:", "blob:")

_FIGURE_JS = """() => {
  const g = document.querySelector('.js-plotly-plot');
  if (!g || !g.data || !g.layout || !g.layout.meta) return null;
  return {meta: g.layout.meta, traces: g.data.map(t => ({
    role: t.meta.role, metric: t.meta.metric, sweep: t.meta.sweep,
    x: Array.from(t.x), y: Array.from(t.y)}))};
}"""

_WAIT_JS = """(rev) => {
  const g = document.querySelector('.js-plotly-plot');
  return !!(g && g.layout && g.layout.meta && g.layout.meta.revision > rev);
}"""

# Type a value into the number input labelled LABEL (React's native-setter route), then
# wait for the figure's next revision and one more animation frame (painted); resolve with
# the elapsed ms (performance.now, the page's clock).
_EDIT_JS = """async ([label, value]) => {
  const lab = Array.from(document.querySelectorAll('label'))
    .find(l => l.textContent.trim() === label);
  const input = document.getElementById(lab.htmlFor);
  const g = document.querySelector('.js-plotly-plot');
  const rev = g.layout.meta.revision;
  const setter = Object.getOwnPropertyDescriptor(HTMLInputElement.prototype, 'value').set;
  const t0 = performance.now();
  setter.call(input, String(value));
  input.dispatchEvent(new Event('input', {bubbles: true}));
  await new Promise((resolve, reject) => {
    const limit = t0 + 60000;
    const poll = () => {
      if (g.layout.meta.revision > rev) resolve();
      else if (performance.now() > limit) reject(new Error('no update within 60 s'));
      else requestAnimationFrame(poll);
    };
    requestAnimationFrame(poll);
  });
  await new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)));
  const meta = g.layout.meta;
  return {ms: performance.now() - t0, status: meta.status, revision: meta.revision};
}"""


def launch(playwright, executable: str):
    """Headless Chromium at ``executable`` with :data:`pinsusp.viz.browser.CHROMIUM_FLAGS`."""
    return playwright.chromium.launch(
        executable_path=executable, headless=True, args=list(CHROMIUM_FLAGS)
    )


def local_only(page, blocked: list) -> None:
    """Route every request of ``page``: 127.0.0.1 goes through, anything else is aborted."""

    def route(r) -> None:
        url = r.request.url
        if url.startswith(_LOCAL):
            r.continue_()
        else:
            blocked.append(url)
            r.abort()

    page.route("**/*", route)
    page.on("websocket", lambda ws: None if ws.url.startswith(_LOCAL) else blocked.append(ws.url))


def figure(page) -> dict | None:
    """The curves the page holds: ``{"meta": ..., "traces": [...]}`` (``None`` before the first)."""
    return page.evaluate(_FIGURE_JS)


def trace(fig: dict, metric: str, *, sweep: str = "travel", role: str = "current") -> dict:
    """One trace of :func:`figure`'s result.

    Raises:
        KeyError: no such trace.
    """
    for t in fig["traces"]:
        if (t["metric"], t["sweep"], t["role"]) == (metric, sweep, role):
            return t
    raise KeyError(f"no {role} trace of {metric} against {sweep}")


def wait_revision(page, above: int, timeout_s: float = 60.0) -> dict:
    """Wait until the figure's revision exceeds ``above``; return :func:`figure`."""
    page.wait_for_function(_WAIT_JS, arg=above, timeout=timeout_s * 1e3)
    return figure(page)


def timed_number_edit(page, label: str, value: float) -> dict:
    """Type ``value`` into the input ``label``; ``{"ms", "status", "revision"}`` once drawn."""
    return page.evaluate(_EDIT_JS, [label, value])


def drag(workbench, session, positions, *, pause_s: float = 0.0) -> None:
    """Drag ``session``'s gizmo through ``positions`` (world, m) as a browser would, then release.

    Args:
        workbench: the running :class:`~pinsusp.workbench.app.Workbench`.
        session: the tab's :class:`~pinsusp.workbench.session.Session`.
        positions: the gizmo positions, in order.
        pause_s: wait between two positions (s).
    """
    import asyncio
    import time

    from viser import _messages as vm

    scene, cid = session.client.scene, session.client.client_id
    loop = workbench.server._event_loop

    def run(coro) -> None:
        asyncio.run_coroutine_threadsafe(coro, loop).result(10.0)

    start = vm.TransformControlsDragStartMessage(name="/gizmo")
    run(scene._handle_transform_controls_drag_start(cid, start))
    for p in positions:
        pose = tuple(float(v) for v in p)
        msg = vm.TransformControlsUpdateMessage(name="/gizmo", wxyz=(1.0, 0.0, 0.0, 0.0),
                                                position=pose)  # fmt: skip
        run(scene._handle_transform_controls_updates(cid, msg))
        time.sleep(pause_s)
    end = vm.TransformControlsDragEndMessage(name="/gizmo")
    run(scene._handle_transform_controls_drag_end(cid, end))


def count_redraws(page) -> None:
    """Start recording the figure's redraws (revision, page time ms) in the page."""
    page.evaluate("""() => { const g = document.querySelector('.js-plotly-plot');
        window.pinsuspRedraws = [];
        g.on('plotly_afterplot',
             () => window.pinsuspRedraws.push([g.layout.meta.revision, performance.now()])); }""")


def redraws(page) -> list[int]:
    """The distinct revisions drawn since :func:`count_redraws`, in order."""
    revs = page.evaluate("() => window.pinsuspRedraws.map(r => r[0])")
    return list(dict.fromkeys(revs))


_TEXT_JS = """([label, text]) => {
  const lab = Array.from(document.querySelectorAll('label'))
    .find(l => l.textContent.trim() === label);
  const sel = 'input:not([type=hidden]), textarea';
  let node = lab, input = null;
  while (node && !(input = node.querySelector(sel))) node = node.parentElement;
  const proto = input.tagName === 'TEXTAREA' ? HTMLTextAreaElement : HTMLInputElement;
  Object.getOwnPropertyDescriptor(proto.prototype, 'value').set.call(input, text);
  input.dispatchEvent(new Event('input', {bubbles: true}));
}"""


def set_text(page, label: str, text: str) -> None:
    """Type ``text`` into the text input labelled ``label`` (the nearest input to the label)."""
    page.evaluate(_TEXT_JS, [label, text])
