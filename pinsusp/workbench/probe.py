"""Drive the workbench page in headless Chromium (Playwright): the tests' and scripts' helpers.

Playwright is not a dependency of the workbench (the ``test`` extra has it);
it is imported by the caller.  The browser is Debian's Chromium
(``executable_path``; never ``playwright install``, which downloads a browser)
with the flags of :func:`pinsusp.viz.browser.browser_screenshot` (software
WebGL, no background networking).  :func:`local_only` routes every request
and aborts (and records) any that does not go to 127.0.0.1.

:func:`drag` drags a tab's gizmo with the mouse: the arrow's place on the page
is projected from the tab's camera (viser's public ``client.camera``), so the
browser itself sends viser's drag messages; :func:`drag_per_frame` makes the
moves between press and release in the page, one an animation frame.
:func:`frame_clock` marks the page's frames, so that :func:`timed_number_edit`
times an edit to the end of the frame that shows it.

The page holds the curves in viser's uPlot charts, which viser registers for
end-to-end tests in ``window.__viserTestpoints.uplots`` (``chart.data``: x in
mm, y in display units; a chart is named by its title, a series by its label:
:mod:`pinsusp.workbench.figures`), and the update's revision, status and token
in the hidden element ``#pinsusp-workbench-meta`` (:func:`figures.meta_html`).
"""

from __future__ import annotations

from pinsusp.viz.browser import CHROMIUM_FLAGS
from pinsusp.workbench.figures import META_ID, chart_title

__all__ = [
    "count_redraws",
    "drag",
    "drag_per_frame",
    "figure",
    "frame_clock",
    "launch",
    "local_only",
    "redraws",
    "screen_point",
    "set_text",
    "timed_number_edit",
    "trace",
    "wait_revision",
]


_LOCAL = ("http://127.0.0.1:", "ws://127.0.0.1:", "data:", "blob:")

# The update's meta (revision, status, token) from the hidden element of figures.meta_html.
_META_JS = f"""() => {{
  const el = document.getElementById('{META_ID}');
  return el ? JSON.parse(el.dataset.meta) : null;
}}"""

# The curves the page holds: every uPlot chart viser registered (its E2E testpoint
# window.__viserTestpoints.uplots), named by its title, its series by their labels.
_FIGURE_JS = f"""async (titles) => {{
  await new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)));
  const meta = ({_META_JS})();
  const reg = (window.__viserTestpoints || {{}}).uplots || {{}};
  if (!meta || meta.revision < 1) return null;
  const traces = [];
  for (const {{chart}} of Object.values(reg)) {{
    const title = chart.root.querySelector('.u-title');
    const key = title && titles[title.textContent];
    if (!key) continue;
    const x = Array.from(chart.data[0]);
    chart.series.forEach((s, i) => {{
      if (i === 0 || s.label === 'extent') return;
      const y = Array.from(chart.data[i]);
      if (y.every(v => Number.isNaN(v))) return;
      traces.push({{role: s.label, sweep: key[0], metric: key[1], x, y}});
    }});
  }}
  return {{meta, traces}};
}}"""

_WAIT_JS = f"""(rev) => {{
  const m = ({_META_JS})();
  return !!(m && m.revision > rev);
}}"""

# The page's frame clock, installed before the page's own scripts (frame_clock): every
# requestAnimationFrame callback is wrapped, so that the first one of a frame marks the frame
# (inFrame, its number) and posts a task, which runs once the frame's main-thread work
# (callbacks, style, layout, paint, the WebGL canvas read back for the compositor) is done:
# done[k] is when frame k left the main thread.  A change made during a frame's callbacks
# (viser applies a batch with scene messages in its render loop) is in that frame; one made
# in a task between frames is in the next.  WebGL draw calls and viser's message batches
# (from its websocket worker) are recorded with the frame they land in.
_FRAME_CLOCK_JS = """(() => {
  const raf = window.requestAnimationFrame.bind(window);
  const ch = new MessageChannel();
  const c = window.pinsuspClock = {inFrame: false, frame: 0, done: {}, gl: [], scene: []};
  c.target = () => c.inFrame ? c.frame : c.frame + 1;
  ch.port1.onmessage = () => { c.inFrame = false; c.done[c.frame] = performance.now(); };
  window.requestAnimationFrame = (cb) => raf((ts) => {
    if (!c.inFrame) { c.inFrame = true; c.frame++; ch.port2.postMessage(0); }
    cb(ts);
  });
  const getContext = HTMLCanvasElement.prototype.getContext;
  HTMLCanvasElement.prototype.getContext = function (type, ...rest) {
    const ctx = getContext.call(this, type, ...rest);
    if (ctx && /webgl/.test(type) && !ctx.pinsuspClock) {
      ctx.pinsuspClock = true;
      for (const f of ['drawElements', 'drawArrays']) {
        const draw = ctx[f].bind(ctx);
        ctx[f] = (...a) => {
          if (c.gl[c.gl.length - 1] !== c.frame) c.gl.push(c.frame);
          return draw(...a);
        };
      }
    }
    return ctx;
  };
  const Worker = window.Worker;
  window.Worker = function (...a) {
    const w = new Worker(...a);
    w.addEventListener('message', (m) => {
      const d = m.data;
      if (d && d.type === 'message_batch' && d.messages.some(x => !x.type.startsWith('Gui')))
        c.scene.push([performance.now(), c.frame]);
    });
    return w;
  };
  window.Worker.prototype = Worker.prototype;
})();"""

# Type a value into the number input labelled LABEL (React's native-setter route); the time
# (performance.now, the page's clock) from the input event until the curves and the 3D pose
# are on screen: the end of the frame that holds the last of (the meta element's new
# revision, the charts' redraws, the first WebGL frame after the last batch with scene
# messages).  With no frame clock (frame_clock not installed): until the second animation
# frame after the new revision is seen (an upper bound: one to two frames late).
_EDIT_JS = f"""async ([label, value]) => {{
  const meta = {_META_JS};
  const c = window.pinsuspClock;
  const lab = Array.from(document.querySelectorAll('label'))
    .find(l => l.textContent.trim() === label);
  const input = document.getElementById(lab.htmlFor);
  const rev = meta().revision;
  const setter = Object.getOwnPropertyDescriptor(HTMLInputElement.prototype, 'value').set;
  const frames = {{meta: null, charts: null}};
  const hooks = [];
  if (c) {{
    for (const {{chart}} of Object.values((window.__viserTestpoints || {{}}).uplots || {{}})) {{
      const hook = () => {{ frames.charts = Math.max(frames.charts ?? 0, c.target()); }};
      (chart.hooks.draw ||= []).push(hook);
      hooks.push([chart, hook]);
    }}
  }}
  const seen = new MutationObserver(() => {{
    if (frames.meta === null && meta() && meta().revision > rev) frames.meta = c ? c.target() : 0;
  }});
  seen.observe(document.body, {{subtree: true, childList: true, attributes: true}});
  const t0 = performance.now();
  const scene0 = c ? c.scene.length : 0;
  setter.call(input, String(value));
  input.dispatchEvent(new Event('input', {{bubbles: true}}));
  await new Promise((resolve, reject) => {{
    const limit = t0 + 60000;
    const poll = () => {{
      if (meta().revision > rev) resolve();
      else if (performance.now() > limit) reject(new Error('no update within 60 s'));
      else requestAnimationFrame(poll);
    }};
    requestAnimationFrame(poll);
  }});
  await new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)));
  const late = performance.now() - t0;
  seen.disconnect();
  for (const [chart, hook] of hooks) chart.hooks.draw.splice(chart.hooks.draw.indexOf(hook), 1);
  const m = meta();
  if (!c) return {{ms: late, status: m.status, revision: m.revision}};
  await new Promise(r => requestAnimationFrame(() => setTimeout(r, 0)));
  const scene = c.scene.slice(scene0);
  const last = scene.length ? scene[scene.length - 1][1] : null;
  const pose = last === null ? null : c.gl.find(k => k > last);  // applied at a later frame
  const at = (k) => (k === null || k === undefined || !(k in c.done)) ? null : c.done[k] - t0;
  const parts = {{meta_ms: at(frames.meta), curves_ms: at(frames.charts), pose_ms: at(pose)}};
  const ends = Object.values(parts).filter(v => v !== null);
  return {{ms: Math.max(...ends), two_frames_ms: late, ...parts, status: m.status,
           revision: m.revision}};
}}"""


def _titles() -> dict[str, list[str]]:
    from pinsusp.workbench.curves import RACK_CURVES, TRAVEL_CURVES

    plots = [("travel", m) for m in TRAVEL_CURVES] + [("rack", m) for m in RACK_CURVES]
    return {chart_title(sweep, metric): [sweep, metric] for sweep, metric in plots}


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
    return page.evaluate(_FIGURE_JS, _titles())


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


def frame_clock(page) -> None:
    """Install the page's frame clock (call before ``page.goto``).

    :func:`timed_number_edit` then times an edit to the end of the frame that shows it
    (without the clock: to two frames after the new revision is seen, one or two late).
    """
    page.add_init_script(_FRAME_CLOCK_JS)


def timed_number_edit(page, label: str, value: float) -> dict:
    """Type ``value`` into the input ``label``; ``{"ms", "status", "revision"}`` once drawn.

    With :func:`frame_clock` installed, also ``meta_ms``, ``curves_ms`` and ``pose_ms``: when
    the frame holding the new revision, the charts' last redraw and the 3D view's first
    render after the last scene update left the main thread (ms after the input event;
    ``None``: none happened); ``ms`` is the greatest of them; ``two_frames_ms`` the time
    without the clock.
    """
    return page.evaluate(_EDIT_JS, [label, value])


_CANVAS_JS = """() => {
  const c = Array.from(document.querySelectorAll('canvas'))
    .sort((a, b) => b.width * b.height - a.width * a.height)[0];
  const r = c.getBoundingClientRect();
  return [r.x, r.y, r.width, r.height];
}"""


def screen_point(page, camera, world, rect=None) -> tuple[float, float]:
    """Where the world point ``world`` (m) is on the page (CSS px): the 3D view's camera.

    ``camera`` is the tab's ``client.camera`` (viser: OpenCV convention, ``wxyz`` the
    camera-to-world rotation, ``fov`` vertical); the 3D view is the page's largest canvas,
    whose (x, y, width, height) on the page is ``rect`` (default: asked of the page).
    """
    import numpy as np
    import viser.transforms as tf

    x0, y0, w, h = page.evaluate(_CANVAS_JS) if rect is None else rect
    rot = tf.SO3(np.asarray(camera.wxyz, dtype=float)).as_matrix()
    p = rot.T @ (np.asarray(world, dtype=float) - np.asarray(camera.position, dtype=float))
    f = 0.5 * h / np.tan(0.5 * camera.fov)
    return float(x0 + 0.5 * w + f * p[0] / p[2]), float(y0 + 0.5 * h + f * p[1] / p[2])


def drag(page, session, offset, *, steps: int = 20, pause_s: float = 0.05) -> None:
    """Drag the gizmo's arrow along ``offset`` (world m, one axis) with the mouse, then release.

    The pointer goes down on the arrow of that axis (60 % of its length from the gizmo's
    centre), moves to the arrow's point plus ``offset`` in ``steps`` moves ``pause_s``
    apart, and goes up: the browser sends viser's drag messages, as for a user's drag.  The
    point moves by ``offset`` to within a pixel's worth (about 0.5 mm at the default view).

    Args:
        page: the tab.
        session: its :class:`~pinsusp.workbench.session.Session` (camera, gizmo).
        offset: the move, along x, y or z only (m).
        steps: pointer moves after the press.
        pause_s: wait after each move (s).
    """
    import numpy as np

    from pinsusp.workbench.scene3d import GIZMO_SCALE

    offset = np.asarray(offset, dtype=float)
    axis = offset / np.linalg.norm(offset)
    start = np.asarray(session.scene.gizmo.position, dtype=float) + 0.6 * GIZMO_SCALE * axis
    camera = session.client.camera
    rect = page.evaluate(_CANVAS_JS)  # once: a round trip a move would slow the drag
    page.mouse.move(*screen_point(page, camera, start, rect))
    page.mouse.down()
    for k in range(1, steps + 1):
        page.mouse.move(*screen_point(page, camera, start + offset * k / steps, rect))
        page.wait_for_timeout(pause_s * 1e3)
    page.mouse.up()


# Move the pressed mouse along PATH (CSS px), one pointermove a frame (as a browser delivers
# a moving mouse's events: one coalesced move per frame), on the 3D view's canvas; resolve
# once the last was dispatched.
_FRAME_MOVES_JS = """async (path) => {
  const canvas = Array.from(document.querySelectorAll('canvas'))
    .sort((a, b) => b.width * b.height - a.width * a.height)[0];
  for (const [x, y] of path) {
    await new Promise(r => requestAnimationFrame(r));
    canvas.dispatchEvent(new PointerEvent('pointermove', {
      clientX: x, clientY: y, pointerId: 1, pointerType: 'mouse', isPrimary: true,
      buttons: 1, bubbles: true, cancelable: true, composed: true}));
  }
}"""


def drag_per_frame(page, session, offset, *, steps: int = 60) -> None:
    """:func:`drag` with the pointer moves made in the page, one an animation frame.

    The press and the release are the mouse's (Playwright); the ``steps`` moves between
    are ``pointermove`` events dispatched on the 3D view's canvas, one a frame, as a browser
    delivers a moving mouse's: :func:`drag`'s moves each wait for a round trip to the
    driver, two or three frames on a busy machine, which a user's pointer does not.
    """
    import numpy as np

    from pinsusp.workbench.scene3d import GIZMO_SCALE

    offset = np.asarray(offset, dtype=float)
    axis = offset / np.linalg.norm(offset)
    start = np.asarray(session.scene.gizmo.position, dtype=float) + 0.6 * GIZMO_SCALE * axis
    camera = session.client.camera
    rect = page.evaluate(_CANVAS_JS)
    path = [screen_point(page, camera, start + offset * k / steps, rect) for k in range(steps + 1)]
    page.mouse.move(*path[0])
    page.mouse.down()
    page.evaluate(_FRAME_MOVES_JS, path[1:])
    page.mouse.move(*path[-1])
    page.mouse.up()


def count_redraws(page) -> None:
    """Start recording the charts' redraws (revision, page time ms): uPlot's draw hook."""
    page.evaluate(f"""() => {{
      const meta = {_META_JS};
      window.pinsuspRedraws = [];
      for (const {{chart}} of Object.values(window.__viserTestpoints.uplots)) {{
        (chart.hooks.draw ||= []).push(
          () => window.pinsuspRedraws.push([meta().revision, performance.now()]));
      }}
    }}""")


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
