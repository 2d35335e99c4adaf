"""Simulated routes for localisation: ``dpsym.simulate.routes``.

A robot drives a route through a row of rooms and corridors (each a
:class:`dpsym.simulate.Room` with its own furniture seed) and stops at
places about a metre apart; the mapping run sees every place at heading 0
under constant light. Revisits see the same places under another lighting
condition (:data:`CONDITIONS`: dimmed, lamps in other sectors, daylight
drift, auto-exposure, shadows and sun patches, people walking through, all
of them at once; and the harder ``night``, lamps only with the exposure and
the sensor noise raised, ``trees``, foliage shadows moving over the visit,
and ``offpath``, the camera 0.2 to 0.5 m off the mapped place, which stays
the truth: :attr:`Visit.offset`) and at another heading. With
``Route.generate(..., corridors=True)`` (:data:`ROUTES`) every corridor is a
look-alike copy of one design, told apart only by a few pictures. Frames are raw catadioptric
images rendered by :class:`dpsym.simulate.Simulation` with the simulator's
camera, so :meth:`Route.front_end` unwarps them like any recording.

Ground truth: the place's position (x, y) in metres in the route's world
frame (x along the row of rooms) and the robot's heading in degrees. A
heading h is the camera's ``azimuth_offset``: a landmark at world bearing b
appears at bearing b - h in the panorama (the convention of
:attr:`dpsym.PlaceMatch.heading`).

Example::

    from dpsym.simulate import routes
    r = routes.Route.generate(places=24, seed=1)
    fe = r.front_end()
    for visit, frame in r.run("dimmed", seed=5):
        pano = fe(frame)
        print(visit.place.label, visit.heading, visit.condition)
    r.write_run("lamps", "lamps_run", seed=2)    # PNG folder + lamps_run/poses.csv

Cost: what does not change between visits is computed once and kept (the
frames are the same bytes as computing everything per visit, tested against
a frozen reference): the camera's geometry once per process (about 50 ms;
a visit's heading only recomputes the map columns, about 2 ms), an area's
furnishing once per area (about 0.15 s), a place's environment map once per
place (about 25 ms), the noise bank and static layers once per area. A
visit then costs about 10 to 20 ms; :meth:`place_visits` of the evaluation's
nine runs 0.1 to 0.2 s per place, about 8x less than before the caches
(docs/localisation.md has the measurement).
"""

from __future__ import annotations

import csv
import os
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Iterator, Sequence

import numpy as np

from .. import OmniFrontEnd
from ..angles import angle_difference
from ..frames import atomic_path, write_image
from .camera import Camera
from .lighting import Dimming, Drift, ExposureJump, Lamp, Patch
from .people import Person
from .room import Room
from .simulation import Simulation

__all__ = ["CONDITIONS", "ROUTES", "Place", "Visit", "Route", "POSE_COLUMNS"]

CONDITIONS: dict[str, str] = {
    "same": "the mapping run's light (another heading, other sensor noise)",
    "dimmed": "the room light at 0.45",
    "lamps": "two lamps switched on in random sectors (gain 0.9, warm)",
    "drift": "daylight drift: the light at 0.6 and warmer",
    "exposure": "auto-exposure at 1.6x",
    "shadows": "a moving shadow and a sun patch in random sectors",
    "people": "two people walking through at 1.2 to 2.5 m, constant light",
    "all": "dimmed to 0.6, a lamp, a shadow and two people at once",
    "night": "the room light off (0.05 of it left), one or two lamps in random sectors (gain 0.6, 25 to 40 degrees "
             "wide), dark elsewhere; auto-exposure at 2x and the sensor noise amplified with it (2x)",
    "trees": "moving shadows of foliage: a sun patch through a window with 6 to 9 soft leaf shadows crossing it "
             "at 2 to 6 degrees a second in one wind direction (they move between the frames of the visit)",
    "offpath": "the mapping run's light, the camera 0.2 to 0.5 m from the mapped position in a random direction "
               "(the truth stays the mapped place)",
}

# The kinds of route Route.generate lays (its ``corridors`` switch; ``dpsym map evaluate --route``).
ROUTES: dict[str, str] = {
    "rooms": "rooms and corridors alternately, every area furnished from its own seed",
    "corridors": "the same, but every corridor is a look-alike copy of one corridor design (the same size, "
                 "paint, doors and furniture), each copy told apart only by two or three pictures of its own",
}

# night: what is left of the room light, the exposure gain and the sensor noise factor
_NIGHT_AMBIENT, _NIGHT_EXPOSURE = 0.05, 2.0
# offpath: the camera's distance from the mapped position (metres)
_OFFPATH = (0.2, 0.5)

# The columns of a run's poses.csv (dpsym map build --poses, map locate --truth).
POSE_COLUMNS = ["frame", "label", "x", "y", "heading", "condition"]

_FPS = 15.0
_FRAMES = 64  # frames per visit's simulation: visit k of a place renders frame k (its own sensor noise)


@dataclass(frozen=True)
class Place:
    """A stop of the route: ``label`` (``area/k``), the area's ``room`` and
    furniture ``seed``, the camera's world position ``x``, ``y`` (metres)."""

    index: int
    label: str
    area: str
    room: Room
    seed: int
    x: float
    y: float


@dataclass(frozen=True)
class Visit:
    """A place seen once: the robot's ``heading`` (degrees), the lighting
    ``condition`` (a key of :data:`CONDITIONS`, ``map`` for the mapping run),
    the camera's ``offset`` (dx, dy) in metres from the place's position
    (world frame; ``offpath`` only, else (0, 0): the truth stays the place)
    and the factor ``noise`` on the camera's sensor noise (``night`` only)."""

    place: Place
    heading: float
    condition: str
    offset: tuple[float, float] = (0.0, 0.0)
    noise: float = 1.0

    @property
    def x(self) -> float:
        """Where the camera stood (world x, metres)."""
        return self.place.x + self.offset[0]

    @property
    def y(self) -> float:
        """Where the camera stood (world y, metres)."""
        return self.place.y + self.offset[1]

    @property
    def room(self) -> Room:
        """The place's room with the camera where it stood (the place's room when not displaced)."""
        if self.offset == (0.0, 0.0):
            return self.place.room
        ox, oy = self.place.room.offset
        return replace(self.place.room, offset=(ox + self.offset[0], oy + self.offset[1]))


def _lighting(condition: str, rng) -> tuple[list, list]:
    """(lighting, people) of a condition, drawn from rng."""
    b = lambda: float(rng.uniform(-180.0, 180.0))
    walkers = lambda n: [Person.walking(bearing=b(), distance=float(rng.uniform(1.2, 2.5)),
                                        speed=float(rng.choice([-1, 1]) * rng.uniform(10, 30)),
                                        look=int(rng.integers(1 << 30))) for _ in range(n)]
    if condition in ("same", "map"):
        return [], []
    if condition == "dimmed":
        return [Dimming(gain=0.45, start=0.0)], []
    if condition == "lamps":
        return [Lamp(bearing=b(), on=0.0, gain=0.9), Lamp(bearing=b(), on=0.0, gain=0.9)], []
    if condition == "drift":
        return [Drift(gain=0.6, start=0.0, end=0.0, colour=(0.85, 1.0, 1.1))], []
    if condition == "exposure":
        return [ExposureJump(time=0.0, gain=1.6)], []
    if condition == "shadows":
        return [Patch(bearing=b(), speed=0.0, gain=-0.5, elevation=-5.0, size=(15.0, 25.0), start=0.0),
                Patch(bearing=b(), speed=0.0, gain=0.7, elevation=-25.0, size=(8.0, 6.0), start=0.0)], []
    if condition == "people":
        return [], walkers(2)
    if condition == "all":
        return [Dimming(gain=0.6, start=0.0), Lamp(bearing=b(), on=0.0, gain=0.9),
                Patch(bearing=b(), speed=0.0, gain=-0.5, elevation=-5.0, size=(15.0, 25.0), start=0.0)], walkers(2)
    if condition == "night":
        lamps = [Lamp(bearing=b(), on=0.0, gain=0.6, spread=float(rng.uniform(25.0, 40.0)))
                 for _ in range(int(rng.integers(1, 3)))]
        return [Dimming(gain=_NIGHT_AMBIENT, start=0.0), ExposureJump(time=0.0, gain=_NIGHT_EXPOSURE)] + lamps, []
    if condition == "trees":
        sun = b()
        wind = float(rng.choice([-1, 1]))
        leaves = [Patch(bearing=sun + float(rng.uniform(-40.0, 40.0)), speed=wind * float(rng.uniform(2.0, 6.0)),
                        gain=-float(rng.uniform(0.35, 0.6)), elevation=float(rng.uniform(-30.0, 10.0)),
                        size=(float(rng.uniform(3.0, 8.0)), float(rng.uniform(3.0, 10.0))), start=0.0)
                  for _ in range(int(rng.integers(6, 10)))]
        return [Patch(bearing=sun, speed=0.0, gain=0.6, elevation=-15.0, size=(30.0, 18.0), start=0.0)] + leaves, []
    if condition == "offpath":
        return [], []
    raise ValueError(f"unknown condition {condition!r}; choose one of {', '.join(CONDITIONS)}")


def _noise_frame(condition: str, seed: int) -> int:
    """The frame of a visit's simulation a run renders: its own sensor noise."""
    return 0 if condition == "map" else 1 + (list(CONDITIONS).index(condition) * 7 + int(seed)) % (_FRAMES - 1)


class Route:
    """The places of a route and the camera that sees them
    (:meth:`generate` makes one)."""

    def __init__(self, places: Sequence[Place], camera: Camera | None = None, seed: int = 0):
        self.places = list(places)
        self.camera = camera if camera is not None else Camera()
        self.seed = int(seed)

    @classmethod
    def generate(cls, places: int = 48, seed: int = 0, camera: Camera | None = None,
                 spacing: float = 1.0, corridors: bool = False) -> "Route":
        """About ``places`` stops, ``spacing`` metres apart, through rooms and
        corridors alternately (room first), laid in a row along x.

        ``corridors``: look-alike corridors (:data:`ROUTES` ``corridors``):
        every corridor is a copy of one design (its size drawn once per
        route, its furniture from the seed ``seed * 1000 + 999``), told apart
        only by the two or three pictures its own area seed hangs on its
        walls (``Room.variant``); the rooms (their sizes, furniture and
        stops) are those of the default route, further along x or back as the
        corridors are longer or shorter."""
        if int(places) < 1 or int(seed) < 0 or not spacing > 0:
            raise ValueError(f"places must be >= 1, seed >= 0 and spacing > 0, got {places}, {seed}, {spacing}")
        rng = np.random.default_rng([int(seed), 77])
        design = None
        if corridors:
            drng = np.random.default_rng([int(seed), 78])
            design = Room(depth=float(drng.uniform(8.0, 12.0)), width=float(drng.uniform(1.8, 2.4)), ceiling=2.5)
        out: list[Place] = []
        x0 = 0.0
        k = 0
        while len(out) < places:
            corridor = k % 2 == 1
            if corridor:
                room = Room(depth=float(rng.uniform(8.0, 12.0)), width=float(rng.uniform(1.8, 2.4)), ceiling=2.5)
                ys = [0.0]
            else:
                room = Room(depth=float(rng.uniform(6.0, 9.0)), width=float(rng.uniform(5.0, 7.5)),
                            ceiling=float(rng.uniform(2.6, 2.9)))
                ys = [-spacing / 2, spacing / 2]
            area = f"{'corridor' if corridor else 'room'}{k}"
            area_seed = int(seed) * 1000 + k
            if corridor and design is not None:
                room, area_seed = replace(design, variant=area_seed), int(seed) * 1000 + 999
            xs = np.arange(-room.depth / 2 + 0.8, room.depth / 2 - 0.8 + 1e-9, spacing)
            # a serpentine through the area: along x, back along the next y
            n = 0
            for j, y in enumerate(ys):
                for x in (xs if j % 2 == 0 else xs[::-1]):
                    if len(out) >= places:
                        break
                    r = replace(room, offset=(float(x), float(y)))
                    out.append(Place(len(out), f"{area}/{n}", area, r, area_seed,
                                     round(x0 + room.depth / 2 + float(x), 4), round(float(y), 4)))
                    n += 1
            x0 += room.depth
            k += 1
        return cls(out, camera, seed)

    def front_end(self, width: int = 720, height: int = 128) -> OmniFrontEnd:
        """The front end that unwarps the route's frames (heading 0 geometry)."""
        return self.camera.front_end(width, height)

    def camera_of(self, visit: Visit) -> Camera:
        """The simulator's camera of ``visit``: its heading, its sensor noise."""
        cam = replace(self.camera, azimuth_offset=float(visit.heading))
        return cam if visit.noise == 1.0 else replace(cam, noise=float(self.camera.noise) * visit.noise)

    def render(self, visit: Visit, frame: int = 0, people: Sequence[Person] = (),
               lighting: Sequence = ()) -> np.ndarray:
        """The raw frame (BGR uint8) of ``visit`` (frame ``frame`` < 64 of its
        simulation: the sensor noise, and the time of moving lights), seen
        from where the camera stood (``visit.room``)."""
        sim = Simulation(camera=self.camera_of(visit), people=people, lighting=lighting, frames=_FRAMES, fps=_FPS,
                         seed=visit.place.seed, room=visit.room)
        return sim.render(frame).image

    def visits(self, condition: str = "map", seed: int = 0) -> list[tuple[Visit, list, list]]:
        """Every place's visit under ``condition`` (``map``: heading 0,
        constant light; otherwise a heading drawn uniformly in [-180, 180) per
        place) with its (lighting, people), drawn from ``seed``."""
        return [self._visit(p, condition, seed) for p in self.places]

    def _visit(self, p: Place, condition: str, seed: int) -> tuple[Visit, list, list]:
        """Place p's visit in the run (condition, seed), with its (lighting,
        people): drawn from the place's own stream of the run."""
        if condition != "map" and condition not in CONDITIONS:
            raise ValueError(f"unknown condition {condition!r}; choose 'map' or one of {', '.join(CONDITIONS)}")
        rng = np.random.default_rng([self.seed, int(seed), p.index, 5])
        heading = 0.0 if condition == "map" else round(float(rng.uniform(-180.0, 180.0)), 3)
        lighting, people = _lighting(condition, rng)
        offset, noise = (0.0, 0.0), 1.0
        if condition == "offpath":
            r, a = float(rng.uniform(*_OFFPATH)), float(rng.uniform(0.0, 2.0 * np.pi))
            offset = (r * float(np.cos(a)), r * float(np.sin(a)))
        elif condition == "night":
            noise = _NIGHT_EXPOSURE
        return Visit(p, heading, condition, offset, noise), lighting, people

    def run(self, condition: str = "map", seed: int = 0) -> Iterator[tuple[Visit, np.ndarray]]:
        """(visit, raw frame) of every place under ``condition``, in route order."""
        frame = _noise_frame(condition, seed)
        for v, lighting, people in self.visits(condition, seed):
            yield v, self.render(v, frame, people, lighting)

    def place_visits(self, index: int, runs: Sequence[tuple[str, int]]) -> list[tuple[Visit, np.ndarray]]:
        """(visit, raw frame) of place ``index`` in each run (condition,
        seed): the same frames as :meth:`run`, but the place's room is built
        once for all of them (the simulator keeps a few rooms only)."""
        p = self.places[index]
        out = []
        for condition, seed in runs:
            v, lighting, people = self._visit(p, condition, seed)
            out.append((v, self.render(v, _noise_frame(condition, seed), people, lighting)))
        return out

    def write_run(self, condition: str, folder: str | os.PathLike, seed: int = 0) -> Path:
        """The run as ``folder/frame_00000.png ...`` and ``folder/poses.csv``
        (:data:`POSE_COLUMNS`); returns the CSV's path."""
        out = Path(folder)
        out.mkdir(parents=True, exist_ok=True)
        rows = []
        for i, (v, img) in enumerate(self.run(condition, seed)):
            write_image(out / f"frame_{i:05d}.png", img)
            rows.append({"frame": i, "label": v.place.label, "x": v.place.x, "y": v.place.y,
                         "heading": v.heading, "condition": condition})
        path = out / "poses.csv"
        with atomic_path(path) as tmp, open(tmp, "w", newline="") as f:
            w = csv.DictWriter(f, POSE_COLUMNS)
            w.writeheader()
            w.writerows(rows)
        return path

    def __repr__(self) -> str:
        areas = sorted({p.area for p in self.places}, key=lambda a: int(a.strip("abcdefghijklmnopqrstuvwxyz")))
        return f"Route({len(self.places)} places in {len(areas)} areas, seed {self.seed})"


def heading_error(estimate: float, truth: float) -> float:
    """|estimate - truth| in degrees on the circle, in [0, 180]."""
    return angle_difference(estimate, truth)
