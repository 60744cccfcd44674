"""ハンド指令値生成 — the hand command generator of Figure 2: eq. (4) of Abe et al. (§2.3.2).

    q_cmd_ij = q_d_ij − k_fΔ_ij ∫ Δf_fng_i dt + k_ff_ij ∫ (f_fng_i − f_fng_ref_i) dt        (4)

The first integral stops one finger out-pushing the others; the second holds the grip force.
For single-finger suction the phase sets k_fd = k_ff = 0 and q_cmd = q_d.

Choices where the paper is silent (documented, tested):

* **Integrals reset on phase entry** (a change of the parameters' ``key``): ∫ from the phase's
  first tick. To hold a grip across phases without a jump, a phase leaves q_d out: its q_d
  is then the command in force at entry (which contains the previous phase's corrections).
* **Force set-point** ``f_fng_ref`` (per finger): the paper's f_fng is kept "slightly above zero"
  with no set-point in eq. (4); here the integrand is f_fng_i − f_fng_ref_i (f_fng_ref = 0 gives
  the paper's form). Sign: with our flex convention (positive flex closes the finger,
  ``hand_geometry``), a k_ff that *yields* to force (stable) is negative on a flex joint: the
  finger closes while f_fng < f_fng_ref and opens while f_fng > f_fng_ref.
* **The grip by sides** (phase field ``grip_sides``, our addition): with the fingers grouped
  by the side of the part they press on, each finger's force error e_i = f_fng_i − f_fng_ref_i
  is replaced by S + (e_i − ē_side): S the mean over all gripping fingers (the squeeze),
  ē_side the mean over its side (the share within a side). Per finger, eq. (4) has an
  equilibrium only if the set-points balance on the part (3-finger pinch: F1 + F2 = F3); with
  pad readings 30 % off scale they do not, and the fingers drift together towards the
  weaker-reading side, carrying the part, until a joint limit (measured on the PCB: closes
  that took 1-2 s, boards dropped or tipped in the lift). Without the balance between sides,
  the part settles where the true forces balance; Σ f_fng = Σ f_fng_ref still holds.
* **Discretisation**: forward Euler at the control period; the input sampled at a tick is added
  at that tick, so N ticks into a phase ∫u dt = N·dt·u for a constant u.
* **Anti-windup**: a finger whose eq.-(4) target would leave the joint limits keeps its
  integrals unchanged that tick (conditional integration); the target is clamped to the limits.
  The ramp aims at q_d clamped into the limits (a q_d just past a limit would otherwise hold the
  target outside them and freeze the integrals for the whole phase: measured, the 2-finger
  pinch's close drove its pads to their 8 mm stop, 180 N, and the lift's pull-back dropped the
  part).
* **q_d as a ramp**: at phase entry the q_d term starts from the command in force and moves
  towards the phase's q_d at no more than ``qdot_max`` per joint (a step in q_d would otherwise
  make eq. (1)'s q̇_cmd unbounded, and the fingers slam). The integral terms act on top of the
  ramp without a rate limit, so a grip force that rises at contact pulls the command back at
  once (a closing ramp is balanced when k_ff (f_fng − f_fng_ref) equals its rate).
  ``qdot_cmd`` = (q_cmd[k] − q_cmd[k−1]) / dt.
"""

import numpy as np
from pydrake.common.value import Value
from pydrake.systems.framework import LeafSystem

from drake_kitting.robot import hand_geometry as hg

_NJ = hg.NUM_FINGERS * hg.FINGER_JOINTS_PER_FINGER


def _clamp(v, lo, hi) -> list:
    """``[min(max(v_j, lo_j), hi_j)]`` for six joints, unrolled (the builtins' choices, NaN
    included, at a tenth of their cost)."""
    v0, v1, v2, v3, v4, v5 = v
    l0, l1, l2, l3, l4, l5 = lo
    h0, h1, h2, h3, h4, h5 = hi
    m0 = l0 if l0 > v0 else v0
    m1 = l1 if l1 > v1 else v1
    m2 = l2 if l2 > v2 else v2
    m3 = l3 if l3 > v3 else v3
    m4 = l4 if l4 > v4 else v4
    m5 = l5 if l5 > v5 else v5
    return [
        h0 if h0 < m0 else m0, h1 if h1 < m1 else m1, h2 if h2 < m2 else m2,
        h3 if h3 < m3 else m3, h4 if h4 < m4 else m4, h5 if h5 < m5 else m5,
    ]  # fmt: skip


def by_sides(sides, err) -> list:
    """The fingers' force errors ``err`` with the balance between ``sides`` taken out:
    S + (e_i − ē_side) for a finger in a side, S the mean over all of them; a finger in no side
    keeps its own."""
    fingers = [i for side in sides for i in side]
    squeeze = sum(err[i] for i in fingers) / len(fingers)
    out = list(err)
    for side in sides:
        share = sum(err[i] for i in side) / len(side)
        for i in side:
            out[i] = squeeze + err[i] - share
    return out


class HandCommandGenerator(LeafSystem):
    """Δf_fng, f_fng → q_cmd (eq. 4) and its rate q̇_cmd; the integrals are discrete state.

    Input ports:
        phase_parameters (abstract), abstract_data (abstract ``AbstractData`` from the
        abstraction: Δf_fng and f_fng are read from it, and q_act once, at initialisation, to
        start the command where the fingers are). The phase parameters are read from the bus
        (``AbstractData.params``, the same extractor output; the phase_parameters port only
        when the bus carries none, one built by hand).
    Output ports (from state):
        q_cmd (6, rad): finger joint targets, per finger (spread, flex).
        qdot_cmd (6, rad/s): the rate of q_cmd, for eq. (1)'s last term.
    """

    def __init__(
        self,
        control_period: float = 0.001,
        lower=None,
        upper=None,
        initial_q=None,
    ):
        super().__init__()
        self._dt = float(control_period)
        self._rate = 1.0 / self._dt
        self._lower = np.asarray(
            lower if lower is not None else [hg.SPREAD_LIMITS[0], hg.FLEX_LIMITS[0]] * 3, float
        )
        self._upper = np.asarray(
            upper if upper is not None else [hg.SPREAD_LIMITS[1], hg.FLEX_LIMITS[1]] * 3, float
        )
        self._lower_list = self._lower.tolist()
        self._upper_list = self._upper.tolist()
        q0 = np.zeros(_NJ) if initial_q is None else np.asarray(initial_q, dtype=float)
        self._params = self.DeclareAbstractInputPort("phase_parameters", Value[object](None))
        self._data = self.DeclareAbstractInputPort("abstract_data", Value[object](None))
        self._s_q = self.DeclareDiscreteState(q0)
        self._s_qdot = self.DeclareDiscreteState(np.zeros(_NJ))
        # Internal: [key, ∫Δf_fng (3), ∫(f_fng − f_ref) (3), q_d's ramp (6)].
        self._s_int = self.DeclareDiscreteState(np.concatenate([[0.0], np.zeros(6), q0]))
        self.DeclareStateOutputPort("q_cmd", self._s_q)
        self.DeclareStateOutputPort("qdot_cmd", self._s_qdot)
        # The group indices as ints for the tick (pybind converts them faster than the index type).
        self._s_q, self._s_qdot, self._s_int = int(self._s_q), int(self._s_qdot), int(self._s_int)
        self._eval_params, self._eval_data = self._params.EvalAbstract, self._data.EvalAbstract
        self.DeclareInitializationDiscreteUpdateEvent(self._initialize)
        self.DeclarePeriodicDiscreteUpdateEvent(self._dt, 0.0, self._update)

    def _initialize(self, context, discrete_state) -> None:
        q = np.clip(self._data.EvalAbstract(context).get_value().q_act, self._lower, self._upper)
        discrete_state.set_value(self._s_q, q)
        discrete_state.set_value(self._s_qdot, np.zeros(_NJ))
        discrete_state.set_value(self._s_int, np.concatenate([[0.0], np.zeros(6), q]))

    def _update(self, context, discrete_state) -> None:
        # The update's output starts as a copy of the state: read it, write it in place.
        d = self._eval_data(context).get_value()
        p = d.phase_parameters(self._eval_params, context)
        get = discrete_state.get_mutable_value
        x_arr = get(self._s_int)
        q_arr = get(self._s_q)
        x = x_arr.tolist()
        q_prev = q_arr.tolist()
        if x[0] != p.key:  # phase entry: integrals from zero, q_d's ramp from the command
            x = [float(p.key), 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, *q_prev]
        base = x[7:13]
        # q_d aimed at within the joint limits: a q_d past a limit (the 2-finger pinch's spread
        # -0.5236 against its limit -π/6 = -0.52359878) would hold its target outside them and
        # freeze the integrals by the anti-windup below, so that the close crushed the part.
        goal = base if p.q_d_current else _clamp(p.q_d_list, self._lower_list, self._upper_list)
        integrals = p.use_hand_integrals
        if not integrals and base == q_prev and base == goal:
            # On q_d, nothing to integrate (the common case): q_cmd stays as it is.
            get(self._s_qdot)[:] = 0.0
            return
        if goal is not base and goal != base:  # the ramp of q_d: at most qdot_max per joint
            step = p.qdot_max * self._dt
            for j in range(_NJ):
                dq = goal[j] - base[j]
                if dq > step:
                    dq = step
                elif dq < -step:
                    dq = -step
                base[j] += dq
            x[7:13] = base
        if integrals:
            target = self.integrate(p, x, d.delta_f_fng.tolist(), d.f_fng.tolist())
        else:
            target = base
        # Clamp into the joint limits (max then min: lo < hi); the rate from the last command.
        q_new = _clamp(target, self._lower_list, self._upper_list)
        x_arr[:] = x
        q_arr[:] = q_new
        rate = self._rate
        a0, a1, a2, a3, a4, a5 = q_new
        b0, b1, b2, b3, b4, b5 = q_prev
        get(self._s_qdot)[:] = [
            (a0 - b0) * rate, (a1 - b1) * rate, (a2 - b2) * rate,
            (a3 - b3) * rate, (a4 - b4) * rate, (a5 - b5) * rate,
        ]  # fmt: skip

    def integrate(self, p, x: list, delta_f_fng, f_fng) -> list:
        """One forward-Euler step of eq. (4)'s integrals → the unlimited eq.-(4) target.

        ``x`` = [key, ∫Δf_fng (3), ∫(f_fng − f_ref) (3), q_d's ramp (6)], updated in place.
        A finger whose target would leave the joint limits keeps its integrals (anti-windup).
        Unrolled over the three fingers (finger i: joints a = 2i (spread), b = 2i + 1 (flex)).
        """
        dt = self._dt
        _, i_d0, i_d1, i_d2, i_f0, i_f1, i_f2, q0, q1, q2, q3, q4, q5 = x
        e0, e1, e2 = delta_f_fng
        f0, f1, f2 = f_fng
        r0, r1, r2 = p.f_fng_ref_list
        if p.grip_sides:
            u0, u1, u2 = by_sides(p.grip_sides, (f0 - r0, f1 - r1, f2 - r2))
            f0, f1, f2 = u0 + r0, u1 + r1, u2 + r2
        d0, d1, d2, d3, d4, d5 = p.k_fd_list
        k0, k1, k2, k3, k4, k5 = p.k_ff_list
        l0, l1, l2, l3, l4, l5 = self._lower_list
        h0, h1, h2, h3, h4, h5 = self._upper_list
        # Finger 0.
        n_d, n_f = i_d0 + dt * e0, i_f0 + dt * (f0 - r0)
        ta, tb = q0 - d0 * n_d + k0 * n_f, q1 - d1 * n_d + k1 * n_f
        if l0 <= ta <= h0 and l1 <= tb <= h1:
            i_d0, i_f0 = n_d, n_f
        else:  # conditional integration: this finger's integrals stay
            ta, tb = q0 - d0 * i_d0 + k0 * i_f0, q1 - d1 * i_d0 + k1 * i_f0
        # Finger 1.
        n_d, n_f = i_d1 + dt * e1, i_f1 + dt * (f1 - r1)
        tc, td = q2 - d2 * n_d + k2 * n_f, q3 - d3 * n_d + k3 * n_f
        if l2 <= tc <= h2 and l3 <= td <= h3:
            i_d1, i_f1 = n_d, n_f
        else:
            tc, td = q2 - d2 * i_d1 + k2 * i_f1, q3 - d3 * i_d1 + k3 * i_f1
        # Finger 2.
        n_d, n_f = i_d2 + dt * e2, i_f2 + dt * (f2 - r2)
        te, tf = q4 - d4 * n_d + k4 * n_f, q5 - d5 * n_d + k5 * n_f
        if l4 <= te <= h4 and l5 <= tf <= h5:
            i_d2, i_f2 = n_d, n_f
        else:
            te, tf = q4 - d4 * i_d2 + k4 * i_f2, q5 - d5 * i_d2 + k5 * i_f2
        x[1:7] = i_d0, i_d1, i_d2, i_f0, i_f1, i_f2
        return [ta, tb, tc, td, te, tf]

    def integrals(self, context) -> tuple[np.ndarray, np.ndarray]:
        """(∫Δf_fng dt, ∫(f_fng − f_fng_ref) dt) of the current phase, per finger (tests, logs)."""
        x = context.get_discrete_state(self._s_int).get_value()
        return x[1:4].copy(), x[4:7].copy()
