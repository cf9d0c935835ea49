"""MAPS Console: a match console for small-size robot soccer, planning with MAPS."""

__version__ = "0.1.0"
