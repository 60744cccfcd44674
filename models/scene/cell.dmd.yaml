# The work cell's fixed scene, as Drake model directives (station/build.py loads it and appends
# the two scenario-dependent welds: the conveyor's belt_top at the scenario's
# pick_surface_pose, the place fixture's seat_corner at its fixture_pose).
# The order of the models and welds is the plant's body and joint order: keep it.
directives:
- add_model:
    name: ur5e
    file: package://drake_kitting/ur5e/ur5e.sdf
- add_model:
    name: hand
    file: package://drake_kitting/hand/three_finger_hand.sdf
- add_model:
    name: conveyor
    file: package://drake_kitting/scene/conveyor.sdf
- add_model:
    name: place_fixture
    file: package://drake_kitting/scene/place_fixture.sdf
- add_model:
    name: table
    file: package://drake_kitting/scene/table.sdf
# The table top 5 cm below the world's z = 0 (the conveyor's and the fixture's bases stand on it).
- add_weld:
    parent: world
    child: table::table_top
    X_PC:
      translation: [0.3, 0.0, -0.05]
- add_weld:
    parent: world
    child: ur5e::base_link
# The hand on the arm's flange.
- add_weld:
    parent: ur5e::tool0
    child: hand::palm_mount
