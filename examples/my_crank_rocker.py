"""A mechanism of your own: a crank-rocker with a flexible follower, built from parts.

    python examples/my_crank_rocker.py [OUT]
    flexmech curve examples/my_crank_rocker.py:build --set R1=0.16 --out mine

The linkage: a 40 mm crank, a rigid 300 mm coupler, a flexible 250 mm follower (the
reference link: lengths and masses are over its length L and its mass), pivots 280 mm
apart; coupler and follower of one steel section, so the coupler's mass is 1.2 follower
masses.  `build` returns the `Mechanism`; the package derives its equations, writes its
C and caches it by the file's content.  Any command takes ``FILE.py:build`` as its model.

The script computes the resonance curve of the follower's first bending mode against the
crank speed V (over the follower's first pinned-pinned frequency) at the design crank
length R1 = 40/250 = 0.16 into OUT/curve/, prints its folds and flips, and draws it into
OUT/my_crank_rocker.png.  OUT defaults to a new temporary directory.
"""
import argparse
import tempfile
from pathlib import Path

from flexmech_auto.mechanisms.parts import FlexibleLink, GroundPivot, RigidLink, parameter, single_loop

FOLLOWER_MM = 250.0           # the flexible link: L
CRANK_MM, COUPLER_MM, GROUND_MM = 40.0, 300.0, 280.0


def build(n_modes: int = 1, kinematics: str = "simplified"):
    """The crank-rocker, lengths over the follower's: R1 = 0.16, R2 = 1.2, R4 = 1.12."""
    return single_loop(
        "my_crank_rocker",
        # The coupler from the crank pin A to B, then the rocker from its pivot O4 to B.
        [RigidLink("phi2", "R2", mass="M2"),
         FlexibleLink("phi3", modes=n_modes, kinematics=kinematics)],
        GroundPivot("R4"),
        [parameter("R1", CRANK_MM / FOLLOWER_MM, "crank length over follower length", "a1 / L", lower=0.0),
         parameter("R2", COUPLER_MM / FOLLOWER_MM, "coupler length over follower length", "a2 / L", lower=0.0),
         parameter("M2", COUPLER_MM / FOLLOWER_MM, "coupler mass over follower mass", "m2 / (mbar L)", lower=0.0),
         parameter("R4", GROUND_MM / FOLLOWER_MM, "pivot distance over follower length", "a4 / L", lower=0.0),
         parameter("mu1", 0.02, "modal damping of the follower", lower=0.0, lower_inclusive=True)],
        description="A crank-rocker with a rigid coupler and a flexible follower (examples/my_crank_rocker.py).")


def main(out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    import flexmech_auto as fm

    model = f"{Path(__file__).resolve()}:build"
    c = fm.curve(model, R1=CRANK_MM / FOLLOWER_MM, V_min=0.1, V_max=1.35, amp_max=0.25, out=out / "curve")
    print(f"{len(c.V)} periodic orbits, {int(c.stable.sum())} stable; events:")
    for e in c.events:
        print(f"  {e.type}  V = {e.V:.4f}  amplitude = {e.amplitude:.4f}")
    fig, ax = plt.subplots(figsize=(7.0, 4.5))
    c.plot(ax=ax)
    ax.set_ylabel(r"follower mid-span deflection max$|\gamma|$ / L")
    ax.set_title("my crank-rocker: 40 / 300 / 250 / 280 mm, flexible follower")
    ax.grid(alpha=0.3)
    fig.savefig(out / "my_crank_rocker.png", dpi=100, bbox_inches="tight")
    for name in ("curve/curve.csv", "curve/events.json", "my_crank_rocker.png"):
        print(f"wrote {out / name}")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("out", nargs="?", help="output directory (default: a new temporary one)")
    args = parser.parse_args()
    out = Path(args.out) if args.out else Path(tempfile.mkdtemp(prefix="flexmech-my-crank-rocker-"))
    out.mkdir(parents=True, exist_ok=True)
    main(out)
