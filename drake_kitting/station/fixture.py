"""The work cell's models as data: which file each is, and the place fixture's guide walls.

Read from the same files the station loads (``models/scene/cell.dmd.yaml`` and the models it
names), so that a number such as the walls' height is written once, in the model.
"""

from __future__ import annotations

import functools

from pydrake.geometry import SceneGraph
from pydrake.multibody.parsing import LoadModelDirectives, Parser
from pydrake.multibody.plant import MultibodyPlant

from drake_kitting.paths import register_package
from drake_kitting.station.build import CELL_DIRECTIVES


def cell_model_url(name: str) -> str:
    """The file of the work cell's model ``name``, as the station loads it (``CELL_DIRECTIVES``)."""
    for directive in LoadModelDirectives(str(CELL_DIRECTIVES)).directives:
        if directive.add_model is not None and directive.add_model.name == name:
            return directive.add_model.file
    raise KeyError(f"no model {name!r} in {CELL_DIRECTIVES}")


@functools.cache
def guide_wall_height() -> float:
    """The place fixture's guide walls' height above the seat [m]: the top of its
    ``wall_a_collision`` box in the fixture's frame (``models/scene/place_fixture.sdf``, whose
    frame has the seat at z = 0)."""
    plant = MultibodyPlant(0.0)
    scene_graph = SceneGraph()
    plant.RegisterAsSourceForSceneGraph(scene_graph)
    parser = Parser(plant)
    register_package(parser)
    (model,) = parser.AddModels(url=cell_model_url("place_fixture"))
    inspector = scene_graph.model_inspector()
    for body in plant.GetBodyIndices(model):
        for geometry in plant.GetCollisionGeometriesForBody(plant.get_body(body)):
            if inspector.GetName(geometry).endswith("wall_a_collision"):
                z = inspector.GetPoseInFrame(geometry).translation()[2]
                return float(z + inspector.GetShape(geometry).height() / 2)
    raise RuntimeError("the place fixture has no wall_a_collision")
