"""ハンド指令値生成 — the hand command generator of Figure 2: eq. (4) of Abe et al. (§2.3.2).

    q_cmd_ij = q_d_ij − k_fΔ_ij ∫ Δf_fng_i dt + k_ff_ij ∫ (f_fng_i − f_fng_ref_i) dt        (4)

The first integral stops one finger out-pushing the others; the second holds the grip force.
For single-finger suction the phase sets k_fd = k_ff = 0 and q_cmd = q_d.

Choices where the paper is silent (documented, tested):

* **Integrals reset on phase entry** (a change of the parameters' ``key``): ∫ from the phase's
  first tick. To hold a grip across phases without a jump, a phase sets
  ``q_d_reference: current``: its q_d is the command in force at entry (which contains the
  previous phase's integral corrections).
* **Force set-point** ``f_fng_ref`` (per finger): the paper's f_fng is kept "slightly above zero"
  with no set-point in eq. (4); here the integrand is f_fng_i − f_fng_ref_i (f_fng_ref = 0 gives
  the paper's form). Sign: with our flex convention (positive flex closes the finger,
  ``hand_geometry``), a k_ff that *yields* to force (stable) is negative on a flex joint: the
  finger closes while f_fng < f_fng_ref and opens while f_fng > f_fng_ref.
* **Discretisation**: forward Euler at the control period; the input sampled at a tick is added
  at that tick, so N ticks into a phase ∫u dt = N·dt·u for a constant u.
* **Anti-windup**: a finger whose eq.-(4) target would leave the joint limits keeps its
  integrals unchanged that tick (conditional integration); the target is clamped to the limits.
* **Rate limit**: the output q_cmd moves towards the eq.-(4) target at no more than the phase's
  ``qdot_max`` per joint (a step in q_d would otherwise make eq. (1)'s q̇_cmd unbounded);
  ``qdot_cmd`` is that limited rate, (q_cmd[k] − q_cmd[k−1]) / dt.
"""

import numpy as np
from pydrake.common.value import Value
from pydrake.systems.framework import LeafSystem

from drake_kitting.controller.parameters import JOINT_FINGER
from drake_kitting.station import hand_geometry as hg

_NJ = hg.NUM_FINGERS * hg.FINGER_JOINTS_PER_FINGER


class HandCommandGenerator(LeafSystem):
    """Δf_fng, f_fng → q_cmd (eq. 4) and its rate q̇_cmd; the integrals are discrete state.

    Input ports:
        phase_parameters (abstract), delta_f_fng (3), f_fng (3), q_act (6, rad; read once, at
        initialisation, to start the command where the fingers are).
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
        self._lower = np.asarray(
            lower if lower is not None else [hg.SPREAD_LIMITS[0], hg.FLEX_LIMITS[0]] * 3, float
        )
        self._upper = np.asarray(
            upper if upper is not None else [hg.SPREAD_LIMITS[1], hg.FLEX_LIMITS[1]] * 3, float
        )
        q0 = np.zeros(_NJ) if initial_q is None else np.asarray(initial_q, dtype=float)
        self._params = self.DeclareAbstractInputPort("phase_parameters", Value[object](None))
        self._delta_f = self.DeclareVectorInputPort("delta_f_fng", hg.NUM_FINGERS)
        self._f = self.DeclareVectorInputPort("f_fng", hg.NUM_FINGERS)
        self._q_act = self.DeclareVectorInputPort("q_act", _NJ)
        self._s_q = self.DeclareDiscreteState(q0)
        self._s_qdot = self.DeclareDiscreteState(np.zeros(_NJ))
        # Internal: [key, ∫Δf_fng (3), ∫(f_fng − f_ref) (3), q_d base (6)].
        self._s_int = self.DeclareDiscreteState(np.concatenate([[0.0], np.zeros(6), q0]))
        self.DeclareStateOutputPort("q_cmd", self._s_q)
        self.DeclareStateOutputPort("qdot_cmd", self._s_qdot)
        self.DeclareInitializationDiscreteUpdateEvent(self._initialize)
        self.DeclarePeriodicDiscreteUpdateEvent(self._dt, 0.0, self._update)

    def _initialize(self, context, discrete_state) -> None:
        q = np.clip(self._q_act.Eval(context), self._lower, self._upper)
        discrete_state.set_value(self._s_q, q)
        discrete_state.set_value(self._s_qdot, np.zeros(_NJ))
        discrete_state.set_value(self._s_int, np.concatenate([[0.0], np.zeros(6), q]))

    def _update(self, context, discrete_state) -> None:
        p = self._params.Eval(context)
        q_prev = context.get_discrete_state(self._s_q).get_value()
        x = discrete_state.get_mutable_value(self._s_int)  # starts as a copy of the state
        if x[0] != p.key:  # phase entry: reset the integrals, fix the q_d base
            x[0] = p.key
            x[1:7] = 0.0
            x[7:13] = q_prev if p.q_d_current else p.q_d
        target = x[7:13]
        if p.use_hand_integrals:
            i_df = x[1:4] + self._dt * self._delta_f.Eval(context)
            i_f = x[4:7] + self._dt * (self._f.Eval(context) - p.f_fng_ref)
            raw = target - p.k_fd * i_df[JOINT_FINGER] + p.k_ff * i_f[JOINT_FINGER]
            out = (raw < self._lower) | (raw > self._upper)
            if out.any():  # conditional integration for the fingers that hit a limit
                stuck = out.reshape(hg.NUM_FINGERS, -1).any(axis=1)
                i_df[stuck] = x[1:4][stuck]
                i_f[stuck] = x[4:7][stuck]
                raw = target - p.k_fd * i_df[JOINT_FINGER] + p.k_ff * i_f[JOINT_FINGER]
            x[1:4] = i_df
            x[4:7] = i_f
            target = raw
        target = np.clip(target, self._lower, self._upper)
        step = p.qdot_max * self._dt
        q_new = q_prev + np.clip(target - q_prev, -step, step)
        discrete_state.set_value(self._s_q, q_new)
        discrete_state.set_value(self._s_qdot, (q_new - q_prev) / self._dt)

    def integrals(self, context) -> tuple[np.ndarray, np.ndarray]:
        """(∫Δf_fng dt, ∫(f_fng − f_fng_ref) dt) of the current phase, per finger (tests, logs)."""
        x = context.get_discrete_state(self._s_int).get_value()
        return x[1:4].copy(), x[4:7].copy()
