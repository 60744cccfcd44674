"""The three fingers' kinematics for the control tick: closed form, in plain floats.

The same kinematics as ``robot/hand_geometry.py`` (whose frames this module uses; the tests
check the two agree), written for the 1 ms tick: a few ``math`` calls per finger instead of
dozens of small NumPy matrix products (each of which costs about a microsecond).

With φ_i = azimuth_i + π + s_i·spread_i (the direction from finger i's hinge towards the palm
axis, in the palm plane) and f_i the flex angle, finger i's frame F_i has, in the palm frame P::

    x_F = [cos φ cos f, sin φ cos f, −sin f]    (the inner face's normal: the cups' outward axis)
    y_F = [−sin φ, cos φ, 0]                    (the flex axis)
    z_F = [cos φ sin f, sin φ sin f, cos f]     (along the finger, hinge → tip)

so the fingertip is ``hinge + L z_F``, J(q_i) = [s_i L sin f (−sin φ, cos φ, 0), L x_F], and the
unit horizontal vector of finger i's plane of motion, towards the palm axis, is
h_i = (cos φ, sin φ, 0).
"""

import math

import numpy as np

from drake_kitting.robot import hand_geometry as hg

_N = hg.NUM_FINGERS


class FingerKinematics:
    """Per-tick finger kinematics. :meth:`update` takes the six finger angles (a list or array,
    per finger: spread, flex); the other methods use the angles of the last update."""

    def __init__(self):
        self._phi0 = [a + math.pi for a in hg.FINGER_AZIMUTH]
        self._sign = [float(s) for s in hg.SPREAD_AXIS_SIGN]
        self._hinge = [tuple(float(v) for v in hg.hinge_position(i)) for i in range(_N)]
        self.L = float(hg.FINGER_LENGTH)
        # Cup lip centres, per cup j: p = hinge + a_j x_F + b_j z_F.
        self._cup_a = [hg.FINGER_THICKNESS / 2 + h for h in hg.CUP_HEIGHT]
        self._cup_b = [float(z) for z in hg.CUP_Z]
        self.c = [1.0] * _N  # cos φ_i
        self.s = [0.0] * _N  # sin φ_i
        self.cf = [1.0] * _N  # cos f_i
        self.sf = [0.0] * _N  # sin f_i
        self.phi = [0.0] * _N

    def update(self, q) -> None:
        s0, f0, s1, f1, s2, f2 = q.tolist() if isinstance(q, np.ndarray) else q
        (p0, p1, p2), (g0, g1, g2) = self._phi0, self._sign
        cos, sin = math.cos, math.sin
        phi = [p0 + g0 * s0, p1 + g1 * s1, p2 + g2 * s2]
        self.phi = phi
        self.c = [cos(phi[0]), cos(phi[1]), cos(phi[2])]
        self.s = [sin(phi[0]), sin(phi[1]), sin(phi[2])]
        self.cf = [cos(f0), cos(f1), cos(f2)]
        self.sf = [sin(f0), sin(f1), sin(f2)]

    def x_f(self, i: int) -> tuple[float, float, float]:
        """Finger i's inner-face normal x_F in P."""
        return (self.c[i] * self.cf[i], self.s[i] * self.cf[i], -self.sf[i])

    def h(self, i: int) -> tuple[float, float, float]:
        """Unit horizontal vector of finger i's plane of motion, towards the palm axis."""
        return (self.c[i], self.s[i], 0.0)

    def tip(self, i: int) -> tuple[float, float, float]:
        """Fingertip of finger i in P."""
        hx, hy, hz = self._hinge[i]
        r = self.L * self.sf[i]
        return (hx + r * self.c[i], hy + r * self.s[i], hz + self.L * self.cf[i])

    def cup_lip(self, i: int, j: int) -> tuple[float, float, float]:
        """Lip centre of cup j (0 large, 1 small) of finger i in P, at zero push-in."""
        hx, hy, hz = self._hinge[i]
        a, b = self._cup_a[j], self._cup_b[j]
        c, s, cf, sf = self.c[i], self.s[i], self.cf[i], self.sf[i]
        r = a * cf + b * sf
        return (hx + r * c, hy + r * s, hz - a * sf + b * cf)

    def pinch_centre(self, weights) -> tuple[float, float, float]:
        """Weighted mean of the large-cup lips, the pinching pads (weights summing to 1)."""
        x = y = z = 0.0
        for i in range(_N):
            w = weights[i]
            if w:
                tx, ty, tz = self.cup_lip(i, 0)
                x += w * tx
                y += w * ty
                z += w * tz
        return (x, y, z)

    # The per-tick sums below are unrolled over the three fingers (same operations, same order
    # as a loop over i, without the loop's overhead).

    def pad_force_direction(self, push_per_finger) -> tuple[float, float, float]:
        """Σ_i p_i · (−x_F_i): the summed push-ins along the pads' inward normals, in P."""
        w0, w1, w2 = push_per_finger
        c0, c1, c2 = self.c
        s0, s1, s2 = self.s
        k0, k1, k2 = self.cf
        n0, n1, n2 = self.sf
        x = 0.0 - w0 * c0 * k0 - w1 * c1 * k1 - w2 * c2 * k2
        y = 0.0 - w0 * s0 * k0 - w1 * s1 * k1 - w2 * s2 * k2
        z = 0.0 + w0 * n0 + w1 * n1 + w2 * n2
        return (x, y, z)

    def pad_tangential_direction(self, tilt_x_per_finger, tilt_y_per_finger):
        """Σ_i (tilt_y_i z_F_i + tilt_x_i y_F_i) in P: the cups' tilts as tangential vectors.

        A force F at a distance ℓ beyond the lip (along z_C, e.g. a held part touching a guide)
        tilts the lip-centred cup by (tilt_x, tilt_y) = (ℓ/k)(−F·y_C, F·x_C); with x_C = z_F and
        y_C = −y_F, F ∝ tilt_y z_F + tilt_x y_F."""
        b0, b1, b2 = tilt_x_per_finger
        a0, a1, a2 = tilt_y_per_finger
        c0, c1, c2 = self.c
        s0, s1, s2 = self.s
        k0, k1, k2 = self.cf
        n0, n1, n2 = self.sf
        x = 0.0 + (a0 * c0 * n0 - b0 * s0) + (a1 * c1 * n1 - b1 * s1) + (a2 * c2 * n2 - b2 * s2)
        y = 0.0 + (a0 * s0 * n0 + b0 * c0) + (a1 * s1 * n1 + b1 * c1) + (a2 * s2 * n2 + b2 * c2)
        z = 0.0 + a0 * k0 + a1 * k1 + a2 * k2
        return (x, y, z)

    def h_dot_tip_error(self, q_target) -> list[float]:
        """h_i · (tip_i(q_target) − tip_i(q)) for each finger, with q the last update's angles.

        In closed form, L (sin f'_i cos(φ'_i − φ_i) − sin f_i) with φ', f' from q_target."""
        q = q_target.tolist() if isinstance(q_target, np.ndarray) else q_target
        s0, f0, s1, f1, s2, f2 = q
        (p0, p1, p2), (g0, g1, g2) = self._phi0, self._sign
        h0, h1, h2 = self.phi
        n0, n1, n2 = self.sf
        L, sin, cos = self.L, math.sin, math.cos
        return [
            L * (sin(f0) * cos((p0 + g0 * s0) - h0) - n0),
            L * (sin(f1) * cos((p1 + g1 * s1) - h1) - n1),
            L * (sin(f2) * cos((p2 + g2 * s2) - h2) - n2),
        ]

    def mean_fingertip_velocity(self, qdot) -> tuple[float, float, float]:
        """ave_i(J(q_i) q̇_i) of eq. (1)-(2), in P."""
        qd = qdot.tolist() if isinstance(qdot, np.ndarray) else qdot
        L = self.L
        v0, u0, v1, u1, v2, u2 = qd  # per finger: spread rate, flex rate
        g0, g1, g2 = self._sign
        c0, c1, c2 = self.c
        s0, s1, s2 = self.s
        k0, k1, k2 = self.cf
        n0, n1, n2 = self.sf
        ds0, ds1, ds2 = g0 * L * n0 * v0, g1 * L * n1 * v1, g2 * L * n2 * v2
        df0, df1, df2 = L * u0, L * u1, L * u2
        x = (
            0.0
            + (df0 * c0 * k0 - ds0 * s0)
            + (df1 * c1 * k1 - ds1 * s1)
            + (df2 * c2 * k2 - ds2 * s2)
        )
        y = (
            0.0
            + (df0 * s0 * k0 + ds0 * c0)
            + (df1 * s1 * k1 + ds1 * c1)
            + (df2 * s2 * k2 + ds2 * c2)
        )
        z = 0.0 - df0 * n0 - df1 * n1 - df2 * n2
        return (x / _N, y / _N, z / _N)

    def jacobian(self, i: int) -> np.ndarray:
        """J(q_i) of finger i (3x2) (tests, tools; not on the per-tick path)."""
        L, sg = self.L, self._sign[i]
        spread_col = [-sg * L * self.sf[i] * self.s[i], sg * L * self.sf[i] * self.c[i], 0.0]
        return np.column_stack([spread_col, [L * v for v in self.x_f(i)]])
