"""Polyhedral surfaces as manifolds: surface points, shortest and straightest geodesics, curves."""

from . import curves
from .paths import GeodesicPath
from .shortest import ShortestPaths
from .surface import MeshSurface

__all__ = ["GeodesicPath", "MeshSurface", "ShortestPaths", "curves"]
