"""The one exception family of the scenarios package."""


class ScenarioError(ValueError):
    """Bad scenario input or a scenario that cannot be run; the message is one line naming the
    value, its unit and the valid range."""
