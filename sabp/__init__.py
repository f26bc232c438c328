"""sabp: smart active Brownian particles navigating a rotating barrier (A2C, A*, sorting)."""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("sabp")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0.0.0+unknown"
