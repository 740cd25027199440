"""Runs: the chapter 5 equipment rigs (:mod:`.experiments`) and the full backhand of a trial
(:mod:`.trial`, from :mod:`.setup`, :mod:`.racket_group`, :mod:`.wobbling`, :mod:`.arm` and
:mod:`.summary`); docs/architecture.md draws where it sits. Nothing is imported here."""
