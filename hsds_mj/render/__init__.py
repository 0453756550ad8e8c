"""Offscreen video of the descent (``hsds render``): scene, replay, time-lapse and renderer.

Importing this package does not import mujoco or touch OpenGL; the GL back-end is chosen when the
first frame is rendered (see :mod:`hsds_mj.render.video`)."""
from __future__ import annotations


def render(source, out, **kwargs):
    """Render ``source`` (a dataset folder, a Dataset or a flown FlightResult) to the MP4 ``out``; see
    :func:`hsds_mj.render.video.render` for the keywords."""
    from .video import render as _render
    return _render(source, out, **kwargs)


__all__ = ["render"]
