"""Benchmarks, the station demo and the test rigs: tools around the product, never imported by it.

``suite`` (``drake-kitting bench``), ``tick`` (the controller's tick), ``plant`` (the plant alone,
replayed), ``station`` and ``growth`` (the scripted station), ``vision`` (feature extraction),
``demo`` (``drake-kitting station``), ``rig`` and ``scripted`` (a station driven by scripted
joint motions, for the station's own tests).
"""
