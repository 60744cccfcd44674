"""Pad deformation sensors (raw data layer): three readings per cup, imperfect on purpose.

The paper's hand has a capacitive sensor per pad measuring its deformation in 3 DOF (push-in and
two tilts, §3.1.1). Here each reading is the deflection of the pad's compliant mount joint,
passed through what makes a real sensor imperfect: a per-cup scale error, white noise,
quantisation and a latency of whole sample periods. The controller must work with these readings
without calibration (Abe et al. §2.2) — the scale errors are there to test that claim.

Noise is drawn once, at construction, into a table indexed by the sample count, so a run is
deterministic for a given seed and no random generator runs on the per-step path.
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import LeafSystem

from drake_kitting.config.scenario import PadSensorConfig
from drake_kitting.robot import hand_geometry as hg
from drake_kitting.station.indexing import instance_position_indices

_NOISE_TABLE = 4096


class PadSensors(LeafSystem):
    """Input ``hand_state`` (the plant's hand-instance state); output ``pad_readings`` (18).

    Reading layout: per cup in ``hand_geometry.cup_names()`` order, [push-in m, tilt_x rad,
    tilt_y rad]; push-in is positive when the pad is pressed in.
    """

    def __init__(self, plant, config: PadSensorConfig, seed: int = 0):
        super().__init__()
        hand = plant.GetModelInstanceByName("hand")
        names = hg.pad_joint_names()
        self._index = instance_position_indices(plant, hand, names)
        n = len(names)
        scale = np.empty(n)
        for k in range(hg.NUM_CUPS):
            scale[3 * k] = config.push_scale[k]
            scale[3 * k + 1 : 3 * k + 3] = config.tilt_scale[k]
        self._scale = scale
        self._quantum = np.tile(
            [config.push_quantum, config.tilt_quantum, config.tilt_quantum], hg.NUM_CUPS
        )
        # Quantisation, precomputed for the per-step output (q = 0: no quantisation).
        self._quantised = self._quantum > 0
        self._divisor = np.where(self._quantised, self._quantum, 1.0)
        std = np.tile([config.push_noise, config.tilt_noise, config.tilt_noise], hg.NUM_CUPS)
        rng = np.random.default_rng(np.random.SeedSequence([seed, 0x9AD]))
        self._noise = rng.standard_normal((_NOISE_TABLE, n)) * std
        self._delay = int(round(config.latency / config.period))
        nq = plant.num_positions(hand)
        nv = plant.num_velocities(hand)
        self._state_in = self.DeclareVectorInputPort("hand_state", nq + nv)
        # State: a FIFO of (delay + 1) raw samples, then the sample counter; and, as a second
        # group, the readings as they stand (the quantised oldest sample), which the output
        # port shows with no Python call.
        self._buf = self.DeclareDiscreteState((self._delay + 1) * n + 1)
        self._readings = self.DeclareDiscreteState(n)
        self._n = n
        self.DeclarePeriodicDiscreteUpdateEvent(config.period, 0.0, self._update)
        self.DeclareStateOutputPort("pad_readings", self._readings)

    def _update(self, context, discrete_state):
        x = context.get_discrete_state(self._buf).value()
        n = self._n
        raw = self._state_in.Eval(context)[self._index]
        count = int(x[-1])
        sample = self._scale * raw + self._noise[count % _NOISE_TABLE]
        out = np.empty_like(x)
        out[: -1 - n] = x[n:-1]
        out[-1 - n : -1] = sample
        out[-1] = count + 1
        discrete_state.get_mutable_vector(self._buf).SetFromVector(out)
        discrete_state.get_mutable_vector(self._readings).SetFromVector(self._quantise(out[:n]))

    def _quantise(self, oldest):
        return np.where(self._quantised, np.round(oldest / self._divisor) * self._quantum, oldest)
