"""Where a mission's team starts, by name (cheap to import: the command line's help lists them).

* ``starts`` — the world's start poses (``[[starts]]``), one robot each;
* ``entrance`` — a cluster at the world's entrance, the robots leaving one after another
  (:mod:`labsim.entrance`).
"""

DEPLOY_MODES = ("starts", "entrance")
DEFAULT_DEPLOY = "starts"
"""How a mission that names none deploys its team."""
