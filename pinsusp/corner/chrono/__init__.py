"""Project Chrono::Vehicle suspension files in: the equivalent pinsusp hardpoint file.

A Chrono suspension file is a JSON object with a ``"Template"`` key
(:func:`is_chrono_document`).  :func:`convert_document` turns the templates
``MacPhersonStrut``, ``DoubleWishbone``, ``MultiLink`` and ``SemiTrailingArm``
into the text of a hardpoint file (TOML, :mod:`pinsusp.corner.hardpoint_file`)
and a list of notes: one line for each thing it had to change, take from an
option, or leave out.  Any other template is refused as unknown.

Frame and units
---------------
Chrono gives the points of the *left* half of the suspension in its suspension
reference frame, aligned with the chassis: ISO 8855, x forward, y left, z up,
the origin on the vehicle centreline (the right side is the mirror image
y -> -y).  That is a hardpoint file's frame: every point is written unchanged
(m); pinsusp then puts its model origin at ``hardpoints.lower_arm_pivot``, the
midpoint of the lower arm's ``Location Chassis Front`` and ``Back`` (where
Chrono places that revolute joint).  Masses in kg, inertias in kg m^2, spring
rates N/m, damping N s/m, angles in degrees: as Chrono.

Mapping (Chrono -> pinsusp)
---------------------------
- lower arm ``Location Chassis Front``/``Back`` -> ``lower_arm_pivot`` (their
  midpoint) and ``axes.lower_arm_hinge`` (Front - Back); likewise the DWB upper
  arm; ``Location Upright`` -> ``lower_ball_joint`` / ``upper_ball_joint``.
- ``Tierod`` ``Location Chassis``/``Upright`` -> ``tie_rod_inner``/``tie_rod_outer``.
- MPS: ``Spring`` ``Location Chassis`` (Chrono's universal joint of the strut)
  -> ``strut_top``; the spring's length SPRING_C - SPRING_U becomes
  ``|strut_top - lower_ball_joint| - dead_length``.
- DWB: ``Spring`` ``Location Chassis``/``Location Arm`` -> ``spring_top``/``spring_lower``
  (the spring leg, ``dead_length`` 0); the shock's damping moves onto it.
- ``Spindle`` ``COM`` -> ``wheel.centre``; ``Camber Angle (deg)``/``Toe Angle
  (deg)`` -> ``static_camber_deg``/``static_toe_deg`` (Chrono turns the left
  spindle by Rz(-toe) Rx(-camber): spin axis (cos c sin t, cos c cos t, -sin c),
  pinsusp's, with the same signs).
- bodies: ``Spindle`` (+ the tyre) -> ``wheel``, ``Upright`` -> ``knuckle``,
  ``Control Arm``/``Lower Control Arm`` -> ``lower_arm``, ``Upper Control Arm``
  -> ``upper_arm``, MPS ``Strut`` -> ``strut_tube`` (at SPRING_C - SPRING_U's
  midpoint, where Chrono puts it).  Inertias are about the COM; Chrono gives
  the arms' in each arm's own frame (x along Front - Back, z normal to the arm's
  plane; unless a DoubleWishbone file says ``"Vehicle-Frame Inertia": true``), the spindle's in the
  spindle frame (turned by camber and toe), the upright's and strut's in
  chassis axes.  They are rotated to ISO axes, I = R J R^T with R the body
  frame's axes as columns, and written with their products.

What a Chrono suspension file lacks comes from :class:`Options` (tyre rate,
damping, radius and mass: defaults from Chrono's generic Fiala tyre; the mass of
the parts Chrono models massless; the rack axis).

Modules: ``fields`` (parsing, typed access, the fields read), ``parts`` (Chrono's
body frames, masses and inertias in ISO axes), ``templates`` (the MPS and DWB
readers and their notes, :class:`Options`), ``multi_link`` (the MultiLink reader:
upper arm, lateral and trailing links on universal joints, tie rod on the
chassis, spring and shock on the trailing link), ``semi_trailing_arm`` (the
SemiTrailingArm reader: the arm on its chassis revolute, the spindle on the arm,
spring and shock from the chassis to the arm), ``laws`` (Chrono's spring and shock
force laws: linear, preload, tables, maps, as pinsusp's linear spring and damper), ``text``
(the TOML text), ``convert``
(:func:`convert_document`, :func:`convert_file`, :func:`hardpoint_document`).
docs/chrono.md has the mapping table and the measured notes.
"""

from __future__ import annotations

from pinsusp.corner.chrono.convert import (
    Conversion,
    convert_document,
    convert_file,
    hardpoint_document,
)
from pinsusp.corner.chrono.fields import (
    MAX_ABS,
    ChronoFileError,
    is_chrono_document,
    is_chrono_file,
    read_chrono,
    strip_comments,
)
from pinsusp.corner.chrono.templates import FIALA_COMMIT, NOT_YET_SUPPORTED, TEMPLATES, Options

__all__ = [
    "FIALA_COMMIT",
    "MAX_ABS",
    "NOT_YET_SUPPORTED",
    "TEMPLATES",
    "ChronoFileError",
    "Conversion",
    "Options",
    "convert_document",
    "convert_file",
    "hardpoint_document",
    "is_chrono_document",
    "is_chrono_file",
    "read_chrono",
    "strip_comments",
]
