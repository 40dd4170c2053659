"""fdd: fault detection and diagnosis for mobile robots, on a simulated Stretch base."""

from importlib.metadata import version

__version__ = version("fdd")
