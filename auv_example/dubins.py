# dubins.py - shortest Dubins paths and multi-leg missions
"""Dubins paths: shortest curvature-bounded paths between poses.

A Dubins path joins two poses ``(x, y, heading)`` with circular arcs of a
given minimum radius and straight segments.  :func:`shortest_path` evaluates
all six words (LSL, RSR, LSR, RSL, RLR, LRL), keeps those whose propagated
end pose matches the goal, and returns the shortest; :func:`plan` joins a
list of waypoints leg by leg, with one radius per leg.

Headings are in radians, counter-clockwise from the x axis; a left turn has
curvature ``+1/radius``.

"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ['Segment', 'DubinsPath', 'DubinsPlan', 'shortest_path', 'candidates', 'plan', 'WORDS']

WORDS = ('LSL', 'RSR', 'LSR', 'RSL', 'RLR', 'LRL')
_TWO_PI = 2.0 * np.pi


@dataclass(frozen=True)
class Segment:
    """One arc or straight segment: start pose, signed curvature and length."""

    start: tuple[float, float, float]
    kappa: float
    length: float

    def pose(self, s: np.ndarray | float) -> np.ndarray:
        """Poses ``(x, y, theta)`` at arc lengths `s` from the segment start (rows)."""
        s = np.asarray(s, dtype=float)
        x0, y0, th0 = self.start
        th = th0 + self.kappa * s
        if self.kappa == 0.0:
            x, y = x0 + s * np.cos(th0), y0 + s * np.sin(th0)
        else:
            x = x0 + (np.sin(th) - np.sin(th0)) / self.kappa
            y = y0 - (np.cos(th) - np.cos(th0)) / self.kappa
        return np.stack([x, y, th], axis=-1)

    @property
    def end(self) -> tuple[float, float, float]:
        x, y, th = self.pose(self.length)
        return float(x), float(y), float(th)


class _SegmentPath:
    """Shared behaviour of paths made of segments."""

    segments: list[Segment]

    @property
    def length(self) -> float:
        """Total length."""
        return float(sum(seg.length for seg in self.segments))

    @property
    def end(self) -> tuple[float, float, float]:
        """End pose (heading wrapped to (-pi, pi])."""
        x, y, th = self.segments[-1].end if self.segments else self.start
        return x, y, float(_wrap(th))

    def sample(self, step: float) -> np.ndarray:
        """Rows ``[s, x, y, theta, kappa]`` every `step` of arc length.

        The junctions between segments and the exact end point are included;
        ``kappa`` is the curvature of the segment that starts at a row (the
        last segment's at the end).  ``theta`` is continuous (not wrapped).
        """
        step = _positive(step, "step")
        rows = []
        s0 = 0.0
        for seg in self.segments:
            local = np.arange(0.0, seg.length, step)
            pose = seg.pose(local)
            rows.append(np.column_stack([s0 + local, pose, np.full(local.size, seg.kappa)]))
            s0 += seg.length
        last = self.segments[-1] if self.segments else Segment(self.start, 0.0, 0.0)
        end = last.pose(last.length)
        rows.append(np.array([[s0, *end, last.kappa]]))
        return np.vstack(rows)


class DubinsPath(_SegmentPath):
    """A shortest Dubins path of one leg.

    Attributes
    ----------
    start, goal : (float, float, float)
        Poses.
    radius : float
        Minimum turning radius.
    word : str
        One of :data:`WORDS`.
    lengths : (float, float, float)
        Lengths of the three segments (arcs in metres, not radians).
    segments : list of Segment
        The non-empty segments.
    """

    def __init__(self, start, goal, radius: float, word: str, lengths) -> None:
        self.start = tuple(float(v) for v in start)
        self.goal = tuple(float(v) for v in goal)
        self.radius = float(radius)
        self.word = word
        self.lengths = tuple(float(v) for v in lengths)
        self.segments = []
        pose = self.start
        for letter, L in zip(word, self.lengths, strict=True):
            if L > 0:
                kappa = {'L': 1.0 / radius, 'R': -1.0 / radius, 'S': 0.0}[letter]
                self.segments.append(Segment(pose, kappa, L))
                pose = self.segments[-1].end

    def __repr__(self) -> str:
        return (f"DubinsPath({self.word}, length={self.length:.6g}, "
                f"segments={[round(v, 6) for v in self.lengths]})")


class DubinsPlan(_SegmentPath):
    """Dubins legs back to back (see :func:`plan`)."""

    def __init__(self, legs: list[DubinsPath]) -> None:
        self.legs = legs
        self.start = legs[0].start
        self.segments = [seg for leg in legs for seg in leg.segments]

    def __repr__(self) -> str:
        return (f"DubinsPlan({len(self.legs)} legs, words={[leg.word for leg in self.legs]}, "
                f"length={self.length:.6g})")


def shortest_path(start, goal, radius: float) -> DubinsPath:
    """Shortest Dubins path from `start` to `goal` with the given minimum radius.

    Parameters
    ----------
    start, goal : (x, y, heading)
        Poses, heading in radians.
    radius : float
        Minimum turning radius (> 0).

    Returns
    -------
    DubinsPath

    Raises
    ------
    ValueError
        For a non-positive or non-finite radius, or non-finite poses.

    Examples
    --------
    >>> p = shortest_path((0, 0, 0), (10, 0, 0), 1.0)
    >>> p.word, round(p.length, 9)
    ('LSL', 10.0)

    """
    start, goal = _pose(start, "start"), _pose(goal, "goal")
    radius = _positive(radius, "radius")
    best = None
    for word, lengths in candidates(start, goal, radius):
        path = DubinsPath(start, goal, radius, word, lengths)
        reaches = _matches(path.end, goal, radius, scale_from=start)
        if reaches and (best is None or path.length < best.length):
            best = path
    if best is None:      # cannot happen for valid input; kept as a clear failure
        raise RuntimeError(f"no Dubins word reaches {goal} from {start}")
    return best


def candidates(start, goal, radius: float) -> list[tuple[str, tuple[float, float, float]]]:
    """All words with a solution and their segment lengths (metres).

    The classical closed forms (Shkel & Lumelsky 2001) in normalised
    coordinates; a word without solution is left out.

    Parameters
    ----------
    start, goal : (x, y, heading)
        Poses.
    radius : float
        Turning radius.

    Returns
    -------
    list of (str, (float, float, float))
    """
    dx, dy = goal[0] - start[0], goal[1] - start[1]
    d = np.hypot(dx, dy) / radius
    phi = np.arctan2(dy, dx) if d > 0 else 0.0
    a, b = _mod(start[2] - phi), _mod(goal[2] - phi)
    sa, sb, ca, cb = np.sin(a), np.sin(b), np.cos(a), np.cos(b)
    cab = np.cos(a - b)
    h = 4 * np.sin((a - b) / 2) ** 2          # 2 - 2 cos(a - b), without cancellation
    out = []
    p2 = h + d * d + 2 * d * (sa - sb)
    if p2 >= -1e-12:
        tmp = np.arctan2(cb - ca, d + sa - sb)
        out.append(('LSL', (_mod(-a + tmp), np.sqrt(max(p2, 0.0)), _mod(b - tmp))))
    p2 = h + d * d + 2 * d * (sb - sa)
    if p2 >= -1e-12:
        tmp = np.arctan2(ca - cb, d - sa + sb)
        out.append(('RSR', (_mod(a - tmp), np.sqrt(max(p2, 0.0)), _mod(-b + tmp))))
    p2 = d * d - h + 2 * d * (sa + sb)
    if p2 >= -1e-12:
        p = np.sqrt(max(p2, 0.0))
        tmp = np.arctan2(-ca - cb, d + sa + sb) - np.arctan2(-2.0, p)
        out.append(('LSR', (_mod(-a + tmp), p, _mod(-b + tmp))))
    p2 = d * d - h - 2 * d * (sa + sb)
    if p2 >= -1e-12:
        p = np.sqrt(max(p2, 0.0))
        tmp = np.arctan2(ca + cb, d - sa - sb) - np.arctan2(2.0, p)
        out.append(('RSL', (_mod(a - tmp), p, _mod(b - tmp))))
    c = (6 - d * d + 2 * cab + 2 * d * (sa - sb)) / 8
    if abs(c) <= 1 + 1e-12:
        p = _mod(_TWO_PI - np.arccos(np.clip(c, -1, 1)))
        t = _mod(a - np.arctan2(ca - cb, d - sa + sb) + p / 2)
        out.append(('RLR', (t, p, _mod(a - b - t + p))))
    c = (6 - d * d + 2 * cab + 2 * d * (sb - sa)) / 8
    if abs(c) <= 1 + 1e-12:
        p = _mod(_TWO_PI - np.arccos(np.clip(c, -1, 1)))
        t = _mod(-a - np.arctan2(ca - cb, d + sa - sb) + p / 2)
        out.append(('LRL', (t, p, _mod(b - a - t + p))))
    return [(w, tuple(float(v) * radius for v in L)) for w, L in out]


def plan(waypoints, radii) -> DubinsPlan:
    """A multi-leg mission: the shortest Dubins path for each pair of waypoints.

    Parameters
    ----------
    waypoints : array_like, shape (N, 3)
        Poses ``(x, y, heading)``, heading in radians; N >= 2.
    radii : float or array_like, shape (N - 1,)
        Minimum turning radius of each leg (a scalar for all).

    Returns
    -------
    DubinsPlan

    Examples
    --------
    >>> import numpy as np
    >>> p = plan([(0, 0, 0), (100, 0, 0), (100, 100, np.pi)], [20, 30])
    >>> len(p.legs), [leg.word for leg in p.legs]
    (2, ['LSL', 'LSL'])

    """
    wp = np.asarray(waypoints, dtype=float)
    if wp.ndim != 2 or wp.shape[1] != 3 or wp.shape[0] < 2:
        raise ValueError(f"waypoints must be an array of shape (N, 3) with N >= 2 rows "
                         f"(x, y, heading), got shape {wp.shape}")
    radii = np.broadcast_to(np.asarray(radii, dtype=float), (wp.shape[0] - 1,)) \
        if np.ndim(radii) == 0 else np.asarray(radii, dtype=float)
    if radii.shape != (wp.shape[0] - 1,):
        raise ValueError(f"radii must have one value per leg ({wp.shape[0] - 1}), got "
                         f"{radii.shape[0]}")
    legs = [shortest_path(wp[i], wp[i + 1], radii[i]) for i in range(wp.shape[0] - 1)]
    return DubinsPlan(legs)


#
# Private helpers
#

def _mod(angle: float) -> float:
    """Angle in [0, 2 pi), with values within 1e-12 of 2 pi taken as 0."""
    a = float(np.mod(angle, _TWO_PI))
    return 0.0 if a > _TWO_PI - 1e-12 else a


def _wrap(angle: float) -> float:
    return float(np.arctan2(np.sin(angle), np.cos(angle)))


def _matches(end, goal, radius: float, scale_from=(0.0, 0.0), tol: float = 1e-10) -> bool:
    scale = max(radius, 1.0, abs(goal[0]), abs(goal[1]), abs(scale_from[0]),
                abs(scale_from[1]))
    return (np.hypot(end[0] - goal[0], end[1] - goal[1]) <= tol * scale
            and abs(_wrap(end[2] - goal[2])) <= tol)


def _positive(value, what: str) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{what} must be a number, got {value!r}") from None
    if not np.isfinite(v) or v <= 0:
        raise ValueError(f"{what} must be a finite positive number, got {value!r}")
    return v


def _pose(pose, what: str) -> tuple[float, float, float]:
    try:
        p = np.asarray(pose, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{what} must be a pose (x, y, heading), got {pose!r}") from None
    if p.shape != (3,) or not np.all(np.isfinite(p)):
        raise ValueError(f"{what} must be three finite numbers (x, y, heading), got {pose!r}")
    return float(p[0]), float(p[1]), float(p[2])
