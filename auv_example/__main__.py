"""Entry point: ``python -m auv_example``."""

from .mission import main

raise SystemExit(main())
