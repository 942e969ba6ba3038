"""Command line: ``whisker press``, ``whisker transition`` and the optional sub-commands.

Usage::

    whisker press                                  # rat C2 whisker, plate at 30 deg, delta = 0.3 L
    whisker press --angle 30deg --delta 0.4L --plot shape.png
    whisker press --length 1 --EI 1 --angle pi/6 --delta 0.3 --json
    whisker press --length 0.05 --E 3.3e9 --base-radius 50e-6 --tip-radius 3e-6 --parabola 20 --delta 5mm
    whisker transition --angle 30deg --length 1 --EI 1

Units are SI.  Angles are given in rad (``0.5``, ``0.5rad``), in degrees
(``30deg``) or as a multiple of pi (``pi/6``, ``-pi/4``, ``2pi/9``); a negative
angle needs the ``=`` form, ``--angle=-20deg``.  Displacements are in m
(``0.01``, ``0.01m``), in mm (``10mm``) or as a fraction of the whisker length
(``0.4L``).

Exit codes: 0 on success, 1 if the solver did not converge (its message is
printed), 2 for bad input (the message names the parameter).

Other sub-commands are registered when their modules import:
``whisker.mujoco.cli`` (``validate``) and ``whisker.cli_path`` (``path``).
Each has ``add_parser(subparsers)`` and sets ``func`` to a function of the
parsed arguments returning the exit code.
"""

from __future__ import annotations

import argparse
import importlib
import json
import math
import os
import re
import sys
from collections.abc import Sequence

from .equilibrium import Equilibrium
from .surfaces import Plate
from .whisker import Whisker

__all__ = ["build_parser", "build_whisker", "main", "parse_angle", "parse_delta", "resolve_delta"]

#: The whisker used when no whisker option is given.
DEFAULT_WHISKER = "rat-C2"
#: Default plate angle and displacement of ``whisker press``.
DEFAULT_ANGLE = "30deg"
DEFAULT_DELTA = "0.3L"
#: Euler load of the uniform straight whisker, nondimensional (the thesis's ``t_E``).
T_EULER = math.pi**2 / 4.0

#: Optional sub-command modules: (module, names of missing modules that mean "not available").
_OPTIONAL_COMMANDS = (
    ("whisker.mujoco.cli", ("whisker.mujoco", "whisker.mujoco.cli", "mujoco")),
    ("whisker.cli_path", ("whisker.cli_path",)),
)

_UNUM = r"(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?"
_NUM = rf"[+-]?{_UNUM}"
_PI_RE = re.compile(rf"^(?P<sign>[+-]?)(?P<k>{_UNUM})?\*?pi(?:/(?P<d>{_UNUM}))?$")

_REGIME_HELP = {
    "none": "the plate does not touch the whisker",
    "tip": "the tip touches the plate",
    "body": "one point along the whisker touches the plate; the distal part is free",
    "line": "a length lies flat on the plate",
    "multi": "several contacts at once",
}


# ----------------------------------------------------------------------------- parsing
def parse_angle(text: str) -> float:
    """Plate angle from text, in rad.

    Parameters
    ----------
    text : str
        ``"30deg"`` (also ``"30°"``), ``"0.5"`` or ``"0.5rad"`` (rad), or a
        multiple of pi: ``"pi/6"``, ``"-pi/4"``, ``"2pi/9"``, ``"2*pi/9"``.

    Returns
    -------
    float
        The angle in rad, ``-pi/2 < angle < pi/2``.

    Raises
    ------
    ValueError
        If the text is not an angle or the angle is outside ``(-pi/2, pi/2)``.

    Examples
    --------
    >>> round(parse_angle("30deg"), 12) == round(math.pi / 6, 12)
    True
    >>> parse_angle("pi/4") == math.pi / 4
    True
    """
    raw = str(text)
    t = raw.strip().lower().replace(" ", "")
    value: float | None = None
    for suffix, factor in (("deg", math.pi / 180.0), ("°", math.pi / 180.0), ("rad", 1.0), ("", 1.0)):
        if suffix and not t.endswith(suffix):
            continue
        body = t[: len(t) - len(suffix)] if suffix else t
        if re.fullmatch(_NUM, body):
            value = float(body) * factor
            break
        m = _PI_RE.match(body)
        if m and suffix in ("", "rad"):
            k = float(m.group("k")) if m.group("k") else 1.0
            d = float(m.group("d")) if m.group("d") else 1.0
            if d == 0.0:
                break
            value = (-1.0 if m.group("sign") == "-" else 1.0) * k * math.pi / d
            break
    if value is None or not math.isfinite(value):
        raise ValueError(
            "angle must be in rad ('0.5', '0.5rad'), degrees ('30deg') or a multiple of pi ('pi/6'), "
            f"got {raw!r}"
        )
    if not abs(value) < math.pi / 2:
        raise ValueError(
            f"angle must satisfy -pi/2 < angle < pi/2 (-90deg < angle < 90deg), got {raw!r} "
            f"= {math.degrees(value):.6g} deg"
        )
    return value


def parse_delta(text: str) -> tuple[float, str]:
    """Plate displacement from text: ``(value, unit)`` with unit ``"m"`` or ``"L"``.

    Parameters
    ----------
    text : str
        ``"0.01"`` or ``"0.01m"`` (m), ``"10mm"`` (mm, returned in m) or
        ``"0.4L"`` (a fraction of the whisker length).

    Returns
    -------
    value : float
    unit : str
        ``"m"``, or ``"L"`` for a fraction of the length (see :func:`resolve_delta`).

    Raises
    ------
    ValueError
        If the text is not a finite number with one of those suffixes.  The
        sign and the range are checked by the solver, which knows the reach.

    Examples
    --------
    >>> parse_delta("0.4L"), parse_delta("10mm"), parse_delta("0.3")
    ((0.4, 'L'), (0.01, 'm'), (0.3, 'm'))
    """
    raw = str(text)
    t = raw.strip().replace(" ", "")
    for suffix, unit, factor in (
        ("mm", "m", 1e-3),
        ("m", "m", 1.0),
        ("L", "L", 1.0),
        ("l", "L", 1.0),
        ("", "m", 1.0),
    ):
        if suffix and not t.endswith(suffix):
            continue
        body = t[: len(t) - len(suffix)] if suffix else t
        if re.fullmatch(_NUM, body) or body.lower() in ("nan", "inf", "-inf", "+inf"):
            value = float(body) * factor
            if not math.isfinite(value):
                break
            return value, unit
        break
    raise ValueError(
        f"delta must be a finite number in m ('0.01', '10mm') or a fraction of the whisker length ('0.4L'), "
        f"got {raw!r}"
    )


def resolve_delta(delta: tuple[float, str], whisker: Whisker) -> float:
    """Displacement in m of a parsed ``(value, unit)`` for ``whisker``.

    Raises
    ------
    ValueError
        If the displacement is negative (the upper limit, the reach, is
        checked by the solver).
    """
    value, unit = delta
    metres = value * whisker.length if unit == "L" else value
    if not metres >= 0.0:
        raise ValueError(f"delta must be >= 0 (m), got {metres:.6g} m")
    return metres


def _argtype(fn, name: str):
    """Wrap a parser so that argparse reports its ValueError as a bad value of ``name``."""

    def convert(text):
        try:
            return fn(text)
        except ValueError as e:
            raise argparse.ArgumentTypeError(str(e)) from None

    convert.__name__ = name
    return convert


def _rat_id(text: str) -> str:
    t = text.strip()
    m = re.match(r"^rat[-:_ ]?(.+)$", t, flags=re.IGNORECASE)
    return m.group(1) if m else t


def build_whisker(args: argparse.Namespace) -> Whisker:
    """The :class:`Whisker` described by the whisker options of ``args``.

    With no whisker option this is the rat C2 preset.  ``--whisker ID`` picks
    another preset (``rat-C2``, ``rat:B1``, ``C2``, ``gamma``); ``--E``,
    ``--curvature`` or ``--parabola`` then override its modulus or its
    intrinsic shape.  ``--length`` with ``--EI`` or with ``--E`` and a radius
    (``--radius``, or ``--base-radius`` with an optional ``--tip-radius``)
    describes a custom whisker, straight unless ``--curvature`` or
    ``--parabola`` is given.

    Raises
    ------
    ValueError
        For contradictory or out-of-range options; the message names the option.
    """
    from .rat import DEFAULT_E, rat_geometry
    from .whisker import parabola_curvature

    geometric = {
        "--length": args.length,
        "--EI": args.EI,
        "--radius": args.radius,
        "--base-radius": args.base_radius,
        "--tip-radius": args.tip_radius,
    }
    given = [k for k, v in geometric.items() if v is not None]
    if args.curvature is not None and args.parabola is not None:
        raise ValueError("give --curvature or --parabola, not both")
    if args.tip_radius is not None and args.base_radius is None:
        raise ValueError("--tip-radius (m) needs --base-radius (m)")

    if not given:
        text = DEFAULT_WHISKER if args.whisker is None else args.whisker
        try:
            g = rat_geometry(_rat_id(text))
        except ValueError as e:
            raise ValueError(f"--whisker {text!r}: {e}") from None
        E = DEFAULT_E if args.E is None else args.E
        L = g["length_m"]
        if args.curvature is not None:
            curvature = args.curvature
        else:
            curvature = parabola_curvature(g["a_per_m"] if args.parabola is None else args.parabola, L)
        modified = args.E is not None or args.curvature is not None or args.parabola is not None
        return Whisker(
            L,
            E=E,
            base_radius=g["base_radius_m"],
            tip_radius=g["tip_radius_m"],
            curvature=curvature,
            name=f"rat-{g['name']}" + (" (modified)" if modified else ""),
        )

    if args.whisker is not None:
        raise ValueError(
            f"--whisker cannot be combined with {', '.join(given)}: give a preset or a custom whisker"
        )
    if args.length is None:
        raise ValueError(f"--length (m, > 0) is required with {', '.join(given)}")
    curvature: float | object = 0.0
    if args.curvature is not None:
        curvature = args.curvature
    elif args.parabola is not None:
        curvature = parabola_curvature(args.parabola, args.length)
    return Whisker(
        args.length,
        args.EI,
        E=args.E,
        radius=args.radius,
        base_radius=args.base_radius,
        tip_radius=args.tip_radius,
        curvature=curvature,
    )


def add_whisker_arguments(p: argparse.ArgumentParser, default: str = "the rat C2 preset") -> None:
    """Add the whisker options that :func:`build_whisker` reads to the parser ``p``."""
    g = p.add_argument_group(
        f"whisker (default: {default})",
        "A preset (--whisker), or a custom whisker: --length with --EI, or with --E and --radius "
        "or --base-radius [--tip-radius] (a cone). All SI.",
    )
    g.add_argument(
        "--whisker", metavar="ID", help="rat preset: rat-C2, rat-B1, rat-gamma, ... (default rat-C2)"
    )
    g.add_argument("--length", type=float, metavar="L", help="arc length, m")
    g.add_argument("--EI", type=float, metavar="EI", help="bending rigidity, N·m² (uniform)")
    g.add_argument(
        "--E", type=float, metavar="E", help="Young's modulus, Pa (also overrides a preset's 3.3e9)"
    )
    g.add_argument("--radius", type=float, metavar="R", help="uniform radius, m")
    g.add_argument("--base-radius", type=float, metavar="RB", help="radius at the base, m (cone)")
    g.add_argument(
        "--tip-radius", type=float, metavar="RT", help="radius at the tip, m (cone; default = base)"
    )
    g.add_argument(
        "--curvature", type=float, metavar="K", help="uniform intrinsic curvature, 1/m (+ curls to +y)"
    )
    g.add_argument("--parabola", type=float, metavar="A", help="rest shape y = A x², A in 1/m")


def whisker_given(args: argparse.Namespace) -> bool:
    """True if any whisker option of :func:`add_whisker_arguments` was given."""
    names = ("whisker", "length", "EI", "E", "radius", "base_radius", "tip_radius", "curvature", "parabola")
    return any(getattr(args, k) is not None for k in names)


def _whisker_options() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(add_help=False)
    add_whisker_arguments(p)
    q = p.add_argument_group("plate")
    q.add_argument(
        "--angle",
        type=_argtype(parse_angle, "angle"),
        default=parse_angle(DEFAULT_ANGLE),
        metavar="ANGLE",
        help="plate inclination alpha: 30deg, 0.5 or 0.5rad (rad), pi/6; |alpha| < 90deg; negative: "
        f"--angle=-20deg (default {DEFAULT_ANGLE})",
    )
    q.add_argument(
        "--gap", type=float, default=0.0, metavar="G", help="gap to the undeformed whisker, m (default 0)"
    )
    o = p.add_argument_group("output")
    o.add_argument(
        "--plot", metavar="FILE", help="write the deformed shape and the plate to FILE (.png, .pdf, .svg)"
    )
    o.add_argument(
        "--json", action="store_true", help="print a JSON record (inputs and results) instead of text"
    )
    return p


# ----------------------------------------------------------------------------- output
def _finite(obj):
    """Replace non-finite floats by None, recursively, for strict JSON."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: _finite(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_finite(v) for v in obj]
    return obj


def _whisker_record(w: Whisker) -> dict:
    return {
        "name": w.name,
        "length_m": w.length,
        "EI0_Nm2": w.EI0,
        "E_Pa": w.E,
        "base_radius_m": w.base_radius,
        "tip_radius_m": w.tip_radius,
        "straight": w.is_straight,
        "uniform": w.is_uniform,
    }


def _describe_whisker(w: Whisker) -> str:
    parts = [f"L = {w.length:.6g} m", f"EI0 = {w.EI0:.6g} N·m²"]
    if w.E is not None:
        parts.append(f"E = {w.E:.4g} Pa")
    if w.base_radius is not None:
        if w.tip_radius is not None and w.tip_radius != w.base_radius:
            parts.append(f"radius {w.base_radius:.4g} -> {w.tip_radius:.4g} m")
        else:
            parts.append(f"radius {w.base_radius:.4g} m")
    parts.append("straight" if w.is_straight else "curved")
    return f"{w.name or 'custom'}: " + ", ".join(parts)


def _describe_plate(plate: Plate) -> str:
    return f"angle = {math.degrees(plate.angle):.6g} deg ({plate.angle:.6g} rad), gap = {plate.gap:.6g} m"


def _wrench_lines(eq: Equilibrium) -> list[str]:
    F, M, f = eq.base_force, eq.base_moment, eq.f
    return [
        "base wrench (exerted by the whisker on its base; base frame: x along the base tangent, M ccw +)",
        f"  SI              Fx = {F[0]:.6e} N   Fy = {F[1]:.6e} N   M = {M:.6e} N·m",
        f"  nondimensional  fx = {f[0]:.6f}   fy = {f[1]:.6f}   m = {eq.m:.6f}   t/t_E = {eq.t_over_tE:.6f}",
        "                  (f = F L²/EI0, m = M L/EI0, t = fx, t_E = pi²/4)",
    ]


def _report(eq: Equilibrium, w: Whisker, plate: Plate) -> list[str]:
    L = w.length
    lines = [
        f"whisker   {_describe_whisker(w)}",
        f"plate     {_describe_plate(plate)}",
        f"delta     {eq.delta:.6g} m ({eq.delta / L:.6g} L)",
        f"status    {'success' if eq.success else 'FAILED'}: {eq.message}",
    ]
    if not eq.success:
        lines.append("          (no equilibrium: regime, base wrench and contacts are not available)")
        lines += _event_lines(eq, L)
        return lines
    lines.append(f"regime    {eq.contact} ({_REGIME_HELP.get(eq.contact, '')})")
    if eq.contact == "line":
        lines.append(
            f"          length on the plate b = {eq.contact_length:.6g} m ({eq.contact_length / L:.6g} L)"
        )
    lines.append(f"tip angle {eq.tip_angle:.6f} rad")
    lines += _wrench_lines(eq)
    if eq.contacts:
        lines.append("contacts  (force the plate exerts on the whisker)")
        for c in eq.contacts:
            where = (
                f"s = {c.interval[0]:.6g} .. {c.interval[1]:.6g} m"
                if c.interval is not None
                else f"s = {c.s:.6g} m"
            )
            lines.append(
                f"  {c.kind:<8}{where}  at ({c.position[0]:.6g}, {c.position[1]:.6g}) m  "
                f"force ({c.force[0]:.6e}, {c.force[1]:.6e}) N"
            )
    else:
        lines.append("contacts  none")
    lines += _event_lines(eq, L)
    if eq.jumped:
        lines.append("note      the branch from rest folded before this delta: the whisker jumped")
    return lines


def _event_lines(eq: Equilibrium, L: float) -> list[str]:
    if not eq.events:
        return []
    lines = ["events    on the way from rest"]
    for name, d in eq.events:
        lines.append(f"  {name:<12} at delta = {d:.6g} m ({d / L:.6g} L)")
    return lines


def _plot(path: str, eq: Equilibrium, w: Whisker, plate: Plate, quiet: bool) -> None:
    from .plotting import save_equilibrium_plot

    if len(eq.x) == 0:
        print(f"no shape to plot ({eq.message}); {path} not written", file=sys.stderr)
        return
    save_equilibrium_plot(path, eq, w, plate)
    print(f"wrote {path}", file=sys.stderr if quiet else sys.stdout)


# ----------------------------------------------------------------------------- commands
def run_press(args: argparse.Namespace) -> int:
    """``whisker press``: one equilibrium; returns the exit code (0, or 1 if the solve failed)."""
    from .solve import press

    w = build_whisker(args)
    plate = Plate(args.angle, args.gap)
    delta = resolve_delta(args.delta, w)
    eq = press(w, plate, delta)
    if args.json:
        inputs = {
            "command": "press",
            "whisker": _whisker_record(w),
            "angle_rad": plate.angle,
            "angle_deg": math.degrees(plate.angle),
            "gap_m": plate.gap,
            "delta_m": delta,
            "delta_over_L": delta / w.length,
        }
        print(json.dumps(_finite({"inputs": inputs, **eq.summary()}), indent=2))
    else:
        print("\n".join(_report(eq, w, plate)))
    if args.plot:
        _plot(args.plot, eq, w, plate, quiet=args.json)
    if not eq.success:
        print(f"whisker press: solve failed: {eq.message}", file=sys.stderr)
        return 1
    return 0


def run_transition(args: argparse.Namespace) -> int:
    """``whisker transition``: where tip contact ends on the branch from rest; returns the exit code."""
    from .solve import press, transition

    w = build_whisker(args)
    plate = Plate(args.angle, args.gap)
    delta_c, eq = transition(w, plate)
    L = w.length
    after = None
    try:  # which regime follows: press just past the transition
        beyond = press(w, plate, delta_c + 1e-7 * L)
        after = beyond.contact if beyond.success else None
    except ValueError:
        pass
    to = f"tip->{after}" if after and after != "tip" else "end of tip contact"
    if args.json:
        inputs = {
            "command": "transition",
            "whisker": _whisker_record(w),
            "angle_rad": plate.angle,
            "angle_deg": math.degrees(plate.angle),
            "gap_m": plate.gap,
        }
        out = {
            "inputs": inputs,
            "transition": to,
            "delta_c_m": delta_c,
            "delta_c_over_L": delta_c / L,
            "t_over_tE": eq.t_over_tE,
            "equilibrium": eq.summary(),
        }
        print(json.dumps(_finite(out), indent=2))
    else:
        lines = [
            f"whisker    {_describe_whisker(w)}",
            f"plate      {_describe_plate(plate)}",
            f"transition {to}",
            f"delta_c    {delta_c:.6g} m = {delta_c / L:.6f} L",
            f"t/t_E      {eq.t_over_tE:.6f}   (t = Fx L²/EI0 at the base, t_E = pi²/4)",
            f"tip angle  {eq.tip_angle:.6f} rad",
            f"status     {'success' if eq.success else 'FAILED'}: {eq.message}",
        ]
        print("\n".join(lines + _wrench_lines(eq)))
    if args.plot:
        _plot(args.plot, eq, w, plate, quiet=args.json)
    if not eq.success:
        print(f"whisker transition: solve failed: {eq.message}", file=sys.stderr)
        return 1
    return 0


# ----------------------------------------------------------------------------- entry point
def build_parser() -> argparse.ArgumentParser:
    """The ``whisker`` argument parser, with ``press``, ``transition`` and the optional sub-commands."""
    parser = argparse.ArgumentParser(
        prog="whisker",
        description="A whisker pressed by a flat plate: base force and moment from the planar elastica.",
        epilog="Run 'whisker COMMAND --help' for the options of a command.",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    common = _whisker_options()
    p = sub.add_parser(
        "press",
        parents=[common],
        help="one equilibrium: base wrench, contact regime, contacts",
        description="Press a whisker with a plate moved delta toward the base; print the base force and "
        "moment (SI and nondimensional), the contact regime and the contacts.",
        epilog="Exit codes: 0 success, 1 the solver did not converge, 2 bad input.",
    )
    p.add_argument(
        "--delta",
        type=_argtype(parse_delta, "delta"),
        default=parse_delta(DEFAULT_DELTA),
        metavar="DELTA",
        help="plate displacement toward the base: in m (0.01, 0.01m), mm (10mm) or as a fraction of the "
        f"whisker length (0.4L); default {DEFAULT_DELTA}",
    )
    p.set_defaults(func=run_press)
    t = sub.add_parser(
        "transition",
        parents=[common],
        help="where tip contact ends: delta_c and t/t_E (thesis Table 4.1)",
        description="Find the displacement delta_c where tip contact turns into line contact (or body/multi "
        "contact for curved whiskers) on the loading path from rest, and the axial base force t/t_E there.",
    )
    t.set_defaults(func=run_transition)
    for module, absent in _OPTIONAL_COMMANDS:
        try:
            mod = importlib.import_module(module)
        except ModuleNotFoundError as e:
            if e.name in absent:
                continue
            raise
        mod.add_parser(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``whisker`` command line.

    Parameters
    ----------
    argv : sequence of str, optional
        Arguments without the program name; ``sys.argv[1:]`` if omitted.

    Returns
    -------
    int
        Exit code: 0 on success, 1 if the solver did not converge, 2 on bad
        input (an argparse error, or a ``ValueError`` from the library, whose
        message is printed without a traceback).
    """
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as e:  # argparse: --help (0) or a usage error (2)
        return e.code if isinstance(e.code, int) else (0 if e.code is None else 2)
    try:
        return int(args.func(args))
    except ValueError as e:
        print(f"whisker {args.command}: error: {e}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # e.g. piped into head: stop quietly
        try:
            sys.stdout = open(os.devnull, "w")  # noqa: SIM115 - avoid a second error at interpreter exit
        except OSError:
            pass
        return 1


if __name__ == "__main__":
    raise SystemExit(main())
