"""Combinatorial geometry of thesis chapter 4: hulls, face lattices, arrangements, zonotopes."""

from planning.geometry.arrangement import (
    Arrangement,
    build_arrangement,
    initial_arrangement,
    insert_hyperplane,
)
from planning.geometry.cone import ConeFaces, cone_faces
from planning.geometry.hull import HullFacets, convex_hull_facets
from planning.geometry.interior import cone_relative_interior, interior_point
from planning.geometry.lattice import FaceLattice, face_lattice
from planning.geometry.linalg import (
    DEFAULT_TOL,
    affine_hull_coordinates,
    null_space,
    project_to_null_space,
    rank,
    row_space,
)
from planning.geometry.matroid import Preprocessed, matroid_components, preprocess
from planning.geometry.polar import cone_cross_section, facet_rays, polar_dual
from planning.geometry.zonotope import zonotope_faces, zonotope_vertices

__all__ = [
    "DEFAULT_TOL",
    "Arrangement",
    "ConeFaces",
    "FaceLattice",
    "HullFacets",
    "Preprocessed",
    "affine_hull_coordinates",
    "build_arrangement",
    "cone_cross_section",
    "cone_faces",
    "cone_relative_interior",
    "convex_hull_facets",
    "face_lattice",
    "facet_rays",
    "initial_arrangement",
    "insert_hyperplane",
    "interior_point",
    "matroid_components",
    "null_space",
    "polar_dual",
    "preprocess",
    "project_to_null_space",
    "rank",
    "row_space",
    "zonotope_faces",
    "zonotope_vertices",
]
