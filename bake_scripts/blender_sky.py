"""The bake's one sky-only light set-up inside Blender, shared by the camera
render's sky.exr (blender_render.py), the atlas's sky bake (blender_atlas.py)
and the probes' sky (blender_probes.py), so all three see the same sky.

A uniform sky whose horizontal irradiance is sky_irradiance: E = pi * L for a
uniform radiance L over the upper hemisphere. The sun is off. On leaving, the
frames' set-up is back: sun on, world dark (strength 0, no importance
sampling), the frames' samples.
"""
import contextlib
import math


@contextlib.contextmanager
def sky_only(scene, sun, world_background, sky_irradiance, samples=None):
    """Within the block the scene is lit by the sky alone, rendered or baked
    at `samples` (None: the frames' samples)."""
    world_background.inputs["Color"].default_value = (*[c / math.pi for c in sky_irradiance], 1.0)
    world_background.inputs["Strength"].default_value = 1.0
    scene.world.cycles.sampling_method = "AUTOMATIC"
    sun.hide_render = True
    frame_samples = scene.cycles.samples
    if samples is not None:
        scene.cycles.samples = samples
    try:
        yield
    finally:
        scene.cycles.samples = frame_samples
        sun.hide_render = False
        world_background.inputs["Strength"].default_value = 0.0
        scene.world.cycles.sampling_method = "NONE"
