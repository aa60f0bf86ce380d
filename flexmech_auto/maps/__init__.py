"""Maps and cascades built on the continuation core: curves over a grid of a second
parameter in parallel, loci of folds and flips, the boundary map, period-doubling
cascades (docs/architecture.rst)."""
