"""A part file as an SDFormat model (``config/part.py`` is the schema): one link with the part's
mass properties, a visual and a collision per primitive, rigid or compliant hydroelastic."""

from pathlib import Path
from xml.sax.saxutils import escape

import numpy as np

from drake_kitting.config.part import (
    PartSpec,
    Primitive,
    _mesh_scale,
    _resolution_hint,
    spatial_inertia,
)


def _f(x: float) -> str:
    return repr(float(x))


def _vec(values) -> str:
    return " ".join(_f(v) for v in values)


def _sdf_pose(prim: Primitive) -> str:
    p = prim.pose
    return f"<pose>{_vec(p[0:3])} {_vec(np.radians(p[3:6]))}</pose>"


def _sdf_geometry(prim: Primitive, convex: bool = False) -> str:
    s = prim.size
    if prim.shape == "box":
        inner = f"<box><size>{_vec(s)}</size></box>"
    elif prim.shape == "cylinder":
        inner = f"<cylinder><radius>{_f(s[0])}</radius><length>{_f(s[1])}</length></cylinder>"
    elif prim.shape == "sphere":
        inner = f"<sphere><radius>{_f(s[0])}</radius></sphere>"
    elif prim.shape == "capsule":
        inner = f"<capsule><radius>{_f(s[0])}</radius><length>{_f(s[1])}</length></capsule>"
    else:
        uri = escape(Path(prim.file).resolve().as_uri())
        tag = "<drake:declare_convex/>" if convex else ""
        inner = f"<mesh><uri>{uri}</uri><scale>{_vec(_mesh_scale(prim))}</scale>{tag}</mesh>"
    return f"<geometry>{inner}</geometry>"


def _sdf_proximity(spec: PartSpec, prim: Primitive) -> str:
    c = spec.contact
    lines = []
    if c.hydroelastic_modulus is not None:
        lines.append("<drake:compliant_hydroelastic/>")
        lines.append(
            f"<drake:hydroelastic_modulus>{_f(c.hydroelastic_modulus)}</drake:hydroelastic_modulus>"
        )
    else:
        lines.append("<drake:rigid_hydroelastic/>")
    hint = _resolution_hint(spec, prim)
    if hint is not None:
        lines.append(f"<drake:mesh_resolution_hint>{_f(hint)}</drake:mesh_resolution_hint>")
    lines.append(
        f"<drake:hunt_crossley_dissipation>{_f(c.dissipation)}</drake:hunt_crossley_dissipation>"
    )
    if c.relaxation_time is not None:
        lines.append(f"<drake:relaxation_time>{_f(c.relaxation_time)}</drake:relaxation_time>")
    lines.append(f"<drake:mu_dynamic>{_f(c.mu_dynamic)}</drake:mu_dynamic>")
    lines.append(f"<drake:mu_static>{_f(c.mu_static)}</drake:mu_static>")
    body = "\n          ".join(lines)
    return f"<drake:proximity_properties>\n          {body}\n        </drake:proximity_properties>"


def part_sdf(spec: PartSpec, model_name: str | None = None) -> str:
    """The part as an SDFormat 1.9 model string for ``Parser.AddModelsFromString(sdf, "sdf")``.

    One model (named ``model_name``, default the part's name) with one link named after the part
    whose frame is the part frame P; a collision and/or a visual per primitive
    (``collision_<k>``, ``visual_<k>``, k the primitive's index); the inertial from mass, COM and
    inertia; proximity properties from ``contact`` (see the module docstring). Mesh URIs are
    absolute ``file://`` URIs.
    """
    M = spatial_inertia(spec)
    com = M.get_com()
    i_cm = M.Shift(com).CalcRotationalInertia().CopyToFullMatrix3()
    convex = spec.contact.hydroelastic_modulus is not None
    elements = []
    for k, g in enumerate(spec.geometry):
        if g.collision:
            elements.append(
                f"""      <collision name="collision_{k}">
        {_sdf_pose(g)}
        {_sdf_geometry(g, convex=convex)}
        {_sdf_proximity(spec, g)}
      </collision>"""
            )
        if g.visual:
            elements.append(
                f"""      <visual name="visual_{k}">
        {_sdf_pose(g)}
        {_sdf_geometry(g)}
        <material><diffuse>{_vec(g.color)}</diffuse></material>
      </visual>"""
            )
    body = "\n".join(elements)
    name = escape(spec.name)
    model = escape(model_name) if model_name is not None else name
    return f"""<?xml version="1.0"?>
<sdf version="1.9" xmlns:drake="http://drake.mit.edu">
  <model name="{model}">
    <link name="{name}">
      <inertial>
        <pose>{_vec(com)} 0 0 0</pose>
        <mass>{_f(spec.mass)}</mass>
        <inertia>
          <ixx>{_f(i_cm[0, 0])}</ixx><iyy>{_f(i_cm[1, 1])}</iyy><izz>{_f(i_cm[2, 2])}</izz>
          <ixy>{_f(i_cm[0, 1])}</ixy><ixz>{_f(i_cm[0, 2])}</ixz><iyz>{_f(i_cm[1, 2])}</iyz>
        </inertia>
      </inertial>
{body}
    </link>
  </model>
</sdf>
"""


# --- formatting helpers -----------------------------------------------------------------------
