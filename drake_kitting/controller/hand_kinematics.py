"""The three fingers' kinematics for the control tick: all fingers at once, closed form.

The same kinematics as ``station/hand_geometry.py`` (whose frames this module uses; the tests
check the two agree), written for the 1 ms tick: one call computes every finger's axes, fingertip,
cup lip points and fingertip Jacobian J(q_i) of eq. (1) from the six finger angles, with a
handful of NumPy operations instead of dozens of small matrix products.

With φ_i = azimuth_i + π + s_i·spread_i (the direction from finger i's hinge towards the palm
axis, in the palm plane) and f_i the flex angle, finger i's frame F_i has, in the palm frame P::

    x_F = [cos φ cos f, sin φ cos f, −sin f]    (the inner face's normal: the cups' outward axis)
    y_F = [−sin φ, cos φ, 0]                    (the flex axis)
    z_F = [cos φ sin f, sin φ sin f, cos f]     (along the finger, hinge → tip)

so the fingertip is ``hinge + L z_F`` and J(q_i) = [s_i L sin f (−sin φ, cos φ, 0), L x_F].
"""

import numpy as np

from drake_kitting.station import hand_geometry as hg

_N = hg.NUM_FINGERS


class FingerKinematics:
    """Per-tick finger kinematics. Call :meth:`update` with the six finger angles, then read the
    arrays (rows = fingers, columns = palm-frame x, y, z). Arrays are reused between calls."""

    def __init__(self):
        self._phi0 = np.array([a + np.pi for a in hg.FINGER_AZIMUTH])
        self._sign = np.array(hg.SPREAD_AXIS_SIGN, dtype=float)
        self.hinge = np.array([hg.hinge_position(i) for i in range(_N)])
        self._L = float(hg.FINGER_LENGTH)
        # Cup lip centres, per cup j: p = hinge + a_j x_F + b_j z_F.
        self._cup_a = np.array([hg.FINGER_THICKNESS / 2 + h for h in hg.CUP_HEIGHT])
        self._cup_b = np.array(hg.CUP_Z, dtype=float)
        self.x_f = np.zeros((_N, 3))
        self.z_f = np.zeros((_N, 3))
        #: Unit horizontal vector of each finger's plane of motion, towards the palm axis.
        self.h = np.zeros((_N, 3))
        self.tip = np.zeros((_N, 3))
        self._sf = np.zeros(_N)
        self._cf = np.zeros(_N)

    def update(self, q: np.ndarray) -> None:
        """Compute every finger's axes and fingertip for the angles ``q`` (6: spread, flex …)."""
        phi = self._phi0 + self._sign * q[0::2]
        c, s = np.cos(phi), np.sin(phi)
        cf, sf = np.cos(q[1::2]), np.sin(q[1::2])
        self._sf, self._cf = sf, cf
        h = self.h
        h[:, 0] = c
        h[:, 1] = s
        x_f, z_f = self.x_f, self.z_f
        x_f[:, 0] = c * cf
        x_f[:, 1] = s * cf
        x_f[:, 2] = -sf
        z_f[:, 0] = c * sf
        z_f[:, 1] = s * sf
        z_f[:, 2] = cf
        np.multiply(z_f, self._L, out=self.tip)
        self.tip += self.hinge

    def fingertips(self, q: np.ndarray) -> np.ndarray:
        """Fingertip positions in P for angles ``q`` (a new array; does not touch the state)."""
        phi = self._phi0 + self._sign * q[0::2]
        sf = np.sin(q[1::2])
        z = np.column_stack([np.cos(phi) * sf, np.sin(phi) * sf, np.cos(q[1::2])])
        return self.hinge + self._L * z

    def cup_lip(self, i: int, j: int) -> np.ndarray:
        """Lip centre of cup j (0 large, 1 small) of finger i in P, at zero push-in."""
        return self.hinge[i] + self._cup_a[j] * self.x_f[i] + self._cup_b[j] * self.z_f[i]

    def fingertip_velocities(self, qdot: np.ndarray) -> np.ndarray:
        """J(q_i) q̇_i for every finger (rows), in P, at the angles of the last :meth:`update`."""
        L = self._L
        ds = (self._sign * L * self._sf) * qdot[0::2]
        df = L * qdot[1::2]
        out = self.x_f * df[:, None]
        out[:, 0] -= ds * self.h[:, 1]
        out[:, 1] += ds * self.h[:, 0]
        return out

    def jacobian(self, i: int) -> np.ndarray:
        """J(q_i) of finger i (3x2) at the angles of the last :meth:`update` (tests, tools)."""
        L = self._L
        spread_col = self._sign[i] * L * self._sf[i] * np.array([-self.h[i, 1], self.h[i, 0], 0.0])
        return np.column_stack([spread_col, L * self.x_f[i]])
