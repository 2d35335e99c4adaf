"""The simulator's caches (dpsym issue 23, item 7) render the same bytes as
rendering everything afresh: tests/python/reference_render.py is the frozen
pre-cache computation (camera tables per heading, the room's map over the
full grid, every walking phase, a fresh noise bank and static layers)."""

from dataclasses import replace

import numpy as np
import pytest

import reference_render as ref
from dpsym import simulate
from dpsym.angles import wrap_degrees
from dpsym.simulate import routes
from dpsym.simulate.camera import _column_table
from dpsym.simulate.people import _person_sprites
from dpsym.simulate.room import _room_env


def assert_same(got, want, what):
    assert got.dtype == want.dtype and got.shape == want.shape, what
    d = np.abs(got.astype(int) - want.astype(int))
    assert d.max() == 0, f"{what}: {np.count_nonzero(d)} values differ, by up to {d.max()}"


def test_route_visits_are_the_reference_frames():
    # every run of the evaluation at two places of one area (the second reuses the area's
    # furnishing and the camera's geometry) and at the first place of the next area
    r = routes.Route.generate(places=14, seed=0)
    runs = [("map", 0)] + [(c, 1 + k) for k, c in enumerate(routes.CONDITIONS)]
    for index in (0, 1, 12):
        p = r.places[index]
        got = r.place_visits(index, runs)
        assert [v.condition for v, _ in got] == [c for c, _ in runs]
        for (v, frame), (condition, seed) in zip(got, runs):
            _, lighting, people = r.visits(condition, seed)[index]
            env, _ = ref.room_map(v.room, r.camera.height, p.seed)      # offpath: seen from where it stood
            cam = replace(r.camera, azimuth_offset=float(v.heading), noise=r.camera.noise * v.noise)  # night
            want = ref.render(cam, env, p.seed, routes._noise_frame(condition, seed), people, lighting)
            assert_same(frame, want, f"{p.label} {condition}")
    # the caches are left as they were: the mapping run's frame again, after the others
    v0, _, _ = r.visits("map", 0)[0]
    first = r.place_visits(0, runs[:1])[0][1]
    assert_same(r.render(v0, 0), first, "room0/0 map again")


def test_simulation_frames_are_the_reference_frames():
    # a motion scenario with people (one with its own look), props, a lamp, a sector flicker,
    # a moving shadow, another heading, no flip and more vignetting than the default
    cam = simulate.Camera(azimuth_offset=37.5, flip=False, vignetting=0.3)
    people = [simulate.Person.walking(bearing=20.0, distance=2.0, speed=25.0),
              simulate.Person.walking(bearing=-120.0, distance=3.1, speed=-15.0, look=12345)]
    props = [simulate.Prop(bearing=100.0, distance=2.5, kind="vase"), simulate.Prop(bearing=-40.0, distance=3.0,
                                                                                    kind="column")]
    lighting = [simulate.Lamp(bearing=60.0, on=0.2), simulate.Flicker(depth=0.3, start=0.0, bearing=-90.0),
                simulate.Patch(bearing=150.0, speed=20.0)]
    room = simulate.Room.generate(5)
    sim = simulate.Simulation(camera=cam, people=people, lighting=lighting, props=props, frames=20, fps=15.0,
                              seed=5, room=room)
    env, _ = ref.room_map(room, cam.height, 5)
    for i in (19, 0, 7):
        want = ref.render(cam, env, 5, i, people, lighting, props, frames=20, fps=15.0)
        assert_same(sim.render(i).image, want, f"frame {i}")
    # the same room and geometry at another heading (the camera's tables are shared), no props
    cam2 = replace(cam, azimuth_offset=-142.25)
    sim2 = simulate.Simulation(camera=cam2, people=people[:1], frames=20, fps=15.0, seed=5, room=room)
    assert_same(sim2.render(3).image, ref.render(cam2, env, 5, 3, people[:1], frames=20, fps=15.0), "heading -142.25")
    # the same seed and heading with another vignetting: not the cached light field of the first
    cam3 = replace(cam2, vignetting=0.05)
    sim3 = simulate.Simulation(camera=cam3, frames=20, fps=15.0, seed=5, room=room)
    assert_same(sim3.render(3).image, ref.render(cam3, env, 5, 3, frames=20, fps=15.0), "vignetting 0.05")


@pytest.mark.parametrize("room, height, seed", [
    (simulate.Room.generate(3), 1.0, 3),
    # a small room with the camera close under the ceiling, off centre
    (simulate.Room(depth=3.0, width=2.0, offset=(0.4, 0.3), ceiling=2.2), 1.9, 11),
])
def test_room_map_is_the_reference_map(room, height, seed):
    env, items = _room_env(room, height, seed)
    want, want_items = ref.room_map(room, height, seed)
    assert env.dtype == want.dtype == np.float32
    assert np.array_equal(env.view(np.uint32), want.view(np.uint32))
    assert items == want_items
    # another camera position in a room of the same size and seed shares the furnishing
    moved = replace(room, offset=(room.offset[0] - 0.5, room.offset[1] + 0.25))
    env2, items2 = _room_env(moved, height, seed)
    want2, want_items2 = ref.room_map(moved, height, seed)
    assert np.array_equal(env2.view(np.uint32), want2.view(np.uint32)) and items2 == want_items2


@pytest.mark.parametrize("flip", [True, False])
def test_column_table_is_the_wrapped_bearing(flip):
    rng = np.random.default_rng(4)
    theta = np.degrees(np.arctan2(rng.normal(size=(60, 80)), rng.normal(size=(60, 80))))
    theta[0, :6] = [-180.0, 180.0, 0.0, -0.0, np.nan, 179.99999999999997]
    bad = ~np.isfinite(theta)
    for offset in (-180.0, -179.999, -0.0, 0.0, 33.3, 179.999, 180.0, 400.0, -725.5, 1e-300):
        b = wrap_degrees(offset - theta) if flip else wrap_degrees(theta - offset)
        b = np.where(np.isfinite(b), b, 0.0)
        want = ((b + 180.0) / 0.25 - 0.5 + 2).astype(np.float32)
        got = _column_table(theta, bad, offset, flip, 0.25, 2)
        assert np.array_equal(got.view(np.uint32), want.view(np.uint32)), offset


def test_walking_phases_drawn_on_demand_are_the_reference_phases():
    lazy = _person_sprites(np.random.default_rng([7, 2]), 1.8, 0.55)
    eager = ref.person_sprites(np.random.default_rng([7, 2]), 1.8, 0.55)
    assert len(lazy) == len(eager) == 8
    for k in (5, 0, 7, 5, -1):
        assert lazy[k].top == eager[k].top
        assert np.array_equal(lazy[k].bgra.view(np.uint32), eager[k].bgra.view(np.uint32)), k
    assert [s.bgra.shape for s in lazy[1:3]] == [s.bgra.shape for s in eager[1:3]]
