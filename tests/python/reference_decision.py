"""A plain numpy reference of the fused detector's decision, written from
docs/decision.md (not from the C++): the evidences, the calibration, the
levels, the Student-t bound (by bisection on the t CDF written with
math.lgamma and a midpoint integral), confirmation and adaptation. The dense
symmetry image S comes from dpsym.SignaturePipeline (an upstream stage with
its own conformance tests).

SingleReference is the single-evidence rule of the same document (section
"Single-evidence detectors") on a given evidence; IntensityReference feeds
it the intensity detectors' evidences (the median filter, the Gaussian blur
and MOG2 from cv2, upstream stages; opencv-python is another OpenCV build
than the one the module links)."""

import math

import cv2
import numpy as np


def smooth(v, k):
    if k == 0:
        return v.astype(np.float64)
    p = np.concatenate([v[-k:], v, v[:k]])
    return np.array([p[i:i + 2 * k + 1].sum() for i in range(len(v))]) / (2 * k + 1)


def t_cdf(t, df, steps=2000):
    """P(T <= t): 1/2 + the integral of the t density from 0 to t (Simpson's rule)."""
    c = math.exp(math.lgamma((df + 1) / 2) - math.lgamma(df / 2)) / math.sqrt(df * math.pi)
    f = lambda x: c * (1 + x * x / df) ** (-(df + 1) / 2)
    h = t / steps
    s = f(0) + f(t) + sum((4 if i % 2 else 2) * f(i * h) for i in range(1, steps))
    return 0.5 + s * h / 3


def t_quantile(p, df):
    lo, hi = 0.0, 1.0
    while t_cdf(hi, df) < p:
        lo, hi = hi, 2 * hi
    for _ in range(60):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if t_cdf(mid, df) < p else (lo, mid)
    return (lo + hi) / 2


_K = {}


def bound(n, pfa):
    if (n, pfa) not in _K:
        _K[(n, pfa)] = t_quantile(1 - pfa, n - 1) * math.sqrt(1 + 1 / n)
    return _K[(n, pfa)]


def floor(v, f):
    return np.maximum(v, max(f * np.median(v), 1e-9))


def g(z):
    m = np.median(z)
    return z / m if m > 1 else z


class _Rule:
    """One rule of the fused detector: its lag, noise levels, null samples, masks."""

    def __init__(self, lag):
        self.lag, self.hold = lag, 0
        self.nulls = {"I": [], "S": []}
        self.masks = []  # the last lag compared frames' masks


class Reference:
    def __init__(self, pipeline, p):
        self.pipe, self.p = pipeline, p
        self.seen = 0
        self.rules = [_Rule(1)] + ([_Rule(p.lag)] if p.lag > 1 else [])
        self.pastL, self.pastS = [], []  # the last lag frames

    def _L(self, plain):
        lg = np.log(cv2.medianBlur(plain, 5).astype(np.float32) + np.float32(self.p.log_offset))
        return lg - cv2.GaussianBlur(lg, (0, 0), self.p.blur_sigma)

    def _stats(self, rule, m, sfloor):
        x = np.array(rule.null[m][-self.p.window:])
        return x.mean(), max(x.std(ddof=1), sfloor), bound(len(x), self.p.false_alarm_rate)

    def _evidences(self, rule, L, S):
        p = self.p
        b = max(len(self.pastL) - rule.lag, 0)  # frame max(t - lag, 0)
        e = {"I": smooth(np.abs(L - self.pastL[b]).sum(axis=0), p.smoothing),
             "S": smooth(np.abs(S - self.pastS[b]).sum(axis=0), p.smoothing)}
        if rule.lag > 1:
            e["R"] = smooth(np.minimum(np.abs(L - self.pastL[b]), np.abs(L - self.pastL[-1])).sum(axis=0),
                            p.smoothing)
        return e

    def _decide(self, rule, e):
        p = self.p
        W = len(e["I"])
        zI, zS = g(e["I"] / rule.noise["I"]), g(e["S"] / rule.noise["S"])
        zR = g(e["R"] / rule.noise["I"]) if rule.lag > 1 else zI  # the ROI's score: where the mover is now
        c = int(np.argmax(zR))
        start = (c - p.roi_width // 2) % W
        xI = math.log(zI.max())
        xS = math.log(zS[(start + np.arange(p.roi_width)) % W].max())
        muI, sdI, kI = self._stats(rule, "I", p.sigma_floor)
        muS, sdS, kS = self._stats(rule, "S", p.structure_sigma_floor)
        lI, lS = (xI - muI) / sdI, (xS - muS) / sdS
        raw = lI > kI and lS > kS
        det = raw
        if p.confirm:
            mask = (np.log(zI) - muI) / sdI > kI
            if raw:
                d = np.abs(np.arange(W) - c)
                near = np.minimum(d, W - d) <= p.confirm_radius
                det = len(rule.masks) == rule.lag and bool((rule.masks[0] & near).any())
            rule.masks = (rule.masks + [mask])[-rule.lag:]
        return {"detected": det, "level": min(lI, lS), "center": c, "still": not lI > kI and not lS > kS,
                "margin": min(abs(lI - kI), abs(lS - kS)), "z": (zI, zS)}

    def apply(self, pano, plain=None):
        p = self.p
        plain = pano if plain is None else plain
        S = self.pipe.compute(pano).symmetry.astype(np.float64)
        L = self._L(plain).astype(np.float64)
        es = [self._evidences(rule, L, S) for rule in self.rules] if self.pastL else None
        self.pastL, self.pastS = (self.pastL + [L])[-p.lag:], (self.pastS + [S])[-p.lag:]
        if self.seen < p.reference_frames:
            self.seen += 1
            for rule, e in zip(self.rules, es or []):
                for m in rule.nulls:
                    rule.nulls[m].append(e[m])
            if self.seen == p.reference_frames:
                for rule in self.rules:
                    rule.noise, rule.null = {}, {}
                    for m, ns in rule.nulls.items():
                        ns = np.array(ns)
                        rule.noise[m] = floor(ns.mean(axis=0), p.noise_floor)
                        K = len(ns)
                        rule.null[m] = [math.log(g(ns[j] / floor((ns.sum(0) - ns[j]) / (K - 1),
                                                                  p.noise_floor)).max()) for j in range(K)]
            return None
        out = [self._decide(rule, e) for rule, e in zip(self.rules, es)]
        best = max(range(len(out)), key=lambda i: (out[i]["detected"], out[i]["level"]))  # ties: the first
        still = all(o["still"] for o in out)
        for rule, e, o in zip(self.rules, es, out):
            rule.hold = max(rule.hold - 1, 0) if still else p.holdoff
            if still and rule.hold == 0 and p.adapt_rate > 0:
                for m, z in zip(("I", "S"), o["z"]):
                    rule.noise[m] = floor((1 - p.adapt_rate) * rule.noise[m] + p.adapt_rate * e[m], p.noise_floor)
                    rule.null[m].append(math.log(z.max()))
        return {"detected": out[best]["detected"], "level": out[best]["level"], "center": out[best]["center"],
                "margin": min(o["margin"] for o in out)}


class SingleReference:
    """The single-evidence decision on evidences given frame by frame (None: the first frame)."""

    def __init__(self, p):
        self.p = p
        self.seen, self.hold = 0, 0
        self.nulls, self.mask = [], None

    def apply(self, e):
        p = self.p
        if self.seen < p.reference_frames:
            self.seen += 1
            if e is not None:
                self.nulls.append(e)
            if self.seen == p.reference_frames:
                es = np.array(self.nulls)
                K = len(es)
                self.noise = floor(es.mean(axis=0), p.noise_floor)
                self.null = [math.log(g(es[j] / floor((es.sum(0) - es[j]) / (K - 1), p.noise_floor)).max())
                             for j in range(K)]
            return None
        W = len(e)
        z = g(e / self.noise)
        c = int(np.argmax(z))
        x = math.log(z.max())
        sample = np.array(self.null[-p.window:])
        mu, sd = sample.mean(), max(sample.std(ddof=1), p.sigma_floor)
        k = bound(len(sample), p.false_alarm_rate)
        level = (x - mu) / sd
        det = level > k
        if p.confirm:
            mask = (np.log(z) - mu) / sd > k
            if det:
                d = np.abs(np.arange(W) - c)
                det = self.mask is not None and bool((self.mask & (np.minimum(d, W - d) <= p.confirm_radius)).any())
            self.mask = mask
        still = not level > k
        self.hold = max(self.hold - 1, 0) if still else p.holdoff
        if still and self.hold == 0 and p.adapt_rate > 0:
            self.noise = floor((1 - p.adapt_rate) * self.noise + p.adapt_rate * e, p.noise_floor)
            self.null.append(x)
        return {"detected": bool(det), "level": level, "center": c, "bound": k, "z": z}


class IntensityReference:
    """The intensity detector of docs/decision.md: its evidence by ``p.kind``, then SingleReference."""

    def __init__(self, p):
        self.p, self.prev = p, None
        self.decision = SingleReference(p)
        self.mog = cv2.createBackgroundSubtractorMOG2(history=p.history, varThreshold=p.var_threshold,
                                                      detectShadows=False) if p.kind == "mog2" else None
        self.evidences = []

    def evidence(self, pano):
        p = self.p
        if p.kind == "mog2":
            fg = self.mog.apply(pano)
            first, self.prev = self.prev is None, True
            return None if first else smooth(fg.sum(axis=0) / 255.0, p.smoothing) + p.count_offset
        if p.kind == "lognorm":
            lg = np.log(cv2.medianBlur(pano, 5).astype(np.float64) + p.log_offset)
            cur = lg - cv2.GaussianBlur(lg, (0, 0), p.blur_sigma)
        else:
            cur = pano.astype(np.float64)
        prev, self.prev = self.prev, cur
        return None if prev is None else smooth(np.abs(cur - prev).sum(axis=0), p.smoothing)

    def apply(self, pano):
        e = self.evidence(pano)
        self.evidences.append(e)
        return self.decision.apply(e)


class SymmetryReference:
    """docs/decision.md, "The symmetry detector's decision": the decision of
    a dpsym.MotionDetector (reference frames from ``apply`` only, update
    fixed), from the signatures and symmetry images of dpsym.SignaturePipeline;
    the errors written from docs/signatures.md in numpy (mean, population
    variance)."""

    def __init__(self, pipeline, motion):
        self.pipe, self.p = pipeline, motion
        self.sigs, self.diffs = [], []
        self.prev_s = self.prev_S = None
        self.calibrated_on = 0
        self.mask, self.hold = None, 0

    def _error(self, refs, s, S):
        p = self.p
        if p.error == "signature_difference":
            return (self.prev_s - s) ** 2
        if p.error == "symmetry_difference":
            return np.abs(S - self.prev_S).sum(axis=0)
        refs = np.array(refs)
        e = (refs.mean(axis=0) - s) ** 2
        return e / np.maximum(refs.var(axis=0), p.variance_floor) if p.error == "zscore" else e

    def _calibrate(self):
        p = self.p
        K = len(self.sigs)
        if K < 3:
            return False
        if p.error in ("signature_difference", "symmetry_difference"):
            nulls = list(self.diffs)
        else:
            nulls = [self._error(self.sigs[:j] + self.sigs[j + 1:], self.sigs[j], None) for j in range(K)]
        if len(nulls) < 2:
            return False
        es = np.array([smooth(e, p.smoothing) for e in nulls])
        M = len(es)
        self.noise = floor(es.mean(axis=0), p.noise_floor)
        self.null = [math.log(max(g(es[j] / floor((es.sum(0) - es[j]) / (M - 1), p.noise_floor)).max(), 1e-300))
                     for j in range(M)]
        self.mask, self.hold = None, 0
        self.calibrated_on = K + len(self.diffs)
        return True

    def apply(self, pano):
        """None for a reference frame, else a dict: detected (None without a
        decision), level, center (the ROI's), bound k."""
        p = self.p
        res = self.pipe.compute(pano)
        s, S = res.signature.astype(np.float64), res.symmetry.astype(np.float64)
        if len(self.sigs) < p.reference_frames:
            if p.error == "signature_difference" and self.prev_s is not None:
                self.diffs.append((self.prev_s - s) ** 2)
            if p.error == "symmetry_difference" and self.prev_S is not None:
                self.diffs.append(np.abs(S - self.prev_S).sum(axis=0))
            self.sigs.append(s)
            self.prev_s, self.prev_S = s, S
            return None
        e = smooth(self._error(self.sigs, s, S), p.smoothing)
        self.prev_s, self.prev_S = s, S
        c = int(np.argmax(e))
        W = len(e)
        if self.calibrated_on != len(self.sigs) + len(self.diffs) and not self._calibrate():
            return {"detected": None, "level": math.nan, "center": c, "bound": math.nan}
        z = g(e / self.noise)
        x = math.log(max(z.max(), 1e-300))
        xs = np.array(self.null[-p.window:])
        mu, sd, k = xs.mean(), max(xs.std(ddof=1), p.sigma_floor), bound(len(xs), p.false_alarm_rate)
        level = (x - mu) / sd
        raw = level > k
        det = raw
        if p.confirm:
            mask = (np.log(np.maximum(z, 1e-300)) - mu) / sd > k
            if raw:
                d = np.abs(np.arange(W) - c)
                near = np.minimum(d, W - d) <= p.confirm_radius
                det = self.mask is not None and bool((self.mask & near).any())
            self.mask = mask
        self.hold = p.holdoff if raw else max(self.hold - 1, 0)
        if not raw and self.hold == 0 and p.adapt_rate > 0:
            self.noise = floor((1 - p.adapt_rate) * self.noise + p.adapt_rate * e, p.noise_floor)
            self.null.append(x)
        return {"detected": bool(det), "level": level, "center": c, "bound": k}
