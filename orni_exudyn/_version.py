"""The package version (its own module: every module may import it without a circle)."""
__version__ = "0.1.0"
