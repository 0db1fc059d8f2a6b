"""Public testing helpers for granflow and its plugins."""

from .overlaps import find_overlaps

__all__ = ["find_overlaps"]
