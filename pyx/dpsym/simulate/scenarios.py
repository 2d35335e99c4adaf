"""The preset scenarios: ``dpsym.simulate.scenarios``.

:data:`SCENARIOS` names each preset with a line saying what it shows (a
person walking round the camera under each kind of lighting change, two or
three people occluding each other, a symmetric object, an empty room, a
person who stops and walks on, a small far person, a crowd of five, an empty
room under exposure hunting, heavy sensor noise or a series of lighting
events, and the same over the packaged real still as ``real_<name>``);
:func:`scenario` builds the :class:`dpsym.simulate.Simulation` of one.
"""

from __future__ import annotations

from dataclasses import replace

from .camera import Camera, StillCamera
from .lighting import Dimming, Drift, ExposureJump, Flicker, Lamp, Lighting, Patch
from .maps import _frame_of
from .people import Person, Prop
from .simulation import Simulation


SCENARIOS: dict[str, str] = {
    "walk": "one person walks round the camera (about 260 degrees, crossing the seam), constant light",
    "constant": "the same as walk",
    "dimming": "one person walking; the room light dims to 0.5 over 1 s at 45 % of the run",
    "lamp": "one person walking; a lamp at bearing -90 switched on at 45 % of the run",
    "flicker": "one person walking; global mains flicker (depth 0.3) from 30 % to 80 % of the run",
    "lamp_flicker": "one person walking; a lamp at -90 on from the start, flickering in its sector from 30 %",
    "shadows": "one person walking; two moving shadows and a drifting sun patch from 20 % of the run",
    "drift": "one person walking; daylight drifts smoothly to 0.6 and warmer over the whole run",
    "exposure": "one person walking; auto-exposure jumps to 1.5x at 50 % of the run",
    "two_people": "two people walking in opposite directions, the nearer one occluding the other, one crossing the seam",
    "three_people": "three people: two walking round in opposite directions, one crossing the room in a line",
    "symmetric_object": "no people; a strongly symmetric vase on a pedestal at bearing 60, 2 m; sensor noise 6",
    "empty": "no people, constant light",
    "stop_and_go": "one person walks from bearing 110 to 170 (2.6 m to 2.3 m), stands still from 50 % to 83 % of "
                   "the run (frames 60 to 100 of the default 120), then walks on to 230 (2.0 m)",
    "far_person": "a small far person (1.2 m tall, 0.32 m wide: 5.6 degrees) walks from bearing -40 to 40 at 3.3 m",
    "crowd5": "five people walking round at once from frame 10: bearings 120, 20, -60, -150, 70 at 40, -30, 25, -15, "
              "30 degrees/s, 2.0, 3.0, 2.4, 3.2, 1.6 m",
    "exposure_hunting": "no people; auto exposure hunts: jumps of 1.35x and 1/1.35x alternately every 6 frames from "
                        "frame 10 (19 jumps in the default 120 frames)",
    "noise_only": "no people, constant light; sensor noise 12 grey levels (default 2)",
    "still_lighting": "no people; the room light dims to 0.6 over 1 s at 15 % of the run, a lamp at -90 on at 35 %, "
                      "flicker in the sector at 60 from 50 % to 75 %, an exposure jump to 1.4x at 85 %",
}
# the same people and lighting over the real still (StillCamera.sample())
_REAL = ("walk", "dimming", "lamp", "flicker", "lamp_flicker", "shadows", "drift", "exposure", "two_people",
         "three_people", "symmetric_object", "empty", "stop_and_go", "far_person", "crowd5", "exposure_hunting",
         "noise_only", "still_lighting")
SCENARIOS.update({"real_" + k: SCENARIOS[k] + "; over the real catadioptric still (the packaged OpenCV sample)"
                  for k in _REAL})
# the presets without the one-person scenarios' walker (person0 of _walker)
_OWN_PEOPLE = ("two_people", "three_people", "symmetric_object", "empty", "stop_and_go", "far_person", "crowd5",
               "exposure_hunting", "noise_only", "still_lighting")
# crowd5: (bearing deg, speed deg/s, distance m) of each walker
_CROWD = ((120.0, 40.0, 2.0), (20.0, -30.0, 3.0), (-60.0, 25.0, 2.4), (-150.0, -15.0, 3.2), (70.0, 30.0, 1.6))


def _entry(T: float, fps: float) -> float:
    """When the people of a preset enter (and exposure hunting starts): after
    the first 10 frames (the reference), at most a quarter into the run."""
    return min(10 / fps, 0.25 * T)


def _walker(T: float, fps: float, **kw) -> Person:
    """person0 of the one-person scenarios: enters after the first 10 frames
    (the reference), walks from bearing 110 to 370 (= 10), 2.6 m to 2.0 m."""
    t0 = _entry(T, fps)
    return Person(path=((t0, 110.0, 2.6), (T, 370.0, 2.0)), enter=t0, **kw)


def scenario(name: str, seed: int = 0, frames: int | None = None, fps: float = 15.0,
             camera: Camera | None = None) -> Simulation:
    """The preset ``name`` (see ``SCENARIOS``) with ``frames`` frames
    (default 120) at ``fps``; event times scale with the run's length (but
    ``exposure_hunting`` jumps every 6 frames, and the speeds of ``crowd5``
    are in degrees per second).
    ``real_<name>`` is preset ``<name>`` over a real still: ``camera`` a
    :class:`StillCamera`, default :meth:`StillCamera.sample`."""
    if name not in SCENARIOS:
        raise ValueError(f"unknown scenario {name!r}; choose one of {', '.join(SCENARIOS)}")
    real = name.startswith("real_")
    full, name = name, name[len("real_"):] if real else name
    n = 120 if frames is None else int(frames)
    T = n / fps
    at = lambda frac: round(frac * n) / fps            # a time on a frame
    if real:
        if camera is not None and not isinstance(camera, StillCamera):
            raise ValueError(f"scenario {full!r} needs a StillCamera (Camera.from_still), got {type(camera).__name__}")
        cam: Camera = camera if camera is not None else StillCamera.sample()
    else:
        cam = camera if camera is not None else Camera()
    people: list[Person] = []
    lighting: list[Lighting] = []
    props: list[Prop] = []
    if name not in _OWN_PEOPLE:
        people = [_walker(T, fps)]
    if name == "dimming":
        lighting = [Dimming(gain=0.5, start=at(0.45), duration=1.0)]
    elif name == "lamp":
        lighting = [Lamp(bearing=-90.0, on=at(0.45), gain=0.8)]
    elif name == "flicker":
        lighting = [Flicker(depth=0.3, start=at(0.3), end=at(0.8))]
    elif name == "lamp_flicker":
        lighting = [Lamp(bearing=-90.0, on=0.0, gain=0.8), Flicker(depth=0.5, start=at(0.3), bearing=-90.0, spread=30.0)]
    elif name == "shadows":
        t0 = at(0.2)
        lighting = [Patch(bearing=-150.0, speed=15.0, gain=-0.45, elevation=-5.0, size=(10.0, 25.0), start=t0),
                    Patch(bearing=40.0, speed=-10.0, gain=-0.35, elevation=0.0, size=(15.0, 30.0), start=t0),
                    Patch(bearing=-60.0, speed=3.0, gain=0.8, elevation=-30.0, size=(6.0, 4.0), start=t0)]
    elif name == "drift":
        lighting = [Drift(gain=0.6, start=0.0, end=None, colour=(0.85, 1.0, 1.1))]
    elif name == "exposure":
        lighting = [ExposureJump(time=at(0.5), gain=1.5)]
    elif name == "two_people":
        t0 = _entry(T, fps)
        people = [Person(path=((t0, 120.0, 2.0), (T, 330.0, 2.0)), enter=t0),
                  Person(path=((t0, 20.0, 3.0), (T, -120.0, 3.0)), enter=t0)]
    elif name == "three_people":
        t0 = _entry(T, fps)
        people = [Person(path=((t0, 120.0, 2.0), (T, 330.0, 2.0)), enter=t0),
                  Person(path=((t0, 20.0, 3.0), (T, -120.0, 3.0)), enter=t0),
                  Person.line((-1.5, -2.5), (-1.0, 2.5), t0=t0 + 0.2 * T, t1=T, enter=t0 + 0.2 * T, height=1.65,
                              width=0.46)]
    elif name == "symmetric_object":
        props = [Prop(bearing=60.0, distance=2.0, kind="vase")]
        cam = replace(cam, noise=6.0)
    elif name == "stop_and_go":
        t0 = _entry(T, fps)
        stop, go = max(t0, at(0.5)), max(t0, at(5 / 6))     # standing still from `stop` to `go`
        people = [Person(path=((t0, 110.0, 2.6), (stop, 170.0, 2.3), (go, 170.0, 2.3), (T, 230.0, 2.0)), enter=t0)]
    elif name == "far_person":
        t0 = _entry(T, fps)
        people = [Person(path=((t0, -40.0, 3.3), (T, 40.0, 3.3)), enter=t0, height=1.2, width=0.32)]
    elif name == "crowd5":
        t0 = _entry(T, fps)
        people = [Person(path=((t0, b, d), (T, b + v * (T - t0), d)), enter=t0) for b, v, d in _CROWD]
    elif name == "exposure_hunting":
        # ExposureJump multiplies cumulatively: up, down, up, ... from the frame the walkers enter on
        k0 = _frame_of(_entry(T, fps), fps)
        lighting = [ExposureJump(time=k / fps, gain=1.35 if j % 2 == 0 else 1.0 / 1.35)
                    for j, k in enumerate(range(k0, n, 6))]
    elif name == "noise_only":
        cam = replace(cam, noise=12.0)
    elif name == "still_lighting":
        lighting = [Dimming(gain=0.6, start=at(0.15), duration=1.0), Lamp(bearing=-90.0, on=at(0.35), gain=0.8),
                    Flicker(depth=0.4, start=at(0.5), end=at(0.75), bearing=60.0, spread=30.0),
                    ExposureJump(time=at(0.85), gain=1.4)]
    return Simulation(camera=cam, people=people, lighting=lighting, frames=n, fps=fps, seed=seed, props=props,
                      name=full)
