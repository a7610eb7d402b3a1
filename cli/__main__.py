"""``python -m cli`` in a checkout (``python -m entromap_cli`` installed) and the ``entromap``
executable: the command group, with a Ctrl-C that arrives while the command line is still starting
(before click handles it) a quiet exit 130."""
import sys


def run() -> None:
    try:
        from .main import main
        main(prog_name="entromap")
    except KeyboardInterrupt:
        sys.stderr.write("interrupted\n")
        sys.exit(130)


if __name__ == "__main__":
    run()
