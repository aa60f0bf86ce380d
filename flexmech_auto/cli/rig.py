"""Physical units on the `flexmech` command line: ``--rig FILE`` and ``--rpm``, which
curve, boundaries, cascade and simulate share (`add_rig_arguments`, `speed_options`), the
figure of a curve with rpm and mm as second axes.
"""

from __future__ import annotations

import argparse
from pathlib import Path


def add_rig_arguments(p: argparse.ArgumentParser, speeds: str = "range") -> None:
    """``--rig FILE`` and ``--rpm`` (a range ``a:b``, or for simulate speeds ``a:b:step``)."""
    p.add_argument("--rig", default=None, metavar="FILE",
                   help="the mechanism in physical units (a TOML or JSON rig: lengths, sections, masses, damping, "
                        "the crank's rpm): sets every parameter it covers (--set wins); rpm and mm go beside V and "
                        "the amplitude in the CSV files, events.json and the figure")
    if speeds == "range":
        p.add_argument("--rpm", default=None, metavar="A:B",
                       help="with --rig: the crank's speed range in rev/min (default the rig's rpm; either replaces "
                            "--V-min/--V-max)")
    else:
        p.add_argument("--rpm", default=None, metavar="A:B:STEP",
                       help="with --rig: crank speeds in rev/min, a:b:step or a,b,c (instead of --V)")


def rpm_range(text: str) -> tuple[float, float]:
    """``a:b`` -> (a, b) rev/min, 0 < a < b."""
    try:
        nums = [float(x) for x in text.split(":")]
    except ValueError:
        raise ValueError(f"--rpm takes the crank's speed range a:b in rev/min, got {text!r}") from None
    if len(nums) != 2 or not 0 < nums[0] < nums[1]:
        raise ValueError(f"--rpm takes the crank's speed range a:b in rev/min with 0 < a < b, got {text!r}")
    return nums[0], nums[1]


def speed_options(args: argparse.Namespace, speeds: str = "range", parse_list=None) -> dict:
    """The API's speed and rig arguments from the command line: V_min and V_max without a
    rig; with one, ``rig`` and ``rpm`` (None: the rig's range; for simulate the speeds
    `parse_list` reads from ``--rpm a:b:step``)."""
    if getattr(args, "rig", None) is None:
        if getattr(args, "rpm", None) is not None:
            raise ValueError("--rpm gives crank speeds in rev/min, which need --rig FILE to convert to V")
        return {"V_min": args.V_min, "V_max": args.V_max} if speeds == "range" else {}
    if not Path(args.rig).is_file():
        raise ValueError(f"--rig {args.rig}: no such file")
    rpm = None if args.rpm is None else rpm_range(args.rpm) if speeds == "range" else parse_list(args.rpm, "--rpm")
    return {"rig": args.rig, "rpm": rpm}


def plot_curve(curve, out: Path, title: str) -> Path:
    """curve.png: with the rig the curve's events.json records, rpm and mm as second axes."""
    from ..continuation.rig import rig_of
    from ..plotting import plot_resonance_curves
    from ..plotting_rig import plot_curve_physical

    mapping = rig_of(out)
    if mapping is None:
        return plot_resonance_curves([curve], out / "curve.png", title)
    return plot_curve_physical([curve], out / "curve.png", title, mapping)


def mapping_of(args: argparse.Namespace, free=()):
    """The ``--rig`` of a command on its model (`continuation.rig.model_rig`; None without
    one); `free` the parameters a map ranges over."""
    if getattr(args, "rig", None) is None:
        return None
    from ..catalog import model_name
    from ..continuation.rig import model_rig
    from ..runner import AutoInstall

    return model_rig(model_name(args.model, args.modes, args.kinematics), args.rig,
                     AutoInstall.locate(args.auto_dir), free)
