"""The failures of AUTO and its toolchain: one class each, all of them `AutoError`."""


class AutoError(RuntimeError):
    """Base class of every failure of AUTO or its toolchain."""


class AutoNotFoundError(AutoError):
    """No usable AUTO-07p install was found; the message lists where we looked."""


class AutoBuildError(AutoError):
    """Compiling or linking a user file failed; the message quotes the compiler."""


class AutoTimeoutError(AutoError):
    """An AUTO run exceeded its time limit."""


class AutoRunError(AutoError):
    """An AUTO run crashed, exited non-zero or wrote no output."""
