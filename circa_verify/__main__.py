"""``python -m circa_verify``: the same as the ``circa-verify`` command."""

import sys

from .cli import main

sys.exit(main())
