"""``python -m meshcurv``: the command line; without arguments it runs the demo."""

import sys

from .cli.main import main

sys.exit(main())
