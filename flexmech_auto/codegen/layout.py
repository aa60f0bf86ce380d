"""Where each quantity of a model lives in AUTO's arrays: state U(i) and parameters PAR(i).

One `ModelLayout` per model, derived from its equations of motion, is shared by the C
renderer, the constants renderer and (through its names) every reader of AUTO output.
Slots are 0-based here; `auto_index` gives AUTO's 1-based numbers.
"""

from __future__ import annotations

from dataclasses import dataclass

# AUTO reserves PAR(11) for the period of a periodic orbit, overwrites PAR(12) with the
# torus angle during periodic continuation and uses PAR(14)-PAR(15) in some problem
# types (AUTO-07p manual, "Reserved parameters").  0-based slots 10..14 stay free of
# model parameters and output measures.
PERIOD_SLOT = 10
RESERVED_SLOTS = frozenset(range(10, 15))
# Names of the appended oscillator's state (AUTO demo frc): on its attracting circle
# XS = sin(u) and YC = cos(u), u the crank angle.
OSCILLATOR_NAMES = ("xs", "yc")


def auto_index(slot: int) -> int:
    """AUTO's 1-based index U(i) / PAR(i) of a 0-based slot."""
    return slot + 1


@dataclass(frozen=True)
class OutputMeasure:
    """A number PVLS computes from the whole periodic orbit and stores in a PAR slot.

    kind is ``"amplitude"`` (max |x| over the orbit), ``"max"`` or ``"min"``.
    """

    name: str
    kind: str
    coordinate: str
    slot: int
    description: str


@dataclass(frozen=True)
class ModelLayout:
    """The slots of a model's state and parameters in AUTO's U and PAR arrays.

    Attributes
    ----------
    state : tuple of str
        Names of U(1..NDIM): the independent coordinates, their speeds, then the
        oscillator (xs, yc).
    parameters : tuple of (name, slot)
        Model parameters, in PAR(1..).
    outputs : tuple of OutputMeasure
        Orbit measures written by PVLS.
    """

    state: tuple[str, ...]
    parameters: tuple[tuple[str, int], ...]
    outputs: tuple[OutputMeasure, ...]

    @property
    def ndim(self) -> int:
        return len(self.state)

    @property
    def npar(self) -> int:
        """NPAR: enough for every slot used, the period included."""
        return max([PERIOD_SLOT] + [s for _, s in self.parameters] + [o.slot for o in self.outputs]) + 1

    def parameter_slot(self, name: str) -> int:
        for pname, slot in self.parameters:
            if pname == name:
                return slot
        for out in self.outputs:
            if out.name == name:
                return out.slot
        if name == "PERIOD":
            return PERIOD_SLOT
        known = [p for p, _ in self.parameters] + [o.name for o in self.outputs] + ["PERIOD"]
        raise KeyError(f"unknown parameter {name!r}; known: {', '.join(known)}")

    @property
    def parnames(self) -> dict[int, str]:
        """AUTO's ``parnames`` (1-based index -> name)."""
        names = {auto_index(s): n for n, s in self.parameters}
        names.update({auto_index(o.slot): o.name for o in self.outputs})
        names[auto_index(PERIOD_SLOT)] = "PERIOD"
        return dict(sorted(names.items()))

    @property
    def unames(self) -> dict[int, str]:
        """AUTO's ``unames`` (1-based index -> name)."""
        return {auto_index(i): n for i, n in enumerate(self.state)}

    @property
    def amplitude_name(self) -> str:
        """The measure plotted on resonance curves: max |first independent coordinate|."""
        return self.outputs[0].name


def _free_slots():
    slot = 0
    while True:
        if slot not in RESERVED_SLOTS:
            yield slot
        slot += 1


def make_layout(independent: tuple[str, ...], speeds: tuple[str, ...], parameters: tuple[str, ...]) -> ModelLayout:
    """Assign slots: parameters first in PAR(1..), then for each independent coordinate
    its amplitude, max and min; never in the reserved PAR(11)-PAR(15).

    The first coordinate's amplitude is called ``AMPLITUDE`` (the paper's max |gamma|).
    """
    slots = _free_slots()
    params = tuple((name, next(slots)) for name in parameters)
    outputs = []
    for k, coord in enumerate(independent):
        amp_name = "AMPLITUDE" if k == 0 else f"AMP_{coord}"
        outputs.append(OutputMeasure(amp_name, "amplitude", coord, next(slots), f"max |{coord}| over the orbit"))
        outputs.append(OutputMeasure(f"MAX_{coord}", "max", coord, next(slots), f"max {coord} over the orbit"))
        outputs.append(OutputMeasure(f"MIN_{coord}", "min", coord, next(slots), f"min {coord} over the orbit"))
    state = tuple(independent) + tuple(speeds) + OSCILLATOR_NAMES
    return ModelLayout(state=state, parameters=params, outputs=tuple(outputs))
