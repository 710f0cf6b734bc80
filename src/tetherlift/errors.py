"""Errors a user is meant to read: each carries one message that names the cause."""


class TetherliftError(Exception):
    """Base of every error the package raises on purpose."""


class ConfigError(TetherliftError, ValueError):
    """A parameter or scenario field is invalid. The message names the field and the reason."""


class SimulationDiverged(TetherliftError, RuntimeError):
    """The state became non-finite. The message names the step, the time and the quantity.

    Attributes
    ----------
    step : int
        Index of the step whose result was non-finite (the state before it is kept).
    quantity : str
        Name of the first non-finite quantity found.
    """

    def __init__(self, step: int, time_s: float, quantity: str) -> None:
        self.step = step
        self.time_s = time_s
        self.quantity = quantity
        super().__init__(
            f"simulation diverged at step {step} (t = {time_s:.3f} s): {quantity} is not finite"
        )
