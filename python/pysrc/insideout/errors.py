"""The exceptions insideout raises. Each carries the Rust message unchanged.

Every one is an :class:`InsideoutError`, and also the builtin that fits, so ``except ValueError``
catches a bad config or action and ``except RuntimeError`` a call out of order.
"""

from __future__ import annotations

__all__ = [
    "InsideoutError",
    "ConfigError",
    "ActionError",
    "ObservationError",
    "ResetNeeded",
    "SimulationError",
]


class InsideoutError(Exception):
    """Base class of every insideout error; also raised for an internal error (a bug)."""


class ConfigError(InsideoutError, ValueError):
    """A configuration value, file or argument was rejected; the message names the field,
    e.g. ``invalid config: `sensors.fov` = 3.2: ...``."""


class ActionError(InsideoutError, ValueError):
    """An action is outside the action space (wrong shape, out of range, NaN)."""


class ObservationError(InsideoutError, ValueError):
    """An observation handed to :meth:`insideout.Twin.associate` (or ``env.associate``) lacks a
    key or has another dtype or shape than the observation space's; the message names the key,
    e.g. ``invalid observation: `origins` must have shape (48, 3), got (48,)``."""


class ResetNeeded(InsideoutError, RuntimeError):
    """``step()`` was called before ``reset()``, after the episode ended, or after a failed call."""


class SimulationError(InsideoutError, RuntimeError):
    """The physics produced a non-finite state (should never happen); reset to go on."""
