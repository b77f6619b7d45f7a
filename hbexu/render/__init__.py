"""Images of the body model without a screen: Exudyn's OpenGL renderer (on Xvfb if needed) or its raytracer."""

from hbexu.lazy import lazy_attributes

#: each public name and the module that holds it, imported on first use (:mod:`hbexu.lazy`)
_SOURCES = {
    "BACKENDS": "hbexu.render.renderer", "Camera": "hbexu.render.camera", "Motion": "hbexu.render.motion",
    "OffscreenRenderer": "hbexu.render.renderer", "RenderResult": "hbexu.render.scene",
    "RenderSettings": "hbexu.render.renderer", "VIEW_NAMES": "hbexu.render.camera",
    "fit_camera": "hbexu.render.camera", "load_motion": "hbexu.render.motion",
    "motion_from_poses": "hbexu.render.motion", "render_key_frames": "hbexu.render.key_frames",
    "render_key_frames_result": "hbexu.render.key_frames", "render_model": "hbexu.render.scene",
    "render_model_result": "hbexu.render.scene", "render_motion": "hbexu.render.scene",
    "save_motion": "hbexu.render.motion", "view_rotation": "hbexu.render.camera",
}
__all__ = sorted(_SOURCES)
__getattr__, __dir__ = lazy_attributes(__name__, _SOURCES)
