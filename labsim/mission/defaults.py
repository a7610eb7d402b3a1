"""The mission's defaults that the command line's help shows, in a module that imports nothing, so
the help reads them without loading the libraries. :class:`labsim.mission.config.MissionConfig`
takes its fields' defaults from here; its docstrings say what each one means."""

WORLD = "lab"
ROBOTS = 2
SEED = 0
MAX_TIME_S = 3600.0
STOP_ENTROPY_FRACTION = 0.5
