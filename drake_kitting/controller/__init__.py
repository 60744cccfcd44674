"""The abstract data layer (Abe et al., Figure 2): one module per block.

* :mod:`.phase_parameter_extractor` — 制御フェーズパラメータ抽出 (phase id → parameters)
* :mod:`.abstraction` — 抽象データ化 (raw data → Δx, f_hnd, Δf_fng, f_fng, q_act, |v_arm|, |q̇_act|)
* :mod:`.arm_command_generator` — アーム指令値生成 (eqs. 1, 2 → x_cmd)
* :mod:`.hand_command_generator` — ハンド指令値生成 (eq. 4 → q_cmd)
* :mod:`.goal_judgement` — 目標達成判定 (ε_arm, ε_hnd → phase id, status)

Phases and tasks as data: :mod:`drake_kitting.config.phases` (YAML schema and loaders);
:mod:`.parameters` (the
per-phase arrays the blocks use). The raw-layer converters are in
:mod:`drake_kitting.controller.converters`; :mod:`.diagram` wires everything
(:func:`build_controller`).
"""


def build_controller(*args, **kwargs):
    """See :func:`drake_kitting.controller.diagram.build_controller`."""
    from drake_kitting.controller.diagram import build_controller as build

    return build(*args, **kwargs)
