"""The one exception that bad user input raises."""


class ScenarioError(ValueError):
    """Invalid scenario input, naming the offending field.

    Parameters
    ----------
    field : str
        Dotted path of the field in the scenario, e.g. ``proposed.stiff``.
    message : str
        What is wrong with it.
    """

    def __init__(self, field, message):
        super().__init__(f"{field}: {message}")
        self.field = field
        self.message = message
