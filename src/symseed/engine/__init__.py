"""The concolic engine (the term language is in :mod:`symseed.core`), in parts (docs/engine.md):

* runner (:mod:`.concolic`, on :mod:`.proxy`, :mod:`.tracer`, :mod:`.libimpl`): runs the step
  on concrete inputs and records its decisions; :class:`~.concolic.PathRunner` classifies inputs
  by path with runs alone;
* decision tree (:mod:`.tree`): what is known of every prefix, the leaves, the goals left;
* reach strategies (:mod:`.reach`, :mod:`.strategies` with the per-goal policy ``plan``,
  :mod:`.interval_reach`, :mod:`.solver_chain`), over the input box (:mod:`.space`);
* explorer (:mod:`.explorer`): the loop that ties the three together.

Importing the package installs numpy's override protocols for proxies
(:mod:`.numpy_support` registers them with :mod:`.proxy`, which never imports it back), and
the class of pinned proxies (:mod:`.pinned`, likewise).
"""

from symseed.engine import (
    numpy_support as _numpy_support,  # noqa: F401  (registers the protocols)
    pinned as _pinned,  # noqa: F401  (registers the pinned proxies)
)
