"""A vehicle: the front and rear axles placed in one vehicle frame (docs/vehicle.md).

The **vehicle frame** is body-fixed, ISO 8855 (x forward, y left, z up), with
its origin on the centreline at the ground, at the front axle's design contact
points: at the design pose of both axles (every wheel at y = 0, the rack at
s = 0) the front contact points' mean lies at x = 0, the rear's at
x = -wheelbase, both axles' centrelines at y = 0 and both axles' contact points'
mean heights at z = 0 (the ground).  An axle's own world (origin at its left
corner's ``o1``, :mod:`pinsusp.axle.model`) is put there by a translation only:
the corner files share ISO axes.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pinsusp.axle import kinematics as ak
from pinsusp.axle.model import Axle, load_axle
from pinsusp.errors import ModelFileError
from pinsusp.vehicle.file import VehicleFile, read_vehicle_file

__all__ = ["Vehicle", "load_vehicle"]


@dataclass(frozen=True, eq=False)
class Vehicle:
    """Two axles in one vehicle frame.

    Attributes:
        file: the vehicle file's contents.
        axles: the (front, rear) :class:`~pinsusp.axle.model.Axle`.
        offsets: per axle, the vehicle-frame position of its world origin (m): a point
            p of the axle's world is p + offset in the vehicle frame.
        design_contacts: per axle, the (left, right) design contact points (vehicle
            frame, m).
    """

    file: VehicleFile
    axles: tuple[Axle, Axle]
    offsets: tuple[np.ndarray, np.ndarray]
    design_contacts: tuple[tuple[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]

    @property
    def name(self) -> str:
        """The vehicle's name."""
        return self.file.name

    @property
    def wheelbase(self) -> float:
        """The wheelbase (m)."""
        return self.file.wheelbase

    def brake_fraction(self, position: str) -> float:
        """The share of the braking force on the ``front`` or ``rear`` axle."""
        b = self.file.brake_front_fraction
        return b if position == "front" else 1.0 - b

    def drive_fraction(self, position: str) -> float:
        """The share of the driving force on the ``front`` or ``rear`` axle."""
        d = self.file.drive_front_fraction
        return d if position == "front" else 1.0 - d


def _design_contacts(axle: Axle) -> tuple[np.ndarray, np.ndarray]:
    (p,) = ak.sweep(axle, ak.create_data(axle), [(0.0, 0.0, 0.0)])
    return p.sides[0]["contact"], p.sides[1]["contact"]


def load_vehicle(path: str | Path) -> Vehicle:
    """Build the :class:`Vehicle` of a vehicle file.

    Raises:
        ModelFileError: the vehicle file or an axle file is bad (one line naming the
            file and the key).
    """
    spec = read_vehicle_file(path)
    axles, offsets, contacts = [], [], []
    for a, x in zip(spec.axles, (0.0, -spec.wheelbase), strict=True):
        try:
            axle = load_axle(a.path)
        except ModelFileError as exc:
            raise ModelFileError(f"{spec.path}: {a.position}.axle: {exc}") from None
        cl, cr = _design_contacts(axle)
        mean = 0.5 * (cl + cr)
        off = np.array([x - mean[0], -axle.centreline_y, -mean[2]])
        axles.append(axle)
        offsets.append(off)
        contacts.append((cl + off, cr + off))
    return Vehicle(spec, tuple(axles), tuple(offsets), tuple(contacts))
