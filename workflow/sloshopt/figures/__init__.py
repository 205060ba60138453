"""Figures and pictures: matplotlib plots of curves, fronts and series; off-screen renders of the liquid.

``style`` (one canvas and one save for every figure), ``plots``, ``screening`` (the
model's accuracy, the confirmation), ``speedup`` (H1, H2 against the index time), ``bottle``
(the bottle as the CFD sees it),
``render`` (pyvista pictures and a ParaView series of the free surface), ``report``
(the report's steps: a study's files in, a figure or table out).
"""
