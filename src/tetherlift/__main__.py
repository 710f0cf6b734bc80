"""``python -m tetherlift`` runs the command line."""

from tetherlift.cli.main import main

raise SystemExit(main())
