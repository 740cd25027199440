"""The model's parts, each added to an assembly (:mod:`backhand.mechanics.assembly`) as bodies,
coordinates, forces and parameters: the arm and its torque generators, the wobbling masses, the
two-part frame, the nine-mass stringbed, the ball and its contact, the grip (thesis chapter 3).

:mod:`~backhand.components.face` is the face's geometry (where the string particles and frame
points lie, and where a ball lands); it imports no sympy. Every file here is hashed into the
shipped models (``backhand regenerate-shipped``). Nothing is imported with the package.
"""
