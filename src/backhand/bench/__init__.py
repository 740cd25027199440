"""``backhand bench``'s measurements, in one room above the ones they time (imported by
``cli/bench.py``): :mod:`.trial` (trial 36 on the fast and reference paths, the cold start, one
stringbed impact and a batch of them, the chapter 5 experiments, the reconstruction), :mod:`.parts`
(parts called thousands of times: a spec-sheet racket built, a window of joint loads),
:mod:`.sweep` (sweep throughput, local and on Dask) and :mod:`.identification` (simulated
annealing against the modern optimisers on the stringbed twin). Nothing is imported here."""
