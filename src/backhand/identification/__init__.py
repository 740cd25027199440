"""Parameters from measurements (``backhand identify``: ball, frame, stringbed, grip, friction, with
the optimisers of :mod:`.optimise`) and rackets from spec sheets (:mod:`.racket_build`, calibrated
on TWU's measured rackets by :mod:`.racket_calibration`); docs/identification.md and
docs/racket-design.md. Nothing is imported here."""
