"""Polyhedral surfaces as manifolds: surface points, shortest geodesics."""

from .shortest import GeodesicPath, ShortestPaths
from .surface import MeshSurface

__all__ = ["GeodesicPath", "MeshSurface", "ShortestPaths"]
