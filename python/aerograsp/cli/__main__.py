"""``python -m aerograsp.cli ...``: the ``aerograsp`` command (what the tests and
tools/regenerate_docs.py run, with the interpreter they run under)."""
import sys

from . import main

sys.exit(main())
