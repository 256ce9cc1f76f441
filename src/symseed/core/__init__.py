"""The bottom layer, under both the engine and the solvers: the term language
(:mod:`.terms`), the table of operations (:mod:`.ops`) and the bounds of variables
(:mod:`.bounds`). It imports nothing else from symseed."""
