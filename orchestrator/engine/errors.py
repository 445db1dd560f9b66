"""The two kinds of failure: a configuration that cannot run, and a run that failed."""

from __future__ import annotations


class ConfigError(ValueError):
    """A study or system description with problems; raised before anything runs or is written.

    ``problems`` lists every problem found, each as ``"<place>: <what is wrong>"``.
    """

    def __init__(self, problems: list[str], source: str = ""):
        self.problems = list(problems)
        self.source = source
        head = f"{source}: " if source else ""
        n = len(self.problems)
        super().__init__(f"{head}{n} problem{'s' if n != 1 else ''}:\n" + "\n".join(f"  - {p}" for p in self.problems))


class SimulationError(RuntimeError):
    """An FMU failed during a run: which instance, at what time, with what status and log."""

    STATUS = {0: "OK", 1: "Warning", 2: "Discard", 3: "Error", 4: "Fatal", 5: "Pending"}

    def __init__(self, instance: str, time: float, status: int | str, log: list[str] | None = None, what: str = "doStep"):
        self.instance = instance
        self.time = float(time)
        self.status = self.STATUS.get(status, str(status)) if isinstance(status, int) else status
        self.log = list(log or [])
        self.what = what
        msg = f"instance {instance!r}: {what} returned {self.status} at t = {self.time:.6f} s"
        if self.log:
            msg += "\n  FMU log:\n" + "\n".join(f"    {line}" for line in self.log[-10:])
        super().__init__(msg)
