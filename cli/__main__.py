"""``python -m cli`` in a checkout (``python -m entromap_cli`` installed) and the ``entromap``
executable: the command group, with a Ctrl-C that arrives while the command line is still starting
(before click handles it, or while click parses it: click's own "Aborted!" exits 1) a quiet exit 130."""
import signal
import sys


def run() -> None:
    interrupted = []

    def on_ctrl_c(signum, frame):        # Python's own, noted: click turns it into "Aborted!" and exit 1
        interrupted.append(signum)
        raise KeyboardInterrupt

    def on_unraisable(report, default=sys.unraisablehook):
        # a Ctrl-C raised in a callback (an import lock's weakref, a finalizer) cannot propagate: Python
        # would print it as "Exception ignored"; the command goes on, so the Ctrl-C is only noted
        if not (interrupted and isinstance(report.exc_value, KeyboardInterrupt)):
            default(report)

    signal.signal(signal.SIGINT, on_ctrl_c)
    sys.unraisablehook = on_unraisable
    try:
        from .main import main
        main(prog_name="entromap")
    except KeyboardInterrupt:
        sys.stderr.write("interrupted\n")
        sys.exit(130)
    except SystemExit as exc:
        if interrupted and exc.code == 1:
            sys.exit(130)
        raise
    except Exception as exc:
        # Python wraps a Ctrl-C raised in some places (a class body's __set_name__ while a module imports)
        if interrupted and _caused_by_ctrl_c(exc):
            sys.stderr.write("interrupted\n")
            sys.exit(130)
        raise


def _caused_by_ctrl_c(exc: BaseException) -> bool:
    """Whether a KeyboardInterrupt lies in ``exc``'s chain of causes."""
    seen = set()
    while exc is not None and id(exc) not in seen:
        if isinstance(exc, KeyboardInterrupt):
            return True
        seen.add(id(exc))
        exc = exc.__cause__ or exc.__context__
    return False


if __name__ == "__main__":
    run()
