"""flexmech-auto: stability of high-speed flexible mechanisms with AUTO-07p.

For example::

    import flexmech_auto as fm
    c = fm.curve("slider_crank", R1=0.04, M=2, mu1=0.085, V_min=0.1, V_max=1.35, out="c")
    c.events, c.plot(), fm.load_curve("c")
    b = fm.boundaries("slider_crank", M=2, mu1=0.085, R1=(0.01, 0.25), V_min=0.2, V_max=1.4)

Re-exports only (the API is `flexmech_auto.api`).  The pipeline (Beale & Lee 1996, J. Sound Vib. 192(5) 941-957):
mechanism energies and constraints -> Lagrange equations with multipliers (eq. 10-14) ->
C user file for AUTO with the partitioned FUNC of section 3 -> periodic-orbit continuation
-> fort.7/8/9 -> resonance curves and stability boundaries.
"""

__version__ = "0.1.0"

from importlib import import_module  # noqa: E402

# Where each re-exported name lives.  They load on first use (PEP 562), so that a warm
# `flexmech curve` imports what the curve needs and not the maps, rigs and studies: the
# CLI's `import flexmech_auto` took 0.6 s of a 2.2 s call on a loaded machine.
_WHERE = {
    **dict.fromkeys(("ParseError", "read_constants", "read_fort7", "read_fort8", "read_fort9", "solution_by_label",
                     "write_constants"), "fortfiles"),
    **dict.fromkeys(("AutoInstall", "RunResult", "build_executable", "run_auto"), "runner"),
    **dict.fromkeys(("Rig", "SliderCrankRig", "load_rig", "paper_experiment_rig", "paper_rig"), "physical"),
    **dict.fromkeys(("BoundaryMap", "CascadeMap", "Curve", "boundaries", "cascade", "curve", "load_curve", "simulate"),
                    "api"),
    "model_rig": "continuation.rig",
    "safe_speeds": "studies.safe_speeds",
}

__all__ = ["AutoInstall", "BoundaryMap", "CascadeMap", "Curve", "cascade", "ParseError", "RunResult", "SliderCrankRig", "boundaries",
           "build_executable", "curve", "load_curve", "paper_experiment_rig", "read_constants", "read_fort7",
           "read_fort8", "read_fort9", "run_auto", "simulate", "solution_by_label", "write_constants", "__version__",
           "Rig", "load_rig", "paper_rig", "model_rig", "safe_speeds"]


def __getattr__(name: str):
    if name in _WHERE:
        value = getattr(import_module(f"{__name__}.{_WHERE[name]}"), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(__all__))
