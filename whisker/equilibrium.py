"""Result records: one equilibrium of a whisker against a surface."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

#: Contact regimes, in the order of the integer codes used by batch results.
REGIMES = ("none", "tip", "body", "line", "multi")


@dataclass(frozen=True)
class Contact:
    """One contact between the whisker and a surface.

    Attributes
    ----------
    kind : str
        ``"point"`` or ``"segment"`` (a length lying flat on the plate).
    s : float
        Arc length in m where the contact begins (for a segment, its proximal
        end).
    interval : tuple of float or None
        ``(s0, s1)`` in m for a segment, None for a point.
    force : ndarray, shape (2,)
        Force the surface exerts on the whisker, N (for a segment, the total
        of its load).
    position : ndarray, shape (2,)
        Where it acts, m.  A straight whisker's distal line contact carries its
        whole reaction at the lift-off point ``s``; the flat segment of a
        curved whisker carries end forces and the pressure ``-sign (EI k0)''``
        between, and ``position`` is their centre of pressure on the plate.
    """

    kind: str
    s: float
    interval: tuple[float, float] | None
    force: np.ndarray
    position: np.ndarray


@dataclass(frozen=True)
class Equilibrium:
    """A static equilibrium of a whisker (rigid or dead loading).

    The *base wrench* is the force and moment that the whisker exerts on its
    base (what a force/torque sensor in the follicle reads), in the base
    frame: ``x`` along the base tangent, moments counterclockwise positive.
    It equals the sum of the contact forces and of their moments about the
    base.

    Attributes
    ----------
    success : bool
        True if the solve converged to its tolerance and the state is
        admissible (no penetration, compressive contact forces).
    status : int
        0 on success, > 0 for the reason of failure.
    message : str
        Human-readable outcome; says why when ``success`` is False.
    contact : str
        ``"none"``, ``"tip"``, ``"body"``, ``"line"`` or ``"multi"``.
    contacts : tuple of Contact
        Every contact, ordered by arc length.
    base_force : ndarray, shape (2,)
        N.
    base_moment : float
        N·m.
    contact_length : float
        Length lying flat on the plate, m: a line contact's, or a flat
        segment's (0 if none).
    tip_angle : float
        Tangent angle at the tip, rad.
    s, x, y, phi : ndarray
        Deformed shape: arc length (m), position (m), tangent angle (rad).
    delta : float
        Plate displacement, m (NaN for dead loading).
    residual : float
        Max-norm of the nondimensional residual at the returned state.
    jumped : bool
        True if the loading path from rest folded before ``delta``: the
        whisker snapped, and this is the state on the branch it lands on.
    events : tuple
        Events met on the way from rest: ``(kind, delta)`` pairs.
    """

    success: bool
    status: int
    message: str
    contact: str
    contacts: tuple[Contact, ...]
    base_force: np.ndarray
    base_moment: float
    contact_length: float
    tip_angle: float
    s: np.ndarray
    x: np.ndarray
    y: np.ndarray
    phi: np.ndarray
    delta: float
    length: float
    EI0: float
    residual: float = 0.0
    jumped: bool = False
    events: tuple = field(default_factory=tuple)

    @classmethod
    def failed(
        cls, status: int, message: str, delta: float, length: float, EI0: float, **fields
    ) -> Equilibrium:
        """A result for a solve that did not succeed: NaN wrench and tip angle, no shape.

        ``fields`` sets any other attribute (``residual``, ``jumped``, ``events``, ``contact``).
        """
        nan2 = np.full(2, np.nan)
        base = dict(
            contact="none",
            contacts=(),
            contact_length=math.nan,
            s=np.zeros(0),
            x=np.zeros(0),
            y=np.zeros(0),
            phi=np.zeros(0),
        )
        base.update(fields)
        return cls(
            success=False,
            status=int(status),
            message=message,
            base_force=nan2,
            base_moment=math.nan,
            tip_angle=math.nan,
            delta=delta,
            length=length,
            EI0=EI0,
            **base,
        )

    # nondimensional views -------------------------------------------------
    @property
    def f(self) -> np.ndarray:
        """Base force over ``EI0 / L**2``."""
        return self.base_force * self.length**2 / self.EI0

    @property
    def m(self) -> float:
        """Base moment over ``EI0 / L``."""
        return self.base_moment * self.length / self.EI0

    @property
    def t(self) -> float:
        """Axial base force ``n_x L**2 / EI0`` (the thesis's ``t``)."""
        return float(self.f[0])

    @property
    def t_over_tE(self) -> float:
        """``t / t_E`` with the Euler load ``t_E = pi**2 / 4`` (Table 4.1's ``t_c``)."""
        return self.t / (math.pi**2 / 4.0)

    def summary(self) -> dict:
        """A JSON-ready dictionary of the scalar results (SI and nondimensional)."""
        return {
            "success": bool(self.success),
            "message": self.message,
            "contact": self.contact,
            "delta_m": float(self.delta),
            "base_force_N": [float(v) for v in self.base_force],
            "base_moment_Nm": float(self.base_moment),
            "f": [float(v) for v in self.f],
            "m": float(self.m),
            "t_over_tE": float(self.t_over_tE),
            "contact_length_m": float(self.contact_length),
            "tip_angle_rad": float(self.tip_angle),
            "jumped": bool(self.jumped),
            "contacts": [
                {
                    "kind": c.kind,
                    "s_m": float(c.s),
                    "interval_m": None if c.interval is None else [float(v) for v in c.interval],
                    "force_N": [float(v) for v in c.force],
                }
                for c in self.contacts
            ],
            "events": [[k, float(d)] for k, d in self.events],
        }
