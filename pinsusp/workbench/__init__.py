"""The design workbench: a local web app to move hardpoints and watch the K&C curves change.

``pinsusp workbench MODEL`` (:mod:`pinsusp.cli.workbench`) serves it with viser
on 127.0.0.1.  The modules:

- :mod:`pinsusp.workbench.engine`: what a session asks of the design (the corner's
  engine, on :mod:`~pinsusp.workbench.curves` and :mod:`~pinsusp.workbench.figures`);
- :mod:`pinsusp.workbench.axle`: an axle file's engine (both corners, edits of the
  left corner file; ``pinsusp axle``'s sweep) and its charts;
- :mod:`pinsusp.workbench.curves`: the corner's computations (the library as it is: a
  document's model, its K&C sweeps, poses, the sensitivity of one hardpoint);
- :mod:`pinsusp.workbench.figures`: the curves as uPlot charts (viser's
  ``add_uplot``; the data built here, drawn by the uPlot in viser's client);
- :mod:`pinsusp.workbench.state`: one browser tab's design (the document as
  loaded, the edited one, undo/redo, the previous curves, targets);
- :mod:`pinsusp.workbench.scene3d`: the corner in the 3D view (the MeshCat
  viewer's parts and colours) and the hardpoint handles;
- :mod:`pinsusp.workbench.panel`: one tab's controls (in ``client.gui``);
- :mod:`pinsusp.workbench.worker`: a thread that runs only the latest request;
- :mod:`pinsusp.workbench.session`: one tab: its callbacks, updates, sensitivity,
  optimiser and files;
- :mod:`pinsusp.workbench.app`: the server (port checks, one session per tab);
- :mod:`pinsusp.workbench.probe`: drives the page in headless Chromium (tests, scripts).

Display units are mm and deg; every number underneath is SI, as in the library.
"""

__all__: list[str] = []
