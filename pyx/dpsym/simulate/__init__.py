"""Synthetic raw catadioptric video with ground truth: ``dpsym.simulate``.

A camera looking up into a hyperboloidal mirror stands in a room. The room
(walls, doors, windows, shelves, cabinets, desks, sofas, pictures; floor and
ceiling; all generated from the seed and textured) is rendered once as an
equirectangular environment map over (bearing, elevation); people
(bilaterally symmetric textured figures with some asymmetry: a logo, a bag,
the swing of their arms and legs) walk through it at known bearings and
distances, nearer people occluding farther ones, and the lighting changes the
way a robot meets it (global dimming, a lamp switched on in one sector,
flicker, moving shadows and sun patches, slow daylight drift, auto-exposure
jumps, vignetting and sensor noise). The raw frame is the environment map
seen through the mirror model: one ``cv2.remap`` with tables computed once
from :meth:`dpsym.UnifiedModel.unproject` of every raw pixel, in exactly the
front end's geometry (``docs/omnidirectional.md``): the panorama of
:meth:`Camera.front_end` shows a person whose true bearing is ``b`` in the
column ``u`` with ``(u + 0.5) * 360 / W - 180 == b``.

The same people and lighting can go over a real raw still instead of a
rendered room (:class:`StillCamera`, :meth:`Camera.from_still`, the
``real_`` scenarios): a static real background in the polar geometry of
``dpsym.frontend.polar_front_end``, whose panorama shows a person of true
bearing ``b`` in the same column ``u``.

Everything is deterministic from the seed (a non-negative integer): the same
seed gives the same frames, byte for byte, in any order of rendering; the
room, each person's look, the noise and every frame draw from separate
streams, so the same seed with other people or other lighting keeps the same
room and the same noise.

Example::

    import dpsym
    from dpsym import simulate

    sim = simulate.scenario("lamp", seed=3)        # or simulate.Simulation(...)
    fe = sim.camera.front_end()                    # the matching OmniFrontEnd
    for frame in sim:
        pano = fe(frame.image)                     # raw BGR 640x480 -> panorama
        for p in frame.people:
            if p.visible:
                print(frame.index, p.id, p.bearing, p.width)
        print(frame.gain, frame.events)            # e.g. 1.0 ['lamp_on@90']
    sim.write_video("lamp.mp4")                    # + lamp.csv, the ground truth

    custom = simulate.Simulation(
        people=[simulate.Person.walking(bearing=150, distance=2.2, speed=25, enter=0.5)],
        lighting=[simulate.Dimming(gain=0.5, start=4.0, duration=1.0)],
        frames=120, fps=15.0, seed=0)

World coordinates (metres): the mirror's viewpoint is the origin, at
``Camera.height`` above the floor; a point at bearing ``b`` and horizontal
distance ``d`` is ``(d cos b, d sin b)``: x along bearing 0, y along bearing
+90 (to the right of a viewer at the camera looking along bearing 0). Times
are seconds; frame ``i`` is taken at ``i / fps`` and an event at time ``T``
belongs to the first frame at or after it.

The package, each module importing only those above it in this list (and
numpy, cv2, the bindings and ``dpsym.angles`` / ``data`` / ``truth`` /
``frames``):

- ``maps``: the environment map and lighting grid geometry, time to frame;
- ``camera``: :class:`Camera`, :class:`StillCamera` and their per-pixel optics;
- ``room``: :class:`Room`, its furniture and environment map, the textures;
- ``people``: :class:`Person`, :class:`Prop`, their sprites, the compositing;
- ``lighting``: :class:`Dimming`, :class:`Lamp`, :class:`Flicker`,
  :class:`Drift`, :class:`ExposureJump`, :class:`Patch` and the light model;
- ``simulation``: :class:`Simulation`, :class:`Frame`, :class:`PersonTruth`;
- ``scenarios``: :data:`SCENARIOS` and :func:`scenario`;
- ``routes``: simulated routes for localisation (``from dpsym.simulate
  import routes``), not re-exported here.

:func:`read_truth` is :func:`dpsym.truth.read_truth`, the reader of the
ground-truth CSV that :meth:`Simulation.write_truth` writes.
"""

from __future__ import annotations

from ..truth import read_truth
from .camera import Camera, StillCamera
from .lighting import Dimming, Drift, ExposureJump, Flicker, Lamp, Patch
from .people import Person, Prop
from .room import Room
from .scenarios import SCENARIOS, scenario
from .simulation import Frame, PersonTruth, Simulation

__all__ = [
    "Camera", "StillCamera", "Person", "Prop", "Room", "Dimming", "Lamp", "Flicker", "Drift", "ExposureJump", "Patch",
    "PersonTruth", "Frame", "Simulation", "SCENARIOS", "scenario", "read_truth",
]
