"""``python -m pedalpath.cli``: the same as the ``pedalpath`` command."""

from pedalpath.cli import main

raise SystemExit(main())
