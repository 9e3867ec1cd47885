"""The error every layer may raise about its input: imported from here, below all of them."""


class ConfigError(ValueError):
    """A bad key or value; the message names the key."""
