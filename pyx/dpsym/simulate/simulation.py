"""A simulation run and what it gives: ``dpsym.simulate.simulation``.

:class:`Simulation` puts a camera, a room (or a real still), people, props
and lighting together and renders frame i on demand, the same bytes in any
order; :class:`Frame` is a rendered frame with its ground truth
(:class:`PersonTruth` per person, the global gain, the lighting events).
It writes the frames as a video or a folder of PNGs with the ground-truth
CSV beside them (:mod:`dpsym.truth`).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from functools import partial
from pathlib import Path
from typing import Callable, Iterator, Optional, Sequence

import cv2
import numpy as np

from ..angles import wrap_degrees
from ..frames import InputError, VideoSink, write_image
from ..truth import write_truth
from .camera import Camera, StillCamera, _merge_boxes, _Optics, _optics_for, _StillOptics
from .lighting import Lighting, _LightModel
from .maps import ENV_H, ENV_W, PAD, _pad
from .people import N_PHASES, STRIDE, Person, Prop, _composite, _person_sprites, _prop_sprite, _sorted_path, _state_of
from .room import Room, _noise, _room_env, _room_env_u8


def _progress(progress: Callable[[int, int], None] | bool | None) -> Optional[Callable[[int, int], None]]:
    """The callback of a ``progress`` argument: a callable ``progress(done,
    total)`` (ints: frames written so far, frames of the run), called after
    every frame; None for no reports. A bool, the switch of a tqdm bar these
    methods once drew, is taken as None: the library prints nothing (a
    command line passes its own bar's update)."""
    if progress is None or isinstance(progress, bool):
        return None
    if not callable(progress):
        raise TypeError(f"progress must be a callable progress(done, total) or None, got {type(progress).__name__}")
    return progress


@dataclass
class PersonTruth:
    """One person in one frame: ``bearing`` of the figure's axis (degrees,
    -180..180), angular ``width`` (degrees), ``distance`` (m), ``present`` (in
    the room), ``occlusion`` (fraction of its angular width hidden by nearer
    people) and ``visible`` (present and occlusion < 0.5)."""

    id: int
    bearing: float
    width: float
    distance: float
    visible: bool
    present: bool = True
    occlusion: float = 0.0


@dataclass
class Frame:
    """A rendered frame: ``image`` (H x W x 3 uint8 BGR raw camera frame),
    ``people`` (one PersonTruth per person of the simulation, in order),
    ``gain`` (the global gain on the room light: exposure x dimming x drift x
    global flicker), ``events`` (the lighting events of this frame)."""

    index: int
    time: float
    image: np.ndarray
    people: list[PersonTruth]
    gain: float
    events: list[str]

    @property
    def empty(self) -> bool:
        """No person visible."""
        return not any(p.visible for p in self.people)


def _interval_cover(lo: float, hi: float, others: list[tuple[float, float]]) -> float:
    """Length of [lo, hi] covered by the union of `others` (all unwrapped near lo..hi)."""
    segs = []
    for a, b in others:
        for k in (-360.0, 0.0, 360.0):
            s, e = max(lo, a + k), min(hi, b + k)
            if e > s:
                segs.append((s, e))
    segs.sort()
    total, cur_s, cur_e = 0.0, 0.0, None
    for s, e in segs:
        if cur_e is None or s > cur_e:
            if cur_e is not None:
                total += cur_e - cur_s
            cur_s, cur_e = s, e
        else:
            cur_e = max(cur_e, e)
    if cur_e is not None:
        total += cur_e - cur_s
    return total


# ----------------------------------------------------------------------------- what simulations share

# Kept across simulations (a route renders each place under many runs, each a
# simulation of its own): the static layers per (seed, camera geometry), the
# noise bank per (seed, image size), the constant light field (vignetting x
# global gain) per (camera geometry, gain). Read-only, a few of each.
_STATIC: dict = {}
_BANKS: dict = {}
_FIELDS: dict = {}


def _cached(cache: dict, key, make: Callable[[], np.ndarray], keep: int = 4) -> np.ndarray:
    """cache[key], made by ``make()`` (then read-only) when missing; at most ``keep`` kept."""
    a = cache.get(key)
    if a is None:
        if len(cache) >= keep:
            cache.clear()
        a = make()
        a.setflags(write=False)
        cache[key] = a
    return a


def _noise_bank(seed: int, w: int, h: int) -> np.ndarray:
    """The sensor noise bank of a simulation: 1.5 frames of standard normal samples (float32)."""
    return np.random.default_rng([seed, 3]).standard_normal((h * w * 3 * 3) // 2, dtype=np.float32)


# ----------------------------------------------------------------------------- simulation

class Simulation:
    """A run of ``frames`` frames at ``fps`` of ``camera`` in a generated
    room with ``people``, ``props`` and ``lighting`` (see
    :mod:`dpsym.simulate`). ``render(i)`` gives frame i (any order, always
    the same); iterating gives them all. ``room`` None: ``Room.generate(seed)``."""

    def __init__(self, camera: Camera | None = None, people: Sequence[Person] = (),
                 lighting: Sequence[Lighting] = (), frames: int = 120, fps: float = 15.0, seed: int = 0,
                 props: Sequence[Prop] = (), room: Room | None = None, name: str = "") -> None:
        if int(frames) < 0 or fps <= 0:
            raise ValueError(f"frames must be >= 0 and fps > 0, got frames={frames}, fps={fps}")
        if int(seed) < 0:
            raise ValueError(f"seed must be a non-negative integer, got {seed}")
        self.camera = camera if camera is not None else Camera()
        self.people = list(people)
        self.lighting = list(lighting)
        self.props = list(props)
        self.frames = int(frames)
        self.fps = float(fps)
        self.seed = int(seed)
        self.name = name
        self.room = room if room is not None else Room.generate(self.seed)
        cam = self.camera
        self._optics = _optics_for(cam)
        self._still: np.ndarray | None = None
        if isinstance(cam, StillCamera):
            # a real still: no room; props and people go over it as a layer
            self.items: list[dict] = []
            self._still = self._still_background()
            self._env = self._static = np.zeros((1, 1, 3), np.uint8)
        else:
            env, self.items = _room_env(self.room, cam.height, self.seed)
            if self.props:
                env = env.copy()
                for k, prop in enumerate(self.props):
                    sp = _prop_sprite(prop.kind, np.random.default_rng([self.seed, 4, k]), prop.height, prop.width)
                    padded = _pad(env)
                    _composite(padded, sp, float(wrap_degrees(prop.bearing)), prop.distance, cam.height)
                    env = padded[:, PAD:-PAD]
                self._env = _pad(np.clip(env + 0.5, 0, 255).astype(np.uint8))
            else:                                            # the room's own map, kept with the room (read-only)
                self._env = _room_env_u8(self.room, cam.height, self.seed)
            assert isinstance(self._optics, _Optics)
            self._static = _cached(_STATIC, (self.seed, self._optics.geometry.key), self._static_layers)
        self._sprites = []
        for k, p in enumerate(self.people):
            look = p.look if p.look is not None else None
            rng = np.random.default_rng([self.seed, 2, k] if look is None else [look, 2])
            self._sprites.append(_person_sprites(rng, p.height, p.width))
        self._people_states = self._track_people()
        # the lighting grid, the static parts of the lighting, the events
        self._lights = _LightModel(self.lighting, self.frames, self.fps)
        w, h = cam.image_size
        # sensor noise: a bank of independent Gaussian samples; frame i takes the
        # h x w x 3 block starting at a random pixel (contiguous, no copy); the
        # same for every simulation of this seed and image size (kept, read-only)
        self._bank = _cached(_BANKS, (self.seed, w, h), lambda: _noise_bank(self.seed, w, h))
        self._bank_offsets = (self._bank.size - h * w * 3) // 3
        self._field_cache: tuple = (None, None)

    # -- set-up helpers
    def _still_background(self) -> np.ndarray:
        """The still (float32) with the props drawn over it."""
        o = self._optics
        cam = self.camera
        assert isinstance(o, _StillOptics) and isinstance(cam, StillCamera) and cam.background is not None
        still = cam.background.astype(np.float32)
        if self.props:
            layer = np.zeros((ENV_H, ENV_W + 2 * PAD, 4), np.float32)
            for k, prop in enumerate(self.props):
                sp = _prop_sprite(prop.kind, np.random.default_rng([self.seed, 4, k]), prop.height, prop.width)
                _composite(layer, sp, float(wrap_degrees(prop.bearing)), prop.distance, cam.height)
            layer[:, :PAD] = layer[:, ENV_W:ENV_W + PAD]
            layer[:, ENV_W + PAD:] = layer[:, PAD:2 * PAD]
            lay = cv2.remap(layer, o.map1, o.map2, cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT, borderValue=0)
            still = still * (1.0 - lay[..., 3:4] * o.draw) + lay[..., :3] * (o.draw * np.float32(cam.figure_gain))
        return np.ascontiguousarray(still, dtype=np.float32)

    def _over_still(self, i: int, order: list[tuple[int, float, float]]) -> list[tuple[tuple[int, int, int, int], np.ndarray]]:
        """The people of frame i over the still: (box, float32 pixels of the box)."""
        o = self._optics
        assert isinstance(o, _StillOptics) and self._still is not None
        # a fresh layer per frame (calloc'd: only the pages drawn on are touched)
        layer = np.zeros((ENV_H, ENV_W + 2 * PAD, 4), np.float32)
        assert isinstance(self.camera, StillCamera) and self.camera.figure_gain is not None
        gain = np.float32(self.camera.figure_gain)
        touched = []
        for k, b, d in order:
            phase = self._people_states[k][i][3]
            t = _composite(layer, self._sprites[k][phase], b, d, self.camera.height)
            if t is not None:
                touched.append(t)
        if not touched:
            return []
        ra, rb = min(t[0] for t in touched), max(t[1] for t in touched)
        layer[ra:rb, :PAD] = layer[ra:rb, ENV_W:ENV_W + PAD]
        layer[ra:rb, ENV_W + PAD:] = layer[ra:rb, PAD:2 * PAD]
        boxes = _merge_boxes([bx for bx in (o.box(*t) for t in touched) if bx is not None])
        out = []
        for x0, y0, x1, y1 in boxes:
            m1 = np.ascontiguousarray(o.map1[y0:y1, x0:x1])
            m2 = np.ascontiguousarray(o.map2[y0:y1, x0:x1])
            lay = cv2.remap(layer, m1, m2, cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT, borderValue=0)
            m = o.draw[y0:y1, x0:x1]
            cover = lay[..., 3:4] * m
            px = self._still[y0:y1, x0:x1] * (1.0 - cover) + lay[..., :3] * (m * gain)
            out.append(((x0, y0, x1, y1), px))
        return out

    def _static_layers(self) -> np.ndarray:
        """Raw-image layers outside the map: the mirror housing and rim, the robot and camera."""
        o = self._optics
        assert isinstance(o, _Optics)
        w, h = o.size
        rng = np.random.default_rng([self.seed, 5])
        img = np.empty((h, w, 3), np.float32)
        rho = o.rho
        img[:] = (28.0 + 10.0 * _noise(rng, (h, w), 4.0))[..., None]
        ring = np.abs(rho - o.rim - 2.5) < 2.5
        img[ring] = 150.0
        img[o.inner] = 60.0
        lens = o.inner & (rho < 0.4 * (float(rho[o.inner].max()) if o.inner.any() else 0.0))
        img[lens] = 12.0
        return np.clip(img + 0.5, 0, 255).astype(np.uint8)

    def _track_people(self) -> list[list[tuple[bool, float, float, int]]]:
        """Per person, per frame: (present, bearing, distance, phase index)."""
        out = []
        for p in self.people:
            rows = []
            walked = 0.0
            prev = None
            state: Callable[[float], tuple[float, float]] = p.state
            if type(p) is Person:                            # its keyframes sorted once, not per frame
                state = partial(_state_of, _sorted_path(p.path))
            for i in range(self.frames):
                t = i / self.fps
                b, d = state(t)
                if prev is not None:
                    pb, pd = prev
                    db = math.radians(float(wrap_degrees(b - pb)))
                    walked += math.sqrt(max(0.0, d * d + pd * pd - 2 * d * pd * math.cos(db)))
                prev = (b, d)
                ph = int(round(walked / STRIDE * N_PHASES)) % N_PHASES
                rows.append((p.present(t), b, d, ph))
            out.append(rows)
        return out

    # -- per frame
    def __len__(self) -> int:
        return self.frames

    def __iter__(self) -> Iterator[Frame]:
        for i in range(self.frames):
            yield self.render(i)

    def truth(self, i: int) -> tuple[list[PersonTruth], list[tuple[int, float, float]]]:
        """The people's ground truth at frame i, and the drawing order
        (index, bearing, distance), far first."""
        states = [rows[i] for rows in self._people_states]
        present = [(k, s[1], s[2]) for k, s in enumerate(states) if s[0]]
        order = sorted(present, key=lambda x: (-x[2], x[0]))
        truth = []
        for k, (pr, b, d, _) in enumerate(states):
            p = self.people[k]
            wdeg = 2.0 * math.degrees(math.atan(p.width / (2.0 * d)))
            occ = 0.0
            if pr:
                nearer = []
                for j, bj, dj in present:
                    if j != k and (dj < d or (dj == d and j > k)):
                        wj = 2.0 * math.degrees(math.atan(self.people[j].width / (2.0 * dj)))
                        c = b + float(wrap_degrees(bj - b))
                        nearer.append((c - wj / 2, c + wj / 2))
                occ = _interval_cover(b - wdeg / 2, b + wdeg / 2, nearer) / wdeg
            truth.append(PersonTruth(id=k, bearing=round(b, 4), width=round(wdeg, 4), distance=round(d, 4),
                                     visible=bool(pr and occ < 0.5), present=bool(pr), occlusion=round(occ, 4)))
        return truth, order

    def render(self, i: int) -> Frame:
        """Frame i (0 <= i < len(self))."""
        if not 0 <= i < self.frames:
            raise IndexError(f"frame {i} outside 0..{self.frames - 1}")
        o = self._optics
        cam = self.camera
        rng = np.random.default_rng([self.seed, 1, i])
        w, h = o.size
        start = 3 * int(rng.integers(0, self._bank_offsets + 1))
        truth, order = self.truth(i)
        patches: list[tuple[tuple[int, int, int, int], np.ndarray]] = []
        if self._still is not None:
            raw = self._still
            patches = self._over_still(i, order)
        else:
            assert isinstance(o, _Optics)
            env = self._env
            if order:
                env = env.copy()
                for k, b, d in order:
                    phase = self._people_states[k][i][3]
                    _composite(env, self._sprites[k][phase], b, d, cam.height)
                env[:, :PAD] = env[:, ENV_W:ENV_W + PAD]
                env[:, ENV_W + PAD:] = env[:, PAD:2 * PAD]
            # the map is seen inside the optics' box only: outside it every pixel is static
            x0, y0, x1, y1 = o.box
            raw = np.empty((h, w, 3), np.uint8)
            cv2.remap(env, o.map1, o.map2, cv2.INTER_LINEAR, dst=raw[y0:y1, x0:x1], borderMode=cv2.BORDER_REPLICATE)
            cv2.copyTo(self._static, o.static_mask, raw)
        grid, base, gain = self._lights.at(i, np.random.default_rng([self.seed, 6, i]))
        if grid is None:
            key = tuple(base.tolist())
            if isinstance(o, _Optics):                     # shared by the simulations of a camera geometry
                field_ = _cached(_FIELDS, (o.geometry.key, key), lambda: o.vignette * base, keep=8)
            else:
                if self._field_cache[0] != key:
                    self._field_cache = (key, o.vignette * base)
                field_ = self._field_cache[1]
        else:
            half = cv2.remap(grid, o.lmap1, o.lmap2, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
            field_ = cv2.resize(half, (w, h), interpolation=cv2.INTER_LINEAR)
            cv2.multiply(field_, o.vignette, dst=field_)
        out = cv2.multiply(raw, field_, dtype=cv2.CV_32F)
        for (x0, y0, x1, y1), px in patches:               # the people over a still, lit the same way
            out[y0:y1, x0:x1] = cv2.multiply(px, field_[y0:y1, x0:x1], dtype=cv2.CV_32F)
        # in place from here on (each fresh 640x480x3 float image costs more than the arithmetic)
        if cam.noise > 0:
            noise = self._bank[start:start + h * w * 3].reshape(h, w, 3)
            cv2.scaleAdd(noise, float(cam.noise), out, dst=out)
        cv2.max(out, 0.0, dst=out)
        out = cv2.convertScaleAbs(out)
        return Frame(index=i, time=round(i / self.fps, 6), image=out, people=truth, gain=round(float(gain), 5),
                     events=list(self._lights.events.get(i, [])))

    # -- ground truth files
    def _columns(self) -> list[str]:
        cols = ["frame", "time", "people"]
        for k in range(len(self.people)):
            cols += [f"person{k}_bearing", f"person{k}_width", f"person{k}_distance"]
        return cols + ["gain", "events"]

    def truth_rows(self) -> list[dict]:
        """One dict per frame with the CSV's columns (person values None when
        not visible, events as ';'-separated text); no rendering needed."""
        rows = []
        for i in range(self.frames):
            truth, _ = self.truth(i)
            _, _, gain = self._lights.at(i, np.random.default_rng([self.seed, 6, i]))
            row: dict = {"frame": i, "time": round(i / self.fps, 6), "people": sum(p.visible for p in truth)}
            for p in truth:
                row[f"person{p.id}_bearing"] = p.bearing if p.visible else None
                row[f"person{p.id}_width"] = p.width if p.visible else None
                row[f"person{p.id}_distance"] = p.distance if p.visible else None
            row["gain"] = round(float(gain), 5)
            row["events"] = ";".join(self._lights.events.get(i, []))
            rows.append(row)
        return rows

    def write_truth(self, path: str | os.PathLike) -> Path:
        """Writes the ground truth CSV (one row per frame, :func:`dpsym.truth.write_truth`
        with this simulation's columns); returns its path."""
        return write_truth(path, self.truth_rows(), self._columns())

    def write_video(self, path: str | os.PathLike, progress: Callable[[int, int], None] | bool | None = None,
                    fourcc: str | None = None) -> Path:
        """Writes the frames as a video (``.mp4``: 'mp4v', ``.avi``: 'MJPG',
        or ``fourcc``) and the ground truth beside it (same name, ``.csv``);
        returns the video's path. ``progress(done, total)`` is called after
        every frame written (see :func:`_progress`). OSError when the folder
        is missing; :class:`dpsym.frames.StreamError` when the writer cannot
        be opened or the disk fills up (the video is finalised with the
        frames before: :class:`dpsym.frames.VideoSink`)."""
        report = _progress(progress)
        path = Path(path)
        suffix = path.suffix.lower()
        if fourcc is None:
            if suffix == ".mp4":
                fourcc = "mp4v"
            elif suffix == ".avi":
                fourcc = "MJPG"
            else:
                raise ValueError(f"video path must end in .mp4 or .avi (or give fourcc), got {str(path)!r}")
        if len(fourcc) != 4:
            raise ValueError(f"fourcc must be 4 characters, got {fourcc!r}")
        try:
            sink = VideoSink(str(path), self.fps, fourcc=fourcc)
        except InputError as e:
            raise OSError(str(e)) from None
        with sink:
            for frame in self:
                sink.write(frame.image)
                if report is not None:
                    report(frame.index + 1, self.frames)
        self.write_truth(path.with_suffix(".csv"))
        return path

    def write_frames(self, folder: str | os.PathLike, progress: Callable[[int, int], None] | bool | None = None) -> Path:
        """Writes frame_00000.png ... and truth.csv into ``folder`` (created);
        returns it. ``progress(done, total)`` is called after every frame
        written (see :func:`_progress`)."""
        report = _progress(progress)
        folder = Path(folder)
        folder.mkdir(parents=True, exist_ok=True)
        for frame in self:
            p = folder / f"frame_{frame.index:05d}.png"
            write_image(p, frame.image, [cv2.IMWRITE_PNG_COMPRESSION, 1])
            if report is not None:
                report(frame.index + 1, self.frames)
        self.write_truth(folder / "truth.csv")
        return folder

    def __repr__(self) -> str:
        return (f"Simulation({self.name + ', ' if self.name else ''}frames={self.frames}, fps={self.fps}, "
                f"seed={self.seed}, people={len(self.people)}, lighting={len(self.lighting)})")
