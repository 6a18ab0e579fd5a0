"""Axisymmetric finite-element models of solid and hollow spheres (scikit-fem, meshio).

Cut by numerical layer: ``meshes`` (graded meridian sections, tagged boundaries, meshio I/O),
``forms`` (the axisymmetric weak forms), ``linsolve`` (factor once, solve many load cases),
``stress`` (recovery and sampling), ``hertz_loading`` (the Hertz-pressure model) and
``depth`` (the depth check of report §5.2). Nondimensional inside (outer radius 1, E = 1,
p0 = 1); SI at the public edges. The physics core never imports this package.
"""
