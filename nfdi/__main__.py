"""``python -m nfdi`` — the same as the ``nfdi`` command."""

from nfdi.cli import main

raise SystemExit(main())
