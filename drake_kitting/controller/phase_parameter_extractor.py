"""制御フェーズパラメータ抽出 — the phase parameter extractor of Figure 2 (Abe et al. §2.3.4).

"The phase parameter extraction function outputs, based on the current control phase, the
matching control phase parameters to each function (abstraction, goal judgement, …)."
"""

from pydrake.common.value import Value
from pydrake.systems.framework import LeafSystem

from drake_kitting.config.phases import Task
from drake_kitting.controller.parameters import RUNNING, PhaseParameters, task_parameters


class PhaseParameterExtractor(LeafSystem):
    """Phase id → that phase's :class:`PhaseParameters`, for every block.

    Input ports:
        phase_id (1): the goal judgement's current phase (index into the task's phases).
        status (2): the goal judgement's ``[status, reason]``.
    Output port:
        phase_parameters (abstract :class:`PhaseParameters`).

    Every phase's parameters (matrices, masks, codes) are built once, here, at construction;
    the output only picks one by index. Once the task has ended (``status`` done or failed) the
    output is that phase's *hold* parameters (:meth:`PhaseParameters.make_hold`): arm stopped,
    fingers kept, valves kept, camera off — our choice; the paper does not say what follows the
    last phase.
    """

    def __init__(self, task: Task):
        super().__init__()
        self._running, self._holds = task_parameters(task)
        self._phase_id = self.DeclareVectorInputPort("phase_id", 1)
        self._status = self.DeclareVectorInputPort("status", 2)
        self.DeclareAbstractOutputPort(
            "phase_parameters",
            lambda: Value[object](self._running[0]),
            self._calc,
            {
                self.input_port_ticket(self._phase_id.get_index()),
                self.input_port_ticket(self._status.get_index()),
            },
        )

    @property
    def num_phases(self) -> int:
        return len(self._running)

    def parameters(self, index: int, hold: bool = False) -> PhaseParameters:
        """The parameters the output carries for phase ``index`` (running, or the hold)."""
        return (self._holds if hold else self._running)[index]

    def _calc(self, context, output) -> None:
        k = int(self._phase_id.Eval(context)[0])
        k = min(max(k, 0), len(self._running) - 1)
        running = self._status.Eval(context)[0] == RUNNING
        output.set_value(self._running[k] if running else self._holds[k])


def phase_parameters_value(params: PhaseParameters):
    """An AbstractValue holding ``params`` (to fix the ``phase_parameters`` input of a block)."""
    return Value[object](params)
