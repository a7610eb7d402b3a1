"""The range sensors a mission can use, by name (cheap to import: the command line's help lists them).

* ``stereo`` — the rendered stereo head, its images matched by :mod:`entromap.stereo`;
* ``raycast`` — a ray-cast range camera on the stereo head's pixel grid (:mod:`labsim.rangecam`).
"""

SENSORS = ("stereo", "raycast")
DEFAULT_SENSOR = "stereo"
"""The sensor of a mission that names none."""
