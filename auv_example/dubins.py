# dubins.py - shortest Dubins paths and multi-leg missions
"""Dubins paths: shortest curvature-bounded paths between poses.

A Dubins path joins two poses ``(x, y, heading)`` with circular arcs of a
given minimum radius and straight segments.  :func:`shortest_path` evaluates
all six words (LSL, RSR, LSR, RSL, RLR, LRL), keeps those whose propagated
end pose matches the goal, and returns the shortest; :func:`plan` joins a
list of waypoints leg by leg, with one radius per leg.

Headings are in radians, counter-clockwise from the x axis; a left turn has
curvature ``+1/radius``.

Continuous-curvature (CC) paths: Dubins' CSC words with clothoid transitions
(:func:`cc_shortest_path`, :func:`cc_plan`). A Dubins path's curvature jumps
between ``0`` and ``+-1/rho`` at every junction, so the reference of the AUV
jumps there (Remark 2). A CC path (Fraichard & Scheuer, "From Reeds and
Shepp's to continuous-curvature paths", IEEE T-RO 20(6), 2004) replaces every
circular turn by a *CC turn*: a clothoid whose curvature grows linearly from 0
to ``1/rho`` over a length ``L``, a circular arc, and a clothoid back to 0.
The curvature is then continuous (piecewise linear in the arc length) and
bounded by ``1/rho``; the paper names smooth paths as its future work.

The geometry, for a left turn from the pose ``(0, 0, 0)``: the first clothoid
ends at ``q_i = (x_i, y_i, theta_i)``, ``theta_i = L / (2 rho)``; the arc's
centre is ``Omega = (x_i - rho sin theta_i, y_i + rho cos theta_i)``.  Every
CC turn starting on the circle of radius ``R = |Omega|`` about ``Omega``, with
the heading at the angle ``mu = atan2(Omega_x, Omega_y)`` to its tangent,
ends on that circle with the heading at ``-mu`` to its tangent, whatever its
deflection ``delta``.  A CSC path is then two such circles joined by a line
tangent to the concentric circles of radius ``R cos mu``; the line meets the
CC circles ``R sin mu`` from the tangent points.  Deflections below
``delta_min = L / rho`` cannot hold the full clothoids: the turn is two
clothoids of a smaller sharpness meeting at a curvature below ``1/rho``
(Fraichard & Scheuer's elementary path), chosen so that it ends on the same
circle; a deflection of zero is a straight segment of length ``2 R sin mu``.

Only the four CSC words are built (LSL, RSR, LSR, RSL: the words the paper
uses); a leg where none exists is refused with the reason.  As ``L -> 0`` the
CC path tends to the Dubins path of the same word.

"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.special import fresnel

__all__ = ['Segment', 'DubinsPath', 'DubinsPlan', 'shortest_path', 'candidates', 'plan', 'WORDS',
           'Clothoid', 'CCPath', 'cc_shortest_path', 'cc_plan', 'CC_WORDS']

WORDS = ('LSL', 'RSR', 'LSR', 'RSL', 'RLR', 'LRL')

#: The words built for continuous-curvature paths.
CC_WORDS = ('LSL', 'RSR', 'LSR', 'RSL')

_TWO_PI = 2.0 * np.pi


@dataclass(frozen=True)
class Segment:
    """One arc or straight segment: start pose, signed curvature and length."""

    start: tuple[float, float, float]
    kappa: float
    length: float

    def curvature(self, s) -> np.ndarray:
        """Curvature at arc lengths `s` from the start (constant on an arc or a line)."""
        return np.full(np.shape(s), self.kappa)

    #: dkappa/ds (zero on an arc or a line; see :class:`Clothoid`).
    rate = 0.0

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
        ``kappa`` is the curvature at a row, of the segment that starts there
        at a junction (the last segment's at the end).  ``theta`` is continuous (not wrapped).
        """
        step = _positive(step, "step")
        rows = []
        s0 = 0.0
        for seg in self.segments:
            local = np.arange(0.0, seg.length, step)
            pose = seg.pose(local)
            rows.append(np.column_stack([s0 + local, pose, seg.curvature(local)]))
            s0 += seg.length
        last = self.segments[-1] if self.segments else Segment(self.start, 0.0, 0.0)
        end = last.pose(last.length)
        rows.append(np.array([[s0, *end, float(last.curvature(last.length))]]))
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
    wp, radii = _legs(waypoints, radii)
    legs = [shortest_path(wp[i], wp[i + 1], radii[i]) for i in range(wp.shape[0] - 1)]
    return DubinsPlan(legs)





@dataclass(frozen=True)
class Clothoid:
    """A clothoid: curvature ``kappa + rate s`` along ``0 <= s <= length`` from `start`.

    Examples
    --------
    >>> c = Clothoid((0.0, 0.0, 0.0), 0.0, 1e-3, 20.0)
    >>> round(c.end[2], 6), float(c.curvature(20.0))
    (0.2, 0.02)
    """

    start: tuple[float, float, float]
    kappa: float
    rate: float
    length: float

    def curvature(self, s) -> np.ndarray:
        """Curvature at arc lengths `s` from the start."""
        return self.kappa + self.rate * np.asarray(s, dtype=float)

    def pose(self, s) -> np.ndarray:
        """Poses ``(x, y, theta)`` at arc lengths `s` (rows), by Fresnel integrals."""
        s = np.asarray(s, dtype=float)
        x0, y0, th0 = self.start
        k, c = self.kappa, self.rate
        th = th0 + k * s + 0.5 * c * s * s
        if c == 0.0:
            return Segment(self.start, k, self.length).pose(s)
        # theta = a + c/2 (u + k/c)^2; t = (u + k/c) sqrt(|c|/pi) gives pi t^2/2
        a = th0 - k * k / (2 * c)
        scale = np.sqrt(np.pi / abs(c))
        sgn = np.sign(c)
        S0, C0 = fresnel(k / c / scale)
        S1, C1 = fresnel((s + k / c) / scale)
        dC, dS = C1 - C0, sgn * (S1 - S0)
        x = x0 + scale * (np.cos(a) * dC - np.sin(a) * dS)
        y = y0 + scale * (np.sin(a) * dC + np.cos(a) * dS)
        return np.stack([x, y, th], axis=-1)

    @property
    def end(self) -> tuple[float, float, float]:
        x, y, th = self.pose(self.length)
        return float(x), float(y), float(th)


class CCPath(_SegmentPath):
    """A continuous-curvature CSC path of one leg (see the module docstring).

    Attributes
    ----------
    start, goal : (float, float, float)
        Poses.
    radius : float
        Minimum turning radius (largest curvature ``1/radius``).
    transition : float
        Length ``L`` of a full clothoid (curvature 0 to ``1/radius``).
    word : str
        One of :data:`CC_WORDS`, or ``'S'`` for a goal straight ahead.
    segments : list of Segment or Clothoid
        The non-empty pieces, curvature continuous across every junction.
    """

    def __init__(self, start, goal, radius: float, transition: float, word: str,
                 segments: list) -> None:
        self.start = tuple(float(v) for v in start)
        self.goal = tuple(float(v) for v in goal)
        self.radius = float(radius)
        self.transition = float(transition)
        self.word = word
        self.segments = segments

    def __repr__(self) -> str:
        return (f"CCPath({self.word}, length={self.length:.6g}, radius={self.radius:g}, "
                f"transition={self.transition:g})")


def cc_shortest_path(start, goal, radius: float, transition: float) -> CCPath:
    """Shortest continuous-curvature CSC path from `start` to `goal`.

    Parameters
    ----------
    start, goal : (x, y, heading)
        Poses, heading in radians.
    radius : float
        Minimum turning radius (> 0).
    transition : float
        Length of a full clothoid from curvature 0 to ``1/radius`` (> 0).

    Returns
    -------
    CCPath

    Raises
    ------
    ValueError
        For bad input, or when no CSC word joins the poses (the turning
        circles overlap): the message says what to change.

    Examples
    --------
    >>> p = cc_shortest_path((0, 0, 0), (100, 50, 0), 20.0, 10.0)
    >>> p.word, round(p.length, 3) > round(100.0, 3)
    ('LSR', True)
    >>> k = np.concatenate([[s.curvature(0.0), s.curvature(s.length)] for s in p.segments])
    >>> bool(np.max(np.abs(np.diff(k)[1::2])) < 1e-12), bool(np.max(np.abs(k)) <= 1 / 20)
    (True, True)
    """
    start, goal = _pose(start, "start"), _pose(goal, "goal")
    radius = _positive(radius, "radius")
    transition = _positive(transition, "transition")
    if transition > 2 * np.pi * radius:
        raise ValueError(f"transition = {transition:g} m is longer than a whole turn of the "
                         f"radius {radius:g} m (2 pi radius); use transition <= "
                         f"{2 * np.pi * radius:.4g} m")
    dx, dy = goal[0] - start[0], goal[1] - start[1]
    ahead = np.cos(start[2]) * dx + np.sin(start[2]) * dy
    aside = -np.sin(start[2]) * dx + np.cos(start[2]) * dy
    if ahead > 0 and abs(aside) <= 1e-12 * ahead and abs(_wrap(goal[2] - start[2])) <= 1e-12:
        return CCPath(start, goal, radius, transition, 'S', [Segment(start, 0.0, ahead)])
    turn = _Turn(radius, transition)
    best = None
    for word in CC_WORDS:
        segments = turn.csc(start, goal, word)
        if segments is None:
            continue
        path = CCPath(start, goal, radius, transition, word, segments)
        if _matches(path.end, goal, radius, scale_from=start, tol=1e-8) and (
                best is None or path.length < best.length):
            best = path
    if best is None:
        raise ValueError(
            f"no continuous-curvature CSC path joins {start} to {goal} with radius "
            f"{radius:g} m and clothoids of {transition:g} m: the turning circles overlap; "
            "use waypoints farther apart, a smaller radius or shorter transitions "
            "(mission.clothoid)")
    return best


def cc_plan(waypoints, radii, transition_share: float = 0.5) -> DubinsPlan:
    """A multi-leg mission of continuous-curvature legs (see :func:`cc_shortest_path`).

    Parameters
    ----------
    waypoints : array_like, shape (N, 3)
        Poses ``(x, y, heading)``, heading in radians; N >= 2.
    radii : float or array_like, shape (N - 1,)
        Minimum turning radius of each leg.
    transition_share : float
        Length of each full clothoid as a share of its leg's radius (> 0):
        the curvature reaches ``1/rho`` over ``transition_share * rho``.

    Returns
    -------
    DubinsPlan
        Its legs are :class:`CCPath`; the curvature is continuous along the
        whole mission (every leg starts and ends straight).

    Examples
    --------
    >>> p = cc_plan([(0, 0, 0), (100, 0, 0), (100, 100, np.pi)], [20, 30])
    >>> [leg.word for leg in p.legs], p.length > 200
    (['S', 'LSL'], True)
    """
    share = _positive(transition_share, "clothoid (transition share of the radius)")
    wp, radii = _legs(waypoints, radii)
    legs = []
    for i in range(wp.shape[0] - 1):
        try:
            legs.append(cc_shortest_path(wp[i], wp[i + 1], radii[i], share * radii[i]))
        except ValueError as err:
            raise ValueError(f"leg {i + 1}: {err}") from None
    return DubinsPlan(legs)


#
# Private helpers
#

class _Turn:
    """The CC turns of one radius and transition length (geometry of the module docstring)."""

    def __init__(self, radius: float, transition: float) -> None:
        self.rho, self.L = radius, transition
        self.kmax = 1.0 / radius
        self.sigma = self.kmax / transition
        xi, yi, thi = Clothoid((0.0, 0.0, 0.0), 0.0, self.sigma, transition).end
        self.theta_i = thi
        self.centre = np.array([xi - radius * np.sin(thi), yi + radius * np.cos(thi)])
        self.R = float(np.hypot(*self.centre))
        self.mu = float(np.arctan2(self.centre[0], self.centre[1]))
        self.delta_min = 2.0 * thi

    def centre_at(self, pose, sign: float, entering: bool) -> np.ndarray:
        """Centre of the CC circle of a turn (`sign` +1 left) starting (`entering`) or
        ending at `pose`."""
        x, y, th = pose
        cx = self.centre[0] if entering else -self.centre[0]
        cy = sign * self.centre[1]
        return np.array([x + np.cos(th) * cx - np.sin(th) * cy,
                         y + np.sin(th) * cx + np.cos(th) * cy])

    def csc(self, start, goal, word: str) -> list | None:
        """The pieces of `word` from `start` to `goal`, or None if it has no solution."""
        s1 = 1.0 if word[0] == 'L' else -1.0
        s2 = 1.0 if word[2] == 'L' else -1.0
        c1 = self.centre_at(start, s1, True)
        c2 = self.centre_at(goal, s2, False)
        r = self.R * np.cos(self.mu)
        line = _tangent(c1, c2, r, s1, s2)
        if line is None:
            return None
        t1, t2, phi = line
        u = np.array([np.cos(phi), np.sin(phi)])
        shift = self.R * np.sin(self.mu)
        straight = float(np.dot(t2 - t1, u)) - 2.0 * shift
        if straight < -1e-9 * max(self.rho, 1.0):
            return None
        d1 = _mod(s1 * (phi - start[2]))
        d2 = _mod(s2 * (goal[2] - phi))
        pieces = self.turn(start, s1, d1)
        pose = pieces[-1].end if pieces else start
        if straight > 0:
            pieces.append(Segment(pose, 0.0, straight))
            pose = pieces[-1].end
        return pieces + self.turn(pose, s2, d2)

    def turn(self, pose, sign: float, delta: float) -> list:
        """The pieces of a CC turn of deflection `delta` (radians, >= 0) from `pose`."""
        if delta >= self.delta_min:
            up = Clothoid(pose, 0.0, sign * self.sigma, self.L)
            arc = Segment(up.end, sign * self.kmax, (delta - self.delta_min) * self.rho)
            pieces = [up] + ([arc] if arc.length > 0 else [])
            down = Clothoid(pieces[-1].end, sign * self.kmax, -sign * self.sigma, self.L)
            return pieces + [down]
        # chord of the CC turn (central angle delta + 2 mu on the CC circle) ...
        chord = 2.0 * self.R * np.sin(0.5 * delta + self.mu)
        if delta <= 1e-12:
            return [Segment(pose, 0.0, chord)]
        # ... equal to the chord of two clothoids of sharpness s, each turning delta / 2:
        # chord(s) = 2 sqrt(pi/s) [C(z) cos(delta/2) + S(z) sin(delta/2)], z = sqrt(delta/pi)
        S, C = fresnel(np.sqrt(delta / np.pi))
        unit = 2.0 * np.sqrt(np.pi) * (C * np.cos(0.5 * delta) + S * np.sin(0.5 * delta))
        sharp = (unit / chord) ** 2
        half = np.sqrt(delta / sharp)
        up = Clothoid(pose, 0.0, sign * sharp, half)
        return [up, Clothoid(up.end, sign * sharp * half, -sign * sharp, half)]


def _tangent(c1, c2, r: float, s1: float, s2: float):
    """Tangency points and heading of the line leaving circle 1 (turn sign `s1`) for
    circle 2 (`s2`), both of radius `r`; None if it does not exist."""
    d = c2 - c1
    D = float(np.hypot(*d))
    base = float(np.arctan2(d[1], d[0]))
    if s1 == s2:              # outer tangent: heading parallel to the centre line
        if D <= 0:
            return None
        phi = base
        n = s1 * np.array([np.sin(phi), -np.cos(phi)])   # from centre to tangent point
        return c1 + r * n, c2 + r * n, phi
    if D < 2 * r:             # inner tangent needs separate circles
        return None
    phi = base + s1 * np.arcsin(2 * r / D)
    n1 = s1 * np.array([np.sin(phi), -np.cos(phi)])
    return c1 + r * n1, c2 - r * n1, phi



def _legs(waypoints, radii) -> tuple[np.ndarray, np.ndarray]:
    """Waypoints as an (N, 3) array and one radius per leg, or a ValueError naming the shape."""
    wp = np.asarray(waypoints, dtype=float)
    if wp.ndim != 2 or wp.shape[1] != 3 or wp.shape[0] < 2:
        raise ValueError(f"waypoints must be an array of shape (N, 3) with N >= 2 rows "
                         f"(x, y, heading), got shape {wp.shape}")
    radii = np.broadcast_to(np.asarray(radii, dtype=float), (wp.shape[0] - 1,)) \
        if np.ndim(radii) == 0 else np.asarray(radii, dtype=float)
    if radii.shape != (wp.shape[0] - 1,):
        raise ValueError(f"radii must have one value per leg ({wp.shape[0] - 1}), got "
                         f"{radii.shape[0]}")
    return wp, radii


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
