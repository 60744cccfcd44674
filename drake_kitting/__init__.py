"""drake_kitting: high-speed kitting of many kinds of parts with one control program.

Two layers, as in Figure 2 of Abe et al. (OMRON): ``drake_kitting.station`` is the raw data layer
(plant, sensors, drivers) and ``drake_kitting.controller`` the abstract data layer
(the five blocks).
"""

__version__ = "0.1.0"
