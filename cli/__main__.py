"""``python -m cli`` in a checkout (``python -m entromap_cli`` installed): the ``entromap`` command line."""
from .main import main

main(prog_name="entromap")
