"""Geometry: visual segment meshes and their Exudyn graphics (the contact spheres, part of the model, are
:mod:`hbexu.contact.spheres`; the graphics only draw them)."""

from hbexu.geometry.graphics import attach_segment_graphics
from hbexu.geometry.meshes import load_segment_mesh, segment_mesh

__all__ = ["attach_segment_graphics", "load_segment_mesh", "segment_mesh"]
