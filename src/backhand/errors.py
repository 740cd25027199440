"""The one exception users see for bad input.

Every validation failure names the offending field (a parameter path such as
``racket.stringbed.initial_tension_n``, a command-line option, or a measurement name) and says
how to fix it. The command line prints it as a single line and exits with status 2.
"""


class InputError(ValueError):
    """Bad input from a user: a preset file, a parameter override, a command-line value."""

    def __init__(self, field: str, problem: str, fix: str | None = None):
        self.field = field
        self.problem = problem
        self.fix = fix
        message = f"{field}: {problem}"
        if fix:
            message += f" ({fix})"
        super().__init__(message)
