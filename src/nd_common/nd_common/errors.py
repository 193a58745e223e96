"""Root exception of the project; every subsystem raises a subclass carrying context."""

from __future__ import annotations


class NdError(Exception):
    """Base class of every error the nd_* packages raise on purpose.

    ``context`` holds the facts a user needs to fix the problem (a parameter name, a topic,
    a file path, a stamp); it is rendered after the message.
    """

    def __init__(self, message: str, **context: object) -> None:
        self.message = message
        self.context = context
        super().__init__(self.__str__())

    def __str__(self) -> str:
        if not self.context:
            return self.message
        details = ", ".join(f"{key}={value!r}" for key, value in self.context.items())
        return f"{self.message} ({details})"


class ConfigError(NdError):
    """A configuration value is missing, malformed or out of range; ``key`` names it."""

    def __init__(self, key: str, message: str, **context: object) -> None:
        self.key = key
        self.detail = message
        shown = key if key.isprintable() else repr(key)[1:-1]  # one line, whatever the key holds
        super().__init__(f"config key '{shown}': {message}", **context)
