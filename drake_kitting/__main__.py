"""``python -m drake_kitting`` is the ``drake-kitting`` command."""

from drake_kitting.cli import main

raise SystemExit(main())
