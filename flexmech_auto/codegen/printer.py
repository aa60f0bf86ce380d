"""C99 printing of SymPy expressions for AUTO user files (PyDy's printer pattern).

Symbols print as named C locals (the caller gives the map), integer powers as products,
and pi as FM_PI (fm_support.h: M_PI is not C99).  Pure: expressions in, strings out.
"""

from __future__ import annotations

import re
from typing import Mapping

import sympy as sp
from sympy.printing.c import C99CodePrinter

# Identifiers a model symbol may not take as a C local: C keywords, names from math.h
# that the generated code calls or that glibc declares (gamma, y0, j1 ...), and names
# the AUTO hooks use for their own arguments.
RESERVED_C_NAMES = frozenset(
    """auto break case char const continue default do double else enum extern float for goto
    if inline int long register restrict return short signed sizeof static struct switch
    typedef union unsigned void volatile while
    sin cos tan asin acos atan atan2 sinh cosh tanh exp log log10 pow sqrt fabs floor ceil
    gamma lgamma tgamma y0 y1 yn j0 j1 jn erf erfc signbit
    ndim u icp par ijac f dfdu dfdp t nbc u0 u1 fb dbc nint uold udot upold fi dint fs
    x res jac ctx status work ipiv A b""".split()
)

_IDENT = re.compile(r"[^0-9A-Za-z_]")


def c_identifier(name: str) -> str:
    """A valid C local named after `name` (a trailing underscore avoids reserved names)."""
    ident = _IDENT.sub("_", name)
    if ident[0].isdigit():
        ident = "_" + ident
    return ident + "_" if ident in RESERVED_C_NAMES else ident


class AutoCCodePrinter(C99CodePrinter):
    """C99 printer with model symbols mapped to C locals.

    Parameters
    ----------
    names : mapping Symbol -> str
        The C spelling of every free symbol the printed expressions may contain.
    """

    def __init__(self, names: Mapping[sp.Symbol, str]):
        # no math.h macros (M_2_PI, M_SQRT2 ...): they are POSIX, not C99
        super().__init__({"math_macros": {}})
        self._names = dict(names)

    def _print_Symbol(self, expr):
        try:
            return self._names[expr]
        except KeyError:
            raise KeyError(f"symbol {expr} has no C name (known: {sorted(map(str, self._names))})") from None

    def _print_Pi(self, expr):
        return "FM_PI"

    def _print_Pow(self, expr):
        base, exp = expr.as_base_exp()
        if exp.is_Integer and 2 <= int(exp) <= 4:
            factor = self.parenthesize(base, sp.printing.precedence.PRECEDENCE["Mul"])
            return "(" + "*".join([factor] * int(exp)) + ")"
        if exp.is_Integer and -4 <= int(exp) <= -1:
            return "1.0/(" + self._print(base ** (-exp)) + ")"
        return super()._print_Pow(expr)

    def _print_Rational(self, expr):
        return f"{expr.p}.0/{expr.q}.0"

    def _print_Integer(self, expr):
        return f"{int(expr)}"


def render_assignments(
    lines: list[tuple[str, sp.Expr]], printer: AutoCCodePrinter, indent: str = "    ", declare: bool = False
) -> str:
    """``target = expr;`` lines (``const double target = expr;`` with `declare`)."""
    prefix = "const double " if declare else ""
    return "\n".join(f"{indent}{prefix}{target} = {printer.doprint(expr)};" for target, expr in lines)
