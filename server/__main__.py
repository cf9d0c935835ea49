"""``python -m server`` is ``maps-console``."""

from server.cli import main

raise SystemExit(main())
