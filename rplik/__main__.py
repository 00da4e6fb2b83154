"""``python -m rplik`` runs the command line."""

from rplik.cli import main

raise SystemExit(main())
