"""The identification package's one error: a bad input, named in the message."""


class IdentifyError(ValueError):
    """A bad joint, setting, sample series or recording; the message names the value."""


__all__ = ["IdentifyError"]
