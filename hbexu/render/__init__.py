"""Images of the body model without a screen: Exudyn's OpenGL renderer (on Xvfb if needed) or its raytracer."""

from hbexu.lazy import lazy_attributes

#: the public names by the module that holds them, imported on first use (:mod:`hbexu.lazy`)
_SOURCES = {
    "hbexu.render.camera": ("Camera", "VIEW_NAMES", "fit_camera", "view_rotation"),
    "hbexu.render.key_frames": ("render_key_frames", "render_key_frames_result"),
    "hbexu.render.motion": ("Motion", "load_motion", "motion_from_poses", "save_motion"),
    "hbexu.render.renderer": ("BACKENDS", "OffscreenRenderer", "RenderSettings"),
    "hbexu.render.scene": ("RenderResult", "render_model", "render_model_result", "render_motion"),
}
__getattr__, __dir__, __all__ = lazy_attributes(__name__, _SOURCES)
