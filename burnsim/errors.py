"""Errors that are the user's to fix: the CLI prints them and exits with status 2."""


class BurnsimError(Exception):
    """A problem with the input or the run that a user can act on (no traceback)."""


class UsageError(BurnsimError, TypeError):
    """A Python call given the wrong kind of argument (a string where a list belongs)."""


class NonFiniteStateError(BurnsimError):
    """The simulation produced a NaN or infinite value."""

    def __init__(self, what: str, step: int, time: float, where: str):
        self.what, self.step, self.time, self.where = what, step, time, where
        super().__init__(
            f"{what} became non-finite at step {step} (t = {time:.4f} s), {where}"
        )


class UnphysicalStateError(NonFiniteStateError):
    """The state left a physical bound (a spring stretched past what any sheet survives)
    or a solver did not converge: stopped like a non-finite state, with where and when."""

    def __init__(self, what: str, step: int, time: float, where: str):
        self.what, self.step, self.time, self.where = what, step, time, where
        BurnsimError.__init__(self, f"{what} at step {step} (t = {time:.4f} s), {where}")


class NotConvergedError(BurnsimError):
    """A solver that stopped short of its tolerance; the run adds its step and time."""

    def __init__(self, what: str, where: str):
        self.what, self.where = what, where
        super().__init__(f"{what}, {where}")
