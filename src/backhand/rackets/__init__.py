"""Rackets from spec sheets (``backhand racket``): an estimate, not a fit to experiments.

:mod:`.specs` (the sheet's fields, refusals and estimates), :mod:`.build` (a sheet to a preset),
:mod:`.modes` (what a sheet measures, computed from a preset), :mod:`.files` (files and tables),
:mod:`.rules` (the builder's free constants) calibrated on Tennis Warehouse University's measured
rackets (:mod:`.twu`) by :mod:`.calibration`; docs/rackets.md and docs/racket-design.md. The
presets they read stay in ``presets/data/measured_rackets/``. Nothing is imported here."""
