"""Parameters from measurements (``backhand identify``: ball, frame, stringbed, grip, friction, with
the optimisers of :mod:`.optimise`); docs/identification.md. Rackets built from spec sheets (an
estimate, not a fit to experiments) are :mod:`backhand.rackets`. Nothing is imported here."""
