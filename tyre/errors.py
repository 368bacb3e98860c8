"""The tyre package's one exception family."""


class TyreError(ValueError):
    """Bad tyre input or coefficient file; the message names the value, its unit and the valid range."""
