"""``python -m basketbro_edu`` is the ``basketbro`` command."""

from .cli import main

raise SystemExit(main())
