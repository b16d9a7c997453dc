"""One exception type for every problem a user can cause (bad parameter, bad file, bad option).

``LifterError`` is a ``ValueError``, so ``except ValueError`` keeps working; the command line
turns it into a one-line message on stderr and a non-zero exit code.
"""


class LifterError(ValueError):
    """A bad parameter, file or option, with a message that names it."""


def require(condition: bool, message: str) -> None:
    """Raise :class:`LifterError` with ``message`` unless ``condition`` holds."""
    if not condition:
        raise LifterError(message)


def require_finite(name: str, value) -> float:
    """Return ``value`` as a float, or raise naming ``name`` if it is not a finite number."""
    import math

    try:
        x = float(value)
    except (TypeError, ValueError):
        raise LifterError(f"{name} must be a number, got {value!r}") from None
    if not math.isfinite(x):
        raise LifterError(f"{name} must be finite, got {x}")
    return x


def require_positive(name: str, value) -> float:
    """Return ``value`` as a float, or raise naming ``name`` if it is not finite and > 0."""
    x = require_finite(name, value)
    if x <= 0:
        raise LifterError(f"{name} must be > 0, got {x}")
    return x
