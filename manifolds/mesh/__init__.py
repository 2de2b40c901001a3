"""Polyhedral surfaces as manifolds: surface points, shortest and straightest geodesics, curves."""

from . import curves
from .shortest import GeodesicPath, ShortestPaths
from .surface import MeshSurface

__all__ = ["GeodesicPath", "MeshSurface", "ShortestPaths", "curves"]
