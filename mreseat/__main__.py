"""``python -m mreseat_plant`` is the ``mreseat`` command."""

from mreseat.cli import main

raise SystemExit(main())
