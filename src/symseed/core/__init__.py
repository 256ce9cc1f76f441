"""The bottom layer, under both the engine and the solvers: the term language (:mod:`.terms`,
its nodes and their infix text in :mod:`.term_graph`, shared subterms and SMT-LIB text in
:mod:`.term_output`, read back from SMT-LIB by :mod:`.smtlib`), the table of operations
(:mod:`.ops`), the bounds of variables (:mod:`.bounds`) and the checked reading of JSON
documents (:mod:`.documents`). It imports nothing else from symseed but its errors."""
