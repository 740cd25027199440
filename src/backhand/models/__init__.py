"""The assemblies the package compiles: :mod:`~backhand.models.backhand` the free parts of a
full trial (the racket in the hand, the wobbling masses, the distal arm) and
:mod:`~backhand.models.rigs` the experiments' rigs of chapter 5. Each module's ``FACTORIES``
names its assemblies by key. Every file here is hashed into the shipped models. Nothing is
imported with the package.
"""
