"""Errors a user can cause. Each prints as one line naming file, component and field."""


class AnalogsimError(Exception):
    """Base of every error that the command line turns into a one-line message and exit 2."""

    def __init__(self, message, *, file=None, line=None, component=None, field=None):
        self.message = message
        self.file = file
        self.line = line
        self.component = component
        self.field = field
        super().__init__(self.one_line())

    def one_line(self):
        where = []
        if self.file:
            where.append(f"{_flat(self.file)}:{self.line}" if self.line else _flat(self.file))
        if self.component:
            where.append(f"component {_flat(self.component)}")
        if self.field:
            where.append(f"field {_flat(self.field)}")
        head = ": ".join(where)
        text = _flat(" ".join(str(self.message).split()))
        return f"{head}: {text}" if head else text


def _flat(text):
    """``text`` on one printable line: line breaks, tabs and other control characters (a
    terminal escape in a file name or a key) written as escapes."""
    text = str(text)
    if text.isprintable():
        return text
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


class PatchError(AnalogsimError):
    """A patch file that cannot be loaded or does not validate."""


class MachineError(AnalogsimError):
    """A patch that does not fit the machine description, or a bad description."""


class LoopError(AnalogsimError):
    """An algebraic loop that did not converge; names its members."""


class RunError(AnalogsimError):
    """A run that failed: NaN/inf signals, a bad mode sequence."""
