"""The exact Euclidean shortest path among polygon obstacles (the physical limit for path length)."""

from bugnav.optimal.mesh import NavMesh, prepare_shortest_paths, shortest_path
from bugnav.optimal.visibility import FullVisibilityGraph, VisibilityGraph

__all__ = ["FullVisibilityGraph", "NavMesh", "VisibilityGraph", "prepare_shortest_paths", "shortest_path"]
