"""Errors that are the user's to fix: the CLI prints them and exits with status 2."""


class BurnsimError(Exception):
    """A problem with the input or the run that a user can act on (no traceback)."""


class NonFiniteStateError(BurnsimError):
    """The simulation produced a NaN or infinite value."""

    def __init__(self, what: str, step: int, time: float, where: str):
        self.what, self.step, self.time, self.where = what, step, time, where
        super().__init__(
            f"{what} became non-finite at step {step} (t = {time:.4f} s), {where}"
        )
