"""Errors that the CLI reports as one line with exit code 2; anything else is a bug."""


class FddError(Exception):
    """Base class of the errors a user can fix by changing an input."""


class ConfigError(FddError):
    """A configuration file or value is missing, malformed or out of range."""


class DataContractError(FddError):
    """A data file is missing, corrupt, truncated or not of the expected schema."""
