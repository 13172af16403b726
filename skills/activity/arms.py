"""Steps 3 and 4 of Fasola §4.5: hands from the arm silhouette, elbows, and the arm angles.

Region: body pixels minus the head and torso boxes (the seed's green and blue boxes), split at the
midline; slivers thinner than an arm (torso edges the box missed) are opened away. The seed searched
only above the chest line; we keep the region below it beside the torso so that arms held down or
diagonally down are seen too.

Hands, three rules:
* ``extrema`` — the seed's heuristics (seed-coach §6.2 rules 1–4): the topmost pixel if it is farther
  from the shoulder than the upper-arm length, else the outermost if it is, else the farthest of the
  extrema. It finds the hand's tip, not its centre.
* ``farthest`` — the plain "body pixel farthest from the shoulder": with a sharply bent elbow the
  elbow is farther out than the hand (vision-facts.md: fails on 17–23 % of random poses).
* ``geodesic`` — **our improvement**: a wavefront from the shoulder through the arm's own pixels
  (iterated dilation inside the mask, octagonal metric); the hand is where it arrives last, i.e. the
  far end of the arm measured *along* the arm, which a bent elbow cannot fool.

Elbows, two rules: ``pixel`` — the seed's body pixel farthest from the shoulder–hand line within
forearm length of the hand, which lands on the sleeve's outer edge; ``axes`` — **ours**: the same
rule on the arm's centre line (the centroids of the wavefront's level sets), then straight lines
fitted to each link away from the corner and intersected, which puts the elbow on the joint and
moves the face-based shoulder estimate onto the upper arm's axis. The centre line ends at the hand
centre (the fingertip's level sets past it bend off the forearm's axis and made straight arms look
bent); a link too short to fit (the torso box cuts the upper arm's root) gets the elbow that
average link lengths give only if it lies on the arm, else the arm's own corner.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from bus_schemas.perception import ArmAngles
from skills.activity.body import BodyFrame
from skills.activity.config import ArmPoseConfig

__all__ = ["ArmFit", "arm_angles", "arm_region", "fit_arm"]

SIDES = ("left", "right")


@dataclass(frozen=True)
class ArmFit:
    """One arm's joints in pixels of the image that was searched."""

    shoulder: tuple[float, float]
    elbow: tuple[float, float]
    hand: tuple[float, float]
    straight: bool  # no elbow bend was found; the elbow is placed on the shoulder–hand line

    def scaled(self, s: float) -> ArmFit:
        return ArmFit(*((p[0] * s, p[1] * s) for p in (self.shoulder, self.elbow, self.hand)), straight=self.straight)


def arm_angles(shoulder, elbow, hand, side: str) -> ArmAngles:
    """Planar arm angles (convention of ``bus_schemas.perception``) from three image points."""
    sign = 1.0 if side == "left" else -1.0
    su = math.degrees(math.atan2(sign * (elbow[0] - shoulder[0]), elbow[1] - shoulder[1]))
    sf = math.degrees(math.atan2(sign * (hand[0] - elbow[0]), hand[1] - elbow[1]))
    if su < -90.0:  # keep "up and slightly inward" near 180, not near −180
        su += 360.0
    bend = (sf - su + 180.0) % 360.0 - 180.0
    return ArmAngles(shoulder_deg=su, elbow_deg=bend)


def _box_slice(box, shape):
    x0, y0, x1, y1 = box
    h, w = shape
    return slice(max(0, int(y0)), min(h, int(math.ceil(y1)))), slice(max(0, int(x0)), min(w, int(math.ceil(x1))))


def arm_region(mask: np.ndarray, body: BodyFrame, cfg: ArmPoseConfig) -> np.ndarray:
    """Body pixels where arms can be: minus head and torso boxes, minus slivers thinner than an arm."""
    region = mask.copy()
    region[_box_slice(body.head_box, mask.shape)] = 0
    region[_box_slice(body.torso_box, mask.shape)] = 0
    k = int(round(cfg.body.arm_width_min * body.face_width))
    if k >= 3:
        kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (k, k))
        region = cv2.morphologyEx(region, cv2.MORPH_OPEN, kernel)
    return region


def _side_crop(region: np.ndarray, body: BodyFrame, side: str) -> tuple[np.ndarray, int]:
    cx = int(round(body.centre_x))
    cx = min(max(cx, 0), region.shape[1])
    return (region[:, cx:], cx) if side == "left" else (region[:, :cx], 0)


def _diamond(k: int) -> np.ndarray:
    r = np.arange(-k, k + 1)
    return (np.abs(r)[:, None] + np.abs(r)[None, :] <= k).astype(np.uint8)


def _geodesic(comp: np.ndarray, seed: np.ndarray, step: int, max_iter: int) -> np.ndarray:
    """Wavefront distance (in steps) from ``seed`` through ``comp``; −1 where it never arrives."""
    kernels = (cv2.getStructuringElement(cv2.MORPH_RECT, (2 * step + 1, 2 * step + 1)), _diamond(step))
    vis = seed
    acc = np.zeros(comp.shape, np.uint8)  # saturates at 255: max_iter stays below
    last = cv2.countNonZero(vis)
    n = 0
    while n < max_iter:
        for _ in range(8):
            vis = cv2.bitwise_and(cv2.dilate(vis, kernels[n & 1]), comp)
            acc = cv2.add(acc, vis)
            n += 1
        count = cv2.countNonZero(vis)
        if count == last:
            break
        last = count
    dist = n - acc.astype(np.int32)
    dist[vis == 0] = -1
    return dist


def _component_near(crop: np.ndarray, seed_xy: tuple[float, float], radius: float, seed_band: float | None = None):
    """The pixels connected to a disk around the shoulder: (bbox origin, comp, seed) or None.

    Flood fills from each not-yet-reached body pixel of the disk (usually one fill), which is
    ~20× cheaper than labelling every component of the side. The wavefront seeds are the arm's
    pixels in the disk, or with ``seed_band`` only those within that distance of the arm's nearest
    pixel to the shoulder (a wide search disk then does not swallow the upper arm).
    """
    h, w = crop.shape
    sx, sy = seed_xy
    r = int(math.ceil(radius))
    x0, x1 = max(0, int(sx) - r), min(w, int(sx) + r + 1)
    y0, y1 = max(0, int(sy) - r), min(h, int(sy) + r + 1)
    if x0 >= x1 or y0 >= y1:
        return None
    yy, xx = np.mgrid[y0:y1, x0:x1]
    disk = ((xx - sx) ** 2 + (yy - sy) ** 2 <= radius * radius) & (crop[y0:y1, x0:x1] > 0)
    if not disk.any():
        return None
    filled = np.zeros((h + 2, w + 2), np.uint8)
    rect = None
    flags = 8 | cv2.FLOODFILL_MASK_ONLY | (1 << 8)
    todo = disk
    while todo.any():
        py, px = np.unravel_index(int(np.argmax(todo)), todo.shape)
        _, _, _, (rx, ry, rw, rh) = cv2.floodFill(crop, filled, (int(x0 + px), int(y0 + py)), 1, 0, 0, flags)
        todo = disk & (filled[y0 + 1:y1 + 1, x0 + 1:x1 + 1] == 0)
        rect = (rx, ry, rx + rw, ry + rh) if rect is None else (min(rect[0], rx), min(rect[1], ry),
                                                               max(rect[2], rx + rw), max(rect[3], ry + rh))
    bx0, by0, bx1, by1 = rect
    comp = filled[by0 + 1:by1 + 1, bx0 + 1:bx1 + 1].copy()
    seed = np.zeros_like(comp)
    sy0, sy1 = max(y0, by0), min(y1, by1)
    sx0, sx1 = max(x0, bx0), min(x1, bx1)
    seed[sy0 - by0:sy1 - by0, sx0 - bx0:sx1 - bx0] = disk[sy0 - y0:sy1 - y0, sx0 - x0:sx1 - x0]
    seed &= comp
    if seed_band is not None:
        ys, xs = np.nonzero(seed)
        d = np.hypot(xs + bx0 - sx, ys + by0 - sy)
        far = d > d.min() + seed_band
        seed[ys[far], xs[far]] = 0
    return (bx0, by0), comp, seed


def _elbow_on_line(s: np.ndarray, h: np.ndarray, cfg: ArmPoseConfig) -> np.ndarray:
    r = cfg.body
    return s + (h - s) * (r.upper_arm / (r.upper_arm + r.forearm))


def _elbow_by_lengths(s: np.ndarray, h: np.ndarray, near: np.ndarray, f: float, cfg: ArmPoseConfig) -> np.ndarray:
    """The elbow that average link lengths put between shoulder and hand, on the side of ``near``.

    Two-link inverse kinematics; when the hand is out of reach of those lengths, ``near`` itself.
    """
    lu, lf = cfg.body.upper_arm * f, cfg.body.forearm * f
    sh = h - s
    d = float(np.hypot(*sh))
    if not abs(lu - lf) < d < lu + lf:
        return near
    a = (lu * lu - lf * lf + d * d) / (2.0 * d)  # along the shoulder–hand line
    b = math.sqrt(max(lu * lu - a * a, 0.0))  # across it
    u = sh / d
    n = np.array([-u[1], u[0]])
    side = 1.0 if float((near - s) @ n) >= 0 else -1.0
    return s + a * u + side * b * n


def _elbow_one_link(s: np.ndarray, h: np.ndarray, elbow: np.ndarray, link, f: float, cfg: ArmPoseConfig,
                    arm) -> np.ndarray:
    """The elbow when only one link (or none) is long enough to fit an axis.

    Average link lengths (two-link inverse kinematics) place it where the arm's pixels say little
    (a motion frame's faint, slow root). Where they contradict the silhouette — the lengths scale
    with the face estimate, so a face box a few per cent wide or a shoulder estimate a few pixels
    off swings a near-straight arm's elbow by tens of degrees — the arm's own corner is trusted
    instead: step 4's elbow on the centre line, moved onto the fitted link's axis.
    """
    ik = _elbow_by_lengths(s, h, elbow, f, cfg)
    if arm is None or _on_arm(ik, *arm):
        return ik
    return _project(elbow, link) if link is not None else elbow


def _pick_elbow(s: np.ndarray, h: np.ndarray, pts: np.ndarray, f: float, cfg: ArmPoseConfig) -> tuple[np.ndarray, bool]:
    """Step 4: the point farthest from the shoulder–hand line within forearm length of the hand."""
    sh = h - s
    length = float(np.hypot(*sh))
    if length < 1e-6 or len(pts) == 0:
        return _elbow_on_line(s, h, cfg), True
    rel = pts - s
    perp = np.abs(rel[:, 0] * sh[1] - rel[:, 1] * sh[0]) / length
    from_hand = np.hypot(pts[:, 0] - h[0], pts[:, 1] - h[1])
    from_shoulder = np.hypot(rel[:, 0], rel[:, 1])
    ok = (from_hand <= 1.25 * cfg.body.forearm * f) & (from_hand >= 0.4 * cfg.body.forearm * f) & \
         (from_shoulder >= 0.5 * cfg.body.upper_arm * f)
    if not ok.any():
        return _elbow_on_line(s, h, cfg), True
    i = int(np.argmax(np.where(ok, perp, -1.0)))
    if perp[i] < cfg.straight_ratio * length:
        return _elbow_on_line(s, h, cfg), True
    return pts[i].astype(float), False


def _extrema_hand(pts: np.ndarray, s: np.ndarray, side_sign: float, f: float, cfg: ArmPoseConfig) -> np.ndarray:
    """The seed's extrema heuristics (seed-coach §6.2 rules 1–4)."""
    d_sf = cfg.body.upper_arm * f
    top = pts[np.argmin(pts[:, 1])]
    outer = pts[np.argmax(side_sign * pts[:, 0])]
    bottom = pts[np.argmax(pts[:, 1])]
    dist = lambda p: float(np.hypot(*(p - s)))  # noqa: E731
    if dist(top) > d_sf:
        return top.astype(float)
    if dist(outer) > d_sf:
        return outer.astype(float)
    return max((top, outer, bottom), key=dist).astype(float)


def fit_arm(region: np.ndarray, body: BodyFrame, side: str, cfg: ArmPoseConfig, faint_root: float | None = None) -> ArmFit | None:
    """Find one arm's hand and elbow in the arm region; None when no arm leaves the shoulder.

    ``faint_root`` (F): the arm's root may be missing from the mask (a motion frame, or the room
    path, where the shoulder looks as it does in the background), so the wavefront starts from a
    disk of this radius, from the arm's pixels nearest the shoulder.
    """
    crop, x_off = _side_crop(region, body, side)
    f = body.face_width
    sxy = body.shoulder(side)
    s = np.array(sxy, float)
    sign = 1.0 if side == "left" else -1.0
    faint = faint_root is not None or cfg.segmentation == "motion"
    band = 0.45 * f if faint else None
    radius = faint_root if faint_root is not None else cfg.seed_radius_f
    found = _component_near(crop, (sxy[0] - x_off, sxy[1]), radius * f, band)
    if found is None:
        return None
    (bx, by), comp, seed = found
    origin = np.array([bx + x_off, by], float)
    if cfg.hand_rule in ("extrema", "farthest"):
        ys, xs = np.nonzero(crop)
        pts = np.column_stack([xs + x_off, ys]).astype(float)
        if cfg.hand_rule == "extrema":
            hand = _extrema_hand(pts, s, sign, f, cfg)
        else:
            hand = pts[int(np.argmax((pts[:, 0] - s[0]) ** 2 + (pts[:, 1] - s[1]) ** 2))]
        elbow, straight = _pick_elbow(s, hand, pts, f, cfg)
        return ArmFit(tuple(s), tuple(elbow), tuple(hand), straight)
    step = cfg.geodesic_step_px
    r = cfg.body
    max_iter = min(240, int((r.upper_arm + r.forearm + r.hand_length) * 1.3 * f / step) + 16)
    dist = _geodesic(comp, seed, step, max_iter)
    ys, xs = np.nonzero(dist >= 0)
    d = dist[ys, xs]
    pts = np.column_stack([xs, ys]).astype(float) + origin
    dmax = int(d.max())
    tip = pts[d == dmax].mean(axis=0)
    reach = float(np.hypot(*(tip - s)))
    if reach < cfg.min_arm_reach * f:
        return None  # a stub (a shoulder cap or sleeve edge beside the torso box) is no arm held out
    down_deg = math.degrees(math.atan2(abs(tip[0] - s[0]), tip[1] - s[1]))
    if reach < cfg.min_free_arm_reach * r.upper_arm * f and down_deg < cfg.hanging_stub_deg \
            and not _touches_frame_edge(comp, origin, region.shape):
        # shorter than any arm held away from the body, pointing down, not cut by the frame's edge:
        # the flank of an arm hanging against the torso (a short sleeve held out is not: it points out)
        return None
    near_tip = (np.hypot(pts[:, 0] - tip[0], pts[:, 1] - tip[1]) <= r.hand_length * f) & \
               (d >= dmax - 1.5 * r.hand_length * f / step)
    hand = pts[near_tip].mean(axis=0) if near_tip.any() else tip  # never the mean of nothing
    if cfg.elbow_rule == "pixel":
        elbow, straight = _pick_elbow(s, hand, pts, f, cfg)
        return ArmFit(tuple(s), tuple(elbow), tuple(hand), straight)
    counts = np.bincount(d)
    keep = counts > 0
    centre = np.column_stack([np.bincount(d, weights=pts[:, 0])[keep] / counts[keep],
                              np.bincount(d, weights=pts[:, 1])[keep] / counts[keep]])
    along = np.nonzero(keep)[0] * float(step)  # px along the arm from the shoulder disk
    arm = (comp, origin)
    fit = _fit_axes(s, hand, centre, along, f, cfg, arm=arm)
    if not fit.straight and arm_angles(fit.shoulder, fit.elbow, fit.hand, side).elbow_deg < cfg.min_elbow_deg:
        # an elbow does not bend backwards: such a "bend" is a silhouette artefact (an arm hanging
        # against a broad torso), so the arm is taken as straight along its centre line
        return _fit_axes(s, hand, centre, along, f, cfg, arm=arm, force_straight=True)
    return fit


def _touches_frame_edge(comp: np.ndarray, origin: np.ndarray, shape) -> bool:
    """Whether the arm's pixels (``comp`` at image ``origin``) reach the bottom or a side of the frame."""
    h, w = shape
    ys, xs = np.nonzero(comp)
    if len(ys) == 0:
        return False
    x0, y0 = origin
    return bool(y0 + ys.max() >= h - 2 or x0 + xs.min() <= 1 or x0 + xs.max() >= w - 2)


def _on_arm(p: np.ndarray, comp: np.ndarray, origin: np.ndarray) -> bool:
    """Whether point ``p`` (image px) lies on the arm's pixels (``comp``, a crop at ``origin``).

    An elbow joint is inside the arm: an elbow placed off the silhouette was not placed by the arm.
    """
    x, y = int(round(p[0] - origin[0])), int(round(p[1] - origin[1]))
    h, w = comp.shape
    return 0 <= x < w and 0 <= y < h and bool(comp[y, x])


def _axis(points: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """Least-squares line (centre, unit direction) through points, or None if too few."""
    if len(points) < 4:
        return None
    c = points.mean(axis=0)
    q = points - c
    w, v = np.linalg.eigh(q.T @ q)
    return c, v[:, 1]


def _project(p: np.ndarray, line: tuple[np.ndarray, np.ndarray]) -> np.ndarray:
    c, u = line
    return c + u * float((p - c) @ u)


def _fit_axes(s: np.ndarray, hand: np.ndarray, centre: np.ndarray, along: np.ndarray, f: float,
              cfg: ArmPoseConfig, arm=None, force_straight: bool = False) -> ArmFit:
    """Step 4 on the arm's centre line, refined by straight lines fitted to each link.

    Straight arm: the centre line (root and hand left out) lies on one line; this test does not
    depend on the face-based shoulder estimate. Bent arm: the seed's farthest-from-line point is
    found on the centre line, but the centre line cuts the elbow's corner, so the two links' axes
    (each fitted away from the corner) are intersected to place the joint itself. Either way the
    shoulder is moved onto the upper-arm axis, correcting the face-based estimate across the arm.
    """
    r = cfg.body
    from_s = np.hypot(centre[:, 0] - s[0], centre[:, 1] - s[1])
    from_h = np.hypot(centre[:, 0] - hand[0], centre[:, 1] - hand[1])
    beyond_root = from_s >= 0.67 * f
    # the level sets past the hand centre are the fingertip's shrinking caps, off the forearm's axis
    at_hand = float(along[int(np.argmin(from_h))])
    before_hand = (from_h >= 0.35 * r.hand_length * f) & (along < at_hand)
    body_pts = centre[beyond_root & before_hand]
    line = _axis(body_pts)
    if line is not None:
        c, u = line
        q = body_pts - c
        offset = np.abs(q[:, 0] * u[1] - q[:, 1] * u[0])
        t = q @ u
        if force_straight or offset.max() < cfg.straight_ratio * max(float(t.max() - t.min()), 1.0):
            s2, h2 = _project(s, line), _project(hand, line)
            return ArmFit(tuple(s2), tuple(_elbow_on_line(s2, h2, cfg)), tuple(h2), True)
    elbow, straight = _pick_elbow(s, hand, centre, f, cfg)
    if straight:
        if line is None:
            return ArmFit(tuple(s), tuple(elbow), tuple(hand), True)
        s2, h2 = _project(s, line), _project(hand, line)
        return ArmFit(tuple(s2), tuple(_elbow_on_line(s2, h2, cfg)), tuple(h2), True)
    at = float(along[int(np.argmin(np.hypot(centre[:, 0] - elbow[0], centre[:, 1] - elbow[1])))])
    margin = 0.37 * f  # the corner region where the two links' pixels mix
    upper = _axis(centre[beyond_root & (along <= at - margin)])
    fore = _axis(centre[before_hand & (along >= at + margin)])
    if upper is None or fore is None:  # too little of a link to fit (e.g. a motion frame's slow root)
        return ArmFit(tuple(s), tuple(_elbow_one_link(s, hand, elbow, upper or fore, f, cfg, arm)), tuple(hand), False)
    (c1, u1), (c2, u2) = upper, fore
    cross = u1[0] * u2[1] - u1[1] * u2[0]
    if abs(cross) < 0.1:  # links nearly parallel: keep the step-4 elbow
        return ArmFit(tuple(s), tuple(elbow), tuple(hand), False)
    t = ((c2[0] - c1[0]) * u2[1] - (c2[1] - c1[1]) * u2[0]) / cross
    joint = c1 + t * u1
    sh = hand - s
    along_sh = float((joint - s) @ sh) / max(float(sh @ sh), 1e-6)
    reach = float(np.hypot(*(joint - s))) / (r.upper_arm * f)
    if float(np.hypot(*(joint - elbow))) > 0.75 * f or not (0.05 <= along_sh <= 0.8 and 0.5 <= reach <= 1.4):
        return ArmFit(tuple(s), tuple(elbow), tuple(hand), False)  # implausible joint: keep step 4's
    return ArmFit(tuple(_project(s, upper)), tuple(joint), tuple(_project(hand, fore)), False)
