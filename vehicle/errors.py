"""The vehicle package's one exception family."""


class VehicleError(ValueError):
    """Bad vehicle parameters or model input; the message names the value, its unit and the valid
    range (and, for a file, the file and the key)."""
