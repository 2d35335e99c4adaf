"""The simulator's rendering before its caches (dpsym issue 23, item 7), kept
as the reference the cached path must match byte for byte.

A frozen copy of the per-visit computation as it was when every
:class:`dpsym.simulate.Simulation` built everything itself: the camera's
tables over the whole image for its heading (:func:`optics`), the room's
environment map over the full (bearing, elevation) grid (:func:`build_room`),
the static layers, the noise bank, all eight walking phases of each person,
and the frame (:func:`render`). It shares with the package only what the
caches did not touch: the furniture painters and texture helpers of
``dpsym.simulate.room``, the lighting model, the sprite compositing and the
prop sprites. Slow on purpose (no caching at all).
"""

import math

import cv2
import numpy as np

from dpsym.angles import wrap_degrees
from dpsym.simulate.lighting import _LightModel
from dpsym.simulate.maps import E_MAX, E_MIN, ENV_H, ENV_W, LPAD, LRES, PAD, RES, SPRITE_RES, _pad
from dpsym.simulate.people import N_PHASES, STRIDE, _composite, _finish_sprite, _prop_sprite, _Sprite
from dpsym.simulate.room import _ITEM_P, _ITEMS, _Canvas, _colour, _noise


class Optics:
    """The camera's tables, all computed for its heading."""

    def __init__(self, cam):
        w, h = cam.image_size
        model = cam.model()
        region = cam.mirror_region()
        xs, ys = np.meshgrid(np.arange(w, dtype=np.float64), np.arange(h, dtype=np.float64))
        d = np.asarray(model.unproject(np.stack([xs, ys], -1).reshape(-1, 2)), dtype=np.float64).reshape(h, w, 3)
        theta = np.degrees(np.arctan2(d[..., 1], d[..., 0]))
        phi = np.degrees(np.arcsin(np.clip(-d[..., 2], -1.0, 1.0)))
        bearing = wrap_degrees(cam.azimuth_offset - theta) if cam.flip else wrap_degrees(theta - cam.azimuth_offset)
        cx, cy = region.centre
        rho = np.hypot(xs - cx, ys - cy)
        rim = region.outer_radius + cam.rim_margin
        ok = np.isfinite(phi) & (rho <= rim)
        self.housing = ~ok                                   # outside the mirror
        self.inner = ok & (phi < E_MIN + RES)                # the robot and camera below the map
        env = ok & ~self.inner
        bearing = np.where(np.isfinite(bearing), bearing, 0.0)
        phi = np.where(np.isfinite(phi), phi, E_MIN)
        self.bearing, self.elevation, self.rho, self.rim = bearing, phi, rho, rim
        mx = ((bearing + 180.0) / RES - 0.5 + PAD).astype(np.float32)
        my = ((E_MAX - np.clip(phi, E_MIN, E_MAX)) / RES - 0.5).astype(np.float32)
        self.map1, self.map2 = cv2.convertMaps(mx, my, cv2.CV_16SC2)
        self.static = ~env
        # the lighting is smooth: its grid is remapped at half resolution, then resized
        hw, hh = (w + 1) // 2, (h + 1) // 2
        hx, hy = np.meshgrid(2.0 * np.arange(hw) + 0.5, 2.0 * np.arange(hh) + 0.5)
        dh = np.asarray(model.unproject(np.stack([hx, hy], -1).reshape(-1, 2)), dtype=np.float64).reshape(hh, hw, 3)
        th = np.degrees(np.arctan2(dh[..., 1], dh[..., 0]))
        ph = np.degrees(np.arcsin(np.clip(-dh[..., 2], -1.0, 1.0)))
        bh = wrap_degrees(cam.azimuth_offset - th) if cam.flip else wrap_degrees(th - cam.azimuth_offset)
        bh = np.where(np.isfinite(bh), bh, 0.0)
        ph = np.where(np.isfinite(ph), ph, E_MIN)
        lmx = ((bh + 180.0) / LRES - 0.5 + LPAD).astype(np.float32)
        lmy = ((E_MAX - np.clip(ph, E_MIN, E_MAX)) / LRES - 0.5).astype(np.float32)
        self.lmap1, self.lmap2 = cv2.convertMaps(lmx, lmy, cv2.CV_16SC2)
        self.static_mask = self.static.astype(np.uint8)
        v = 1.0 - cam.vignetting * np.clip(rho / rim, 0.0, 1.0) ** 2
        self.vignette = np.repeat(v[..., None], 3, axis=2).astype(np.float32)
        self.size = (w, h)
        self.centre = (cx, cy)


def build_room(room, cam_height, rng):
    """The room's environment map (float32 ENV_H x ENV_W x 3) and its item list."""
    xb, xf, yl, yr = room.bounds()
    Wy, Wx = yr - yl, xf - xb
    lengths = [Wy, Wx, Wy, Wx]                 # front, right, back, left (clockwise from above)
    Hc = room.ceiling
    paint = _colour(rng, rng.choice([(200, 205, 210), (180, 200, 215), (205, 200, 185), (190, 205, 195)]), 8)
    walls, items = [], []
    door_wall = int(rng.integers(4)); window_wall = (door_wall + int(rng.integers(1, 4))) % 4
    kinds = list(_ITEM_P); weights = np.array([_ITEM_P[k] for k in kinds], float); weights /= weights.sum()
    for k, L in enumerate(lengths):
        c = _Canvas(L, Hc, paint * float(rng.uniform(0.88, 1.04)), rng)
        c.img *= 1.0 + 0.03 * _noise(rng, (c.h, c.w), 25.0)[..., None] + 0.015 * _noise(rng, (c.h, c.w), 1.0)[..., None]
        x = float(rng.uniform(0.3, 0.9))
        forced = ["door"] if k == door_wall else []
        if k == window_wall:
            forced.append("window")
        while x < L - 0.5:
            kind = forced.pop(0) if forced else str(rng.choice(kinds, p=weights))
            fn = _ITEMS[kind]
            seed_item = int(rng.integers(1 << 62))
            probe = _Canvas(3.0, Hc, paint, np.random.default_rng(0))    # measure the width first
            w = fn(probe, 0.5, np.random.default_rng(seed_item), k)
            if x + w + 0.45 > L:
                if kind in ("door", "window") and w < L - 0.9:
                    x = max(0.45, L - 0.45 - w)
                else:
                    break
            fn(c, x, np.random.default_rng(seed_item), k)
            items.append({"kind": kind, "wall": k, "s": x, "width": w})
            x += w + float(rng.uniform(0.25, 1.2))
        c.rect(0, 0, L, 0.08, paint * 0.7)                          # skirting board
        c.rect(0, Hc - 0.04, L, Hc, paint * 1.05)                   # cornice
        for _ in range(int(rng.integers(0, 3))):                    # sockets
            sx = float(rng.uniform(0.2, L - 0.2))
            c.rect(sx, 0.28, sx + 0.08, 0.36, (238, 238, 238))
        c.img[:, :2] *= 0.75                                         # the corner
        walls.append(c.img)
    strip = np.concatenate(walls, axis=1)
    strip = np.asarray(cv2.GaussianBlur(strip, (0, 0), 0.6), np.float32)
    starts = np.cumsum([0.0] + lengths[:-1])

    # floor and ceiling canvases over the room's rectangle (column = y - yl, row = xf - x)
    fw, fh = int(math.ceil(Wy / SPRITE_RES)), int(math.ceil(Wx / SPRITE_RES))
    wood = rng.random() < 0.6
    if wood:
        plank = _colour(rng, (70, 110, 150), 15)
        floor = np.empty((fh, fw, 3), np.float32); floor[:] = plank
        pw = int(round(0.15 / SPRITE_RES))
        var = 1.0 + 0.08 * rng.standard_normal(fw // pw + 1).astype(np.float32)
        floor *= np.repeat(var, pw)[:fw][None, :, None]
        floor *= 1.0 + 0.06 * _noise(rng, (fh, fw), 0.0)[..., None]
        floor = np.asarray(cv2.GaussianBlur(floor, (0, 0), sigmaX=0.5, sigmaY=6.0), np.float32)
        floor[:, ::pw] *= 0.75
    else:
        tile = _colour(rng, (150, 150, 150), 25)
        floor = np.empty((fh, fw, 3), np.float32); floor[:] = tile
        floor *= 1.0 + 0.05 * _noise(rng, (fh, fw), 2.0)[..., None]
        tp = int(round(0.4 / SPRITE_RES))
        floor[:, ::tp] *= 0.55; floor[::tp, :] *= 0.55
    if rng.random() < 0.6:                                           # a rug with a symmetric border
        rw, rh = int(rng.integers(150, 250)), int(rng.integers(100, 200))
        r0, c0 = int(rng.integers(0, max(1, fh - rh))), int(rng.integers(0, max(1, fw - rw)))
        rc = _colour(rng, (60, 60, 140), 30)
        floor[r0:r0 + rh, c0:c0 + rw] = rc
        floor[r0 + 10:r0 + rh - 10, c0 + 10:c0 + rw - 10] = rc * 1.5
        floor[r0 + 20:r0 + rh - 20, c0 + 20:c0 + rw - 20] = rc
    floor = np.clip(floor, 0, 255)
    ceil = np.empty_like(floor); ceil[:] = 232.0
    ceil *= 1.0 + 0.02 * _noise(rng, (fh, fw), 15.0)[..., None]
    for _ in range(int(rng.integers(2, 5))):                         # light panels
        pr, pc = int(rng.integers(0, max(1, fh - 60))), int(rng.integers(0, max(1, fw - 120)))
        ceil[pr:pr + 60, pc:pc + 120] = 200.0
        ceil[pr + 4:pr + 56, pc + 4:pc + 116] = 250.0

    # per pixel of the map: which surface, where on it
    bcol = (np.arange(ENV_W) + 0.5) * RES - 180.0
    erow = E_MAX - (np.arange(ENV_H) + 0.5) * RES
    B, E = np.meshgrid(np.radians(bcol), np.radians(erow))
    cb, sb = np.cos(B), np.sin(B)
    D = room.wall_distance(np.degrees(B))
    Z = cam_height + D * np.tan(E)
    px, py = D * cb, D * sb
    # wall coordinate s (clockwise from above)
    s = np.where(np.isclose(px, xf), (py - yl),
        np.where(np.isclose(py, yr), starts[1] + (xf - px),
        np.where(np.isclose(px, xb), starts[2] + (yr - py), starts[3] + (px - xb))))
    wx = (s / SPRITE_RES - 0.5).astype(np.float32)
    wy = ((Hc - Z) / SPRITE_RES - 0.5).astype(np.float32)
    env = cv2.remap(strip, wx, wy, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
    with np.errstate(divide="ignore", invalid="ignore"):
        tE = np.tan(E)
        Df = np.where(tE < 0, cam_height / -tE, np.inf)
        Dc = np.where(tE > 0, (Hc - cam_height) / tE, np.inf)
    fx, fy = Df * cb, Df * sb
    fmx = np.nan_to_num((fy - yl) / SPRITE_RES - 0.5, nan=-10, posinf=-10, neginf=-10).astype(np.float32)
    fmy = np.nan_to_num((xf - fx) / SPRITE_RES - 0.5, nan=-10, posinf=-10, neginf=-10).astype(np.float32)
    f_img = cv2.remap(floor, fmx, fmy, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
    cx_, cy_ = Dc * cb, Dc * sb
    cmx = np.nan_to_num((cy_ - yl) / SPRITE_RES - 0.5, nan=-10, posinf=-10, neginf=-10).astype(np.float32)
    cmy = np.nan_to_num((xf - cx_) / SPRITE_RES - 0.5, nan=-10, posinf=-10, neginf=-10).astype(np.float32)
    c_img = cv2.remap(ceil, cmx, cmy, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
    env = np.where((Z < 0)[..., None], f_img, env)
    env = np.where((Z > Hc)[..., None], c_img, env)
    # soft shading: darker low on the walls and towards the far corners
    env *= (0.92 + 0.08 * np.clip((Z / Hc), 0, 1))[..., None].astype(np.float32)
    # the robot's top plate below about -50 degrees
    robot = E < math.radians(-50.0)
    plate = np.float32(70.0) * (1.0 + 0.05 * _noise(rng, env.shape[:2], 3.0))
    env = np.where(robot[..., None], plate[..., None] * np.array([1.0, 1.0, 1.05], np.float32), env)
    bolt = (np.abs(((np.degrees(B) + 180) % 45) - 22.5) < 0.6) & (np.abs(np.degrees(E) + 56) < 0.8)
    env[bolt] = 170.0
    for it in items:                                                 # item bearings, for reference
        s_mid = it["s"] + it["width"] / 2
        k = it["wall"]
        u = s_mid
        if k == 0:
            p = (xf, yl + u)
        elif k == 1:
            p = (xf - (u), yr)
        elif k == 2:
            p = (xb, yr - u)
        else:
            p = (xb + u, yl)
        it["bearing"] = float(wrap_degrees(math.degrees(math.atan2(p[1], p[0]))))
        it["distance"] = float(math.hypot(*p))
        it["s"] += starts[k]
    return np.clip(env, 0, 255).astype(np.float32), items


def person_sprites(rng, height, width):
    """N_PHASES sprites of one person (walking phases); the look is drawn from rng."""
    ss = 2
    scale = ss / SPRITE_RES                                  # pixels per metre, supersampled
    SW = max(1.0, width + 0.4)
    top = height + 0.03
    W = int(round(SW * scale)); H = int(round(top * scale))
    X = lambda x: int(round((x + SW / 2) * scale))
    Z = lambda z: int(round((top - z) * scale))
    skin = _colour(rng, rng.choice([(150, 180, 220), (110, 140, 190), (70, 95, 140), (50, 70, 100)]), 10)
    hair = _colour(rng, rng.choice([(20, 25, 30), (40, 60, 90), (30, 40, 50), (150, 170, 190)]), 10)
    shirt = rng.uniform(30, 230, 3).astype(np.float32)
    trousers = _colour(rng, rng.choice([(120, 70, 40), (40, 40, 40), (100, 120, 130), (60, 90, 110)]), 15)
    shoes = _colour(rng, (30, 30, 35), 10)
    logo = rng.uniform(20, 240, 3).astype(np.float32)
    bag = _colour(rng, rng.choice([(30, 60, 90), (20, 20, 20), (60, 40, 120)]), 10)
    palette = {1: skin, 2: hair, 3: shirt, 4: trousers, 5: shoes, 6: bag, 7: logo, 8: np.array([30, 30, 30], np.float32)}
    tex = {3: 0.06 * _noise(rng, (H, W), 1.5), 4: 0.08 * _noise(rng, (H, W), 0.0),
           6: 0.05 * _noise(rng, (H, W), 2.0), 2: 0.1 * _noise(rng, (H, W), 1.0)}
    if rng.random() < 0.4:                                  # horizontal stripes (symmetric)
        period = float(rng.uniform(0.04, 0.1)) * scale
        tex[3] = tex[3] + 0.25 * (np.sin(np.arange(H) * 2 * np.pi / period) > 0)[:, None].astype(np.float32)
    has_bag = rng.random() < 0.5
    bag_side = 1 if rng.random() < 0.5 else -1
    logo_x = float(rng.choice([-1, 1])) * float(rng.uniform(0.05, 0.1))
    arm = 0.085
    ws = width / 2 - arm                                     # half width of the torso at the shoulders
    zs = height - 0.26                                       # shoulders
    zh = 0.52 * height                                       # hips
    zhand = 0.43 * height
    sprites = []
    for k in range(N_PHASES):
        ph = 2 * math.pi * k / N_PHASES
        lab = np.zeros((H, W), np.uint8)
        poly = lambda pts, v: cv2.fillPoly(lab, [np.array([(X(x), Z(z)) for x, z in pts], np.int32)], int(v))
        for side in (-1, 1):                                 # legs: the lifted foot swings
            lift = 0.07 * max(0.0, side * math.sin(ph))
            zf = 0.07 + lift
            poly([(0.0, zh + 0.02), (side * 0.88 * ws, zh + 0.02), (side * 0.15, zf), (side * 0.035, zf),
                  (side * 0.006, zh - 0.1), (0.0, zh - 0.1)], 4)
            cv2.ellipse(lab, (X(side * 0.095), Z(zf - 0.035)), (int(0.075 * scale), int(0.04 * scale)), 0, 0, 360, 5, -1)
        poly([(-ws + 0.03, zs + 0.03), (ws - 0.03, zs + 0.03), (ws, zs - 0.05), (0.88 * ws, zh - 0.05),
              (-0.88 * ws, zh - 0.05), (-ws, zs - 0.05)], 3)
        poly([(-0.04, zs + 0.06), (0.04, zs + 0.06), (0.04, zs), (-0.04, zs)], 1)      # neck
        for side in (-1, 1):                                 # arms: swing changes their apparent length
            zhd = zhand + 0.06 * max(0.0, -side * math.sin(ph))
            poly([(side * (ws - 0.02), zs + 0.02), (side * (ws + arm - 0.005), zs - 0.05),
                  (side * (ws + arm - 0.01), zhd + 0.08), (side * (ws + 0.005), zhd + 0.08)], 3)
            cv2.ellipse(lab, (X(side * (ws + arm / 2)), Z(zhd + 0.04)), (int(0.04 * scale), int(0.055 * scale)),
                        0, 0, 360, 1, -1)
        cv2.ellipse(lab, (X(0), Z(height - 0.115)), (int(0.085 * scale), int(0.115 * scale)), 0, 0, 360, 2, -1)
        cv2.ellipse(lab, (X(0), Z(height - 0.13)), (int(0.075 * scale), int(0.095 * scale)), 0, 0, 360, 1, -1)
        for side in (-1, 1):
            cv2.circle(lab, (X(side * 0.03), Z(height - 0.11)), int(0.011 * scale), 8, -1)
        cv2.rectangle(lab, (X(logo_x - 0.035), Z(zs - 0.06)), (X(logo_x + 0.035), Z(zs - 0.12)), 7, -1)
        if has_bag:
            bx = bag_side * (ws + arm * 0.3)
            poly([(bx - 0.09, zh + 0.12), (bx + 0.09, zh + 0.12), (bx + 0.09, zh - 0.12), (bx - 0.09, zh - 0.12)], 6)
            cv2.line(lab, (X(bx), Z(zh + 0.12)), (X(-bag_side * ws * 0.6), Z(zs + 0.02)), 6, max(1, int(0.02 * scale)))
        sprites.append(_finish_sprite(lab, palette, tex, top, width))
    return sprites


def static_layers(o, seed):
    """The raw-image layers outside the map (mirror housing and rim, the robot and camera)."""
    w, h = o.size
    rng = np.random.default_rng([seed, 5])
    img = np.empty((h, w, 3), np.float32)
    rho = o.rho
    img[:] = (28.0 + 10.0 * _noise(rng, (h, w), 4.0))[..., None]
    ring = np.abs(rho - o.rim - 2.5) < 2.5
    img[ring] = 150.0
    img[o.inner] = 60.0
    lens = o.inner & (rho < 0.4 * (float(rho[o.inner].max()) if o.inner.any() else 0.0))
    img[lens] = 12.0
    return np.clip(img + 0.5, 0, 255).astype(np.uint8)


def track_people(people, frames, fps):
    """Per person, per frame: (present, bearing, distance, phase index)."""
    out = []
    for p in people:
        rows = []
        walked = 0.0
        prev = None
        for i in range(frames):
            t = i / fps
            b, d = p.state(t)
            if prev is not None:
                pb, pd = prev
                db = math.radians(float(wrap_degrees(b - pb)))
                walked += math.sqrt(max(0.0, d * d + pd * pd - 2 * d * pd * math.cos(db)))
            prev = (b, d)
            ph = int(round(walked / STRIDE * N_PHASES)) % N_PHASES
            rows.append((p.present(t), b, d, ph))
        out.append(rows)
    return out


def room_map(room, cam_height, seed):
    """(environment map, items) of the room a simulation of ``seed`` builds."""
    return build_room(room, cam_height, np.random.default_rng([seed, 0]))


def render(camera, env, seed, i, people=(), lighting=(), props=(), frames=64, fps=15.0):
    """Frame i (BGR uint8) of ``Simulation(camera, people, lighting, frames, fps, seed, props, room)``
    computed from scratch, but for the room's map ``env`` (:func:`room_map` of the room)."""
    cam = camera
    o = Optics(cam)
    for k, prop in enumerate(props):
        sp = _prop_sprite(prop.kind, np.random.default_rng([seed, 4, k]), prop.height, prop.width)
        padded = _pad(env)
        _composite(padded, sp, float(wrap_degrees(prop.bearing)), prop.distance, cam.height)
        env = padded[:, PAD:-PAD]
    env = _pad(np.clip(env + 0.5, 0, 255).astype(np.uint8))
    static = static_layers(o, seed)
    sprites = []
    for k, p in enumerate(people):
        rng = np.random.default_rng([seed, 2, k] if p.look is None else [p.look, 2])
        sprites.append(person_sprites(rng, p.height, p.width))
    states = track_people(people, frames, fps)
    lights = _LightModel(list(lighting), frames, fps)
    w, h = cam.image_size
    bank = np.random.default_rng([seed, 3]).standard_normal((h * w * 3 * 3) // 2, dtype=np.float32)
    offsets = (bank.size - h * w * 3) // 3
    rng = np.random.default_rng([seed, 1, i])
    start = 3 * int(rng.integers(0, offsets + 1))
    now = [rows[i] for rows in states]
    order = sorted([(k, s[1], s[2]) for k, s in enumerate(now) if s[0]], key=lambda x: (-x[2], x[0]))
    if order:
        env = env.copy()
        for k, b, d in order:
            _composite(env, sprites[k][now[k][3]], b, d, cam.height)
        env[:, :PAD] = env[:, ENV_W:ENV_W + PAD]
        env[:, ENV_W + PAD:] = env[:, PAD:2 * PAD]
    raw = cv2.remap(env, o.map1, o.map2, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
    cv2.copyTo(static, o.static_mask, raw)
    grid, base, _ = lights.at(i, np.random.default_rng([seed, 6, i]))
    if grid is None:
        field_ = o.vignette * base
    else:
        half = cv2.remap(grid, o.lmap1, o.lmap2, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
        field_ = cv2.multiply(cv2.resize(half, (w, h), interpolation=cv2.INTER_LINEAR), o.vignette)
    out = cv2.multiply(raw, field_, dtype=cv2.CV_32F)
    if cam.noise > 0:
        out = cv2.scaleAdd(bank[start:start + h * w * 3].reshape(h, w, 3), float(cam.noise), out)
    return cv2.convertScaleAbs(cv2.max(out, 0.0))
