"""The squeeze rule (issue 13): how hard a pinch squeezes follows from the part's data.

A pinch holds a part by friction on its two pinched faces. It holds while

    2 μ N ≥ SF · m (g + a)

with N the squeeze on each face, μ the friction between pad and part, m the part's mass, a the
largest acceleration the arm gives it and SF a safety factor. The phase library's holding
phases squeeze N₀ = k_p · f_fng_ref on a side (eq. 4's set-point: the push-in of the side's
single finger, finger 3 in the 3-finger pinch, either finger in the 2-finger pinch), so a part
needs the multiple

    s = clip(SF · m (g + a) / (2 μ N₀), 1, S_MAX)

of it (``Task.with_grip_scale``). μ is Drake's combination of the two materials' dynamic
friction, 2 μ_part μ_pad / (μ_part + μ_pad) (SAP uses the dynamic coefficient). The paper sets
grip forces by hand per phase; this rule is our addition, so that a new part needs only its mass
and friction. A part file's ``grip_scale`` overrides it (a user's choice, not needed by any
shipped or generated part).
"""

from __future__ import annotations

from drake_kitting.robot import hand_geometry as hg

GRAVITY = 9.81
#: The largest acceleration of a held part the rule designs for [m/s²]: the pinch test lifts
#: the PCB at 5 m/s² (tests/test_pinch.py).
DESIGN_ACCELERATION = 5.0
#: Safety factor on the friction the squeeze must hold.
SAFETY_FACTOR = 2.0
#: The hand's largest squeeze, as a multiple of the library's: the pads' push-in range.
MAX_SCALE = 4.0


def pad_part_friction(mu_part: float, mu_pad: float = hg.PAD_FRICTION) -> float:
    """Drake's combined friction of two surfaces: 2 μ₁ μ₂ / (μ₁ + μ₂)."""
    return 2.0 * mu_part * mu_pad / (mu_part + mu_pad)


def library_squeeze(task) -> float:
    """N₀ [N]: the squeeze on a side in the task's holding phases (the largest f_fng_ref, which is
    the push-in of a side's single finger, times k_p); 0 if no phase holds a grip."""
    return hg.PUSH_STIFFNESS * max((max(p.f_fng_ref) for _, p in task.phases), default=0.0)


def squeeze_scale(task, mass: float, mu_part: float) -> float:
    """s, the multiple of the task's squeeze a part of ``mass`` [kg] and dynamic friction
    ``mu_part`` needs (the module's rule); 1 for a task that holds no grip."""
    n0 = library_squeeze(task)
    if n0 <= 0.0:
        return 1.0
    need = SAFETY_FACTOR * mass * (GRAVITY + DESIGN_ACCELERATION)
    s = need / (2.0 * pad_part_friction(mu_part) * n0)
    return min(max(s, 1.0), MAX_SCALE)
